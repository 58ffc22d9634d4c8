// The one list of every message of the protocol. Adding a message touches two files:
//   1. its group header msg_*.hpp: the struct (kName, kType, kKinds, fields()) and, for a new
//      type number, its constant in namespace msg_type (numbering ranges in types.hpp);
//   2. this file: the struct in AllMessages.
// Compile-time checks below refuse two structs for the same type and kind, undefined kinds and
// payloads that could exceed 256 bytes. PROTOCOL.md must then document it (layout table and
// example frame): the tests read the document and fail for a message it does not describe.
#pragma once
#include <cstddef>
#include <cstdint>

#include "ahrs/protocol/message.hpp"
#include "ahrs/protocol/msg_calibration.hpp"
#include "ahrs/protocol/msg_dataset.hpp"
#include "ahrs/protocol/msg_emulator.hpp"
#include "ahrs/protocol/msg_link.hpp"
#include "ahrs/protocol/msg_stream.hpp"

namespace ahrs::protocol {

template <class... M>
struct MessageList {
  static constexpr size_t size = sizeof...(M);
};

using AllMessages =
    MessageList<Hello, Info, Ping, PingReply, Ack, Nack, Log,                      //
                SetSampleRate, RawStream, RawSample, HeadingStream, HeadingSample,  //
                CalStart, CalStatus, CalProgress, CalResultGet, CalResult, CalCancel, CalGet,
                CalStateReply, CalSet, CalStore, CalStored, CalErase,  //
                DatasetInfoGet, DatasetInfo, DatasetRead, DatasetChunk, CalStartVertical,  //
                Turntable>;

namespace detail {
template <class... M>
constexpr bool keys_unique(MessageList<M...>) {
  constexpr uint8_t types[] = {static_cast<uint8_t>(M::kType)...};
  constexpr uint8_t kinds[] = {M::kKinds...};
  for (size_t i = 0; i < sizeof...(M); ++i)
    for (size_t j = i + 1; j < sizeof...(M); ++j)
      if (types[i] == types[j] && (kinds[i] & kinds[j]) != 0) return false;
  return true;
}
template <class... M>
constexpr bool payloads_fit(MessageList<M...>) {
  return ((max_payload_size<M>() <= kMaxPayload) && ...);
}
template <class... M>
constexpr bool kinds_valid(MessageList<M...>) {
  return (((M::kKinds & ~(kAsRequest | kAsReply | kAsEvent)) == 0 && M::kKinds != 0) && ...);
}

template <class H, class... M>
Status dispatch(MessageList<M...>, const Frame& f, H& handler, DecodeError* err) {
  Status st = Status::unknown_message;
  const auto one = [&]<class X>(X*) {
    if (!frame_is<X>(f.header)) return false;
    X m{};
    st = decode_message(f, m, err);
    if (st == Status::ok) handler(m, f.header);
    return true;
  };
  const bool found = (one(static_cast<M*>(nullptr)) || ...);
  if (!found && err != nullptr) *err = DecodeError{Status::unknown_message, kNoOffset, ""};
  return st;
}

template <class F, class... M>
void for_each(MessageList<M...>, F&& f) {
  (f(static_cast<M*>(nullptr)), ...);
}
}  // namespace detail

static_assert(detail::keys_unique(AllMessages{}), "two messages share a type and kind");
static_assert(detail::payloads_fit(AllMessages{}), "a message can exceed 256 payload bytes");
static_assert(detail::kinds_valid(AllMessages{}), "a message has no or an undefined kind");

// Decodes f as whichever registered message its type and kind name, then calls
// handler(const M&, const FrameHeader&). unknown_message when none is registered (the board
// answers nack unknown_message), else the decode status (the handler is not called on error).
template <class H>
[[nodiscard]] Status dispatch(const Frame& f, H& handler, DecodeError* err = nullptr) {
  return detail::dispatch(AllMessages{}, f, handler, err);
}

// Calls f(static_cast<M*>(nullptr)) for every registered message M, in list order.
template <class F>
void for_each_message(F&& f) {
  detail::for_each(AllMessages{}, static_cast<F&&>(f));
}

// Wire name of the message with this type and kind ("info"), or "unknown".
const char* message_name(MsgType type, Kind kind);

// Text for an error code, e.g. "insufficient coverage" (static storage, never null).
const char* error_code_text(ErrorCode e);
// Its identifier, e.g. "coverage" (PROTOCOL.md's name), or "unknown" for an invalid value.
const char* error_code_name(ErrorCode e);

}  // namespace ahrs::protocol
