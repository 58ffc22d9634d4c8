// A scripted board for the link's tests: the master end of a pseudo-terminal on the test's
// io_context, whose slave the link opens as its serial port. Every request frame it decodes is
// logged, then handed to the script, which answers it (answer(), nack(), reply()), holds it back
// (a lost reply) or answers it twice. Everything runs on the io_context's one thread, so the test
// reads the log between run_one() calls without locks.
#pragma once
#include <utility>  // before Asio: Boost 1.74's awaitable.hpp needs std::exchange

#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ahrs/protocol/protocol.hpp"

namespace link_test {

namespace asio = boost::asio;
namespace proto = ahrs::protocol;
using Clock = std::chrono::steady_clock;

// One request as the board received it.
struct Seen {
  proto::FrameHeader header;
  std::vector<uint8_t> payload;
  uint32_t crc = 0;  // header and payload: equal CRCs and headers are identical bytes
  Clock::time_point at;
};

class FakeBoard {
 public:
  // Called for every request; the default answers it (answer()).
  using Script = std::function<void(const Seen&)>;

  explicit FakeBoard(asio::io_context& io);
  ~FakeBoard();
  FakeBoard(const FakeBoard&) = delete;
  FakeBoard& operator=(const FakeBoard&) = delete;

  const std::string& path() const { return slave_path_; }
  void script(Script s) { script_ = std::move(s); }

  // What a working board answers: hello an Info (serial, boot_id), ping a PingReply whose
  // device time is the number of pings answered so far (so each reply is told apart), anything
  // else an ack.
  void answer(const Seen& req);
  void nack(const Seen& req, proto::ErrorCode code);
  void ping_reply(const proto::FrameHeader& to, uint64_t device_time_us);
  void send(const proto::EncodedFrame& f);
  void send_bytes(const std::vector<uint8_t>& bytes);  // anything, damaged frames included

  // Every request received, in order, and those of one type.
  const std::vector<Seen>& requests() const { return requests_; }
  std::vector<Seen> requests_of(proto::MsgType type) const;
  const proto::DecoderCounters& decoder() const { return decoder_.counters(); }

  std::string serial = "FAKE-1";
  uint32_t boot_id = 1;
  uint64_t pings_answered = 0;

 private:
  void read_more();

  int master_ = -1;
  int slave_ = -1;  // held open (raw) so the master never sees a hang-up between link opens
  std::string slave_path_;
  asio::posix::stream_descriptor stream_;
  proto::FrameDecoder decoder_;
  std::vector<uint8_t> buf_ = std::vector<uint8_t>(1024);
  std::vector<Seen> requests_;
  Script script_;
};

}  // namespace link_test
