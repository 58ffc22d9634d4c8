// Every registered message behind one non-template interface, so that the tests that loop over
// all messages compile each message's codec code once (message_ops.cpp) instead of once per
// test and assertion.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "ahrs/protocol/protocol.hpp"
#include "field_text.hpp"
#include "test_util.hpp"

namespace ahrs::protocol::test {

using Values = std::vector<std::pair<std::string, std::string>>;

struct MessageOps {
  const char* name;
  MsgType type;
  uint8_t kinds;
  std::vector<LayoutRow> (*layout)();
  // Fills the message from "field -> text" and encodes it; returns "" or what went wrong.
  std::string (*encode_text)(const std::map<std::string, std::string>& in, Kind kind,
                             uint32_t session, uint32_t seq, EncodedFrame& out, Values& values);
  // Decodes a frame as this message into values; returns its status.
  Status (*decode_text)(const Frame& f, Values& values);
  // A random valid message: its payload, its values, and its frame as `kind`.
  Status (*random)(Rng& r, Kind kind, uint32_t session, uint32_t seq, EncodedFrame& frame,
                   std::vector<uint8_t>& payload, Values& values);
  // Decodes a bare payload; the error says where it stopped.
  DecodeError (*decode_payload)(const std::vector<uint8_t>& payload);
};

const std::vector<MessageOps>& all_message_ops();

// dispatch() of the library, decoding into field values (name of the message in `name`).
Status dispatch_values(const Frame& f, std::string& name, Values& values, FrameHeader& header);

}  // namespace ahrs::protocol::test
