// A protocol client on a serial port (the image's pty), after PROTOCOL.md section 8: one request
// outstanding, 200 ms reply timeout from the last byte sent, up to 3 retries with identical bytes
// and a 0x00 before each. Events are queued in arrival order, gaps in the event sequence counted.
// Host code for bench/onboard and tests/qemu; errors are thrown as LinkError with the request's
// name and the board's answer.
#pragma once
#include <chrono>
#include <cstdint>
#include <deque>
#include <stdexcept>
#include <string>
#include <vector>

#include "ahrs/protocol/protocol.hpp"

namespace onboard {

namespace proto = ahrs::protocol;

struct LinkError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Received {
  proto::FrameHeader header;
  std::vector<uint8_t> payload;
  proto::Frame frame() const;
};

class BoardLink {
 public:
  // Opens the port in raw mode and sends one 0x00 (ends any partial frame the board holds).
  explicit BoardLink(const std::string& path);
  ~BoardLink();
  BoardLink(const BoardLink&) = delete;
  BoardLink& operator=(const BoardLink&) = delete;

  // Opens a new session (random id) and returns the board's info. A board that does not answer
  // (still booting, or offline) gets a hello with a new session id every second
  // (PROTOCOL.md section 8) until timeout_s has passed; then LinkError.
  proto::Info hello(double timeout_s = 20.0);

  // Sends req and waits for its reply: true with reply filled, false with nack filled. Throws
  // LinkError when the board does not answer 4 attempts.
  template <class Req, class Rep>
  bool call(const Req& req, Rep& reply, proto::Nack& nack);
  // The same, throwing LinkError on a nack.
  template <class Req, class Rep>
  Rep get(const Req& req);
  // A request answered by ack: returns its value; throws LinkError on a nack.
  template <class Req>
  uint32_t command(const Req& req);

  // The next queued or arriving event of type E within timeout_s (other events stay queued
  // until take_events()); false on timeout.
  template <class E>
  bool wait_event(E& out, double timeout_s);
  // Reads what the board sends for timeout_s, queueing the events.
  void pump(double timeout_s);
  // Removes and returns every queued event.
  std::deque<Received> take_events();

  uint32_t event_gaps() const { return event_gaps_; }  // lost events seen in the event seq
  uint32_t retries() const { return retries_; }
  const proto::DecoderCounters& decoder() const { return decoder_.counters(); }

  // PROTOCOL.md section 8. The tests and the bench, which share a busy machine with QEMU, allow
  // more (the retries are safe: the board answers a repeated request from its reply cache).
  double reply_timeout_s = 0.2;
  int max_retries = 3;

 private:
  bool exchange(const proto::EncodedFrame& req, proto::MsgType type, uint32_t seq, Received& reply,
                const char* name);
  // Reads for up to timeout_s; stops early once a reply for (type, seq) is queued.
  void read_for(double timeout_s, proto::MsgType type, uint32_t seq, bool want_reply);
  void on_frame(const proto::Frame& f);
  void send(const uint8_t* p, size_t n);

  int fd_ = -1;
  proto::FrameDecoder decoder_;
  uint32_t session_ = 0;
  uint32_t seq_ = 0;
  bool have_event_seq_ = false;
  uint32_t event_seq_ = 0;
  uint32_t event_gaps_ = 0;
  uint32_t retries_ = 0;
  std::deque<Received> events_;
  std::deque<Received> replies_;
};

template <class Req, class Rep>
bool BoardLink::call(const Req& req, Rep& reply, proto::Nack& nack) {
  const uint32_t seq = ++seq_;
  proto::EncodedFrame out;
  if (proto::encode_request(req, session_, seq, out) != proto::Status::ok)
    throw LinkError(std::string(Req::kName) + ": cannot encode the request");
  Received r;
  if (!exchange(out, Req::kType, seq, r, Req::kName))
    throw LinkError(std::string(Req::kName) + ": no reply after " +
                    std::to_string(max_retries + 1) + " attempts");
  const proto::Frame f = r.frame();
  if (proto::frame_is<proto::Nack>(r.header)) {
    if (proto::decode_message(f, nack) != proto::Status::ok)
      throw LinkError(std::string(Req::kName) + ": undecodable nack");
    return false;
  }
  if (proto::decode_message(f, reply) != proto::Status::ok)
    throw LinkError(std::string(Req::kName) + ": undecodable reply");
  return true;
}

template <class Req, class Rep>
Rep BoardLink::get(const Req& req) {
  Rep reply{};
  proto::Nack nack{};
  if (!call(req, reply, nack))
    throw LinkError(std::string(Req::kName) + ": nack " + proto::error_code_text(nack.code) +
                    " (offset " + std::to_string(nack.offset) + ", detail " +
                    std::to_string(nack.detail) + ")");
  return reply;
}

template <class Req>
uint32_t BoardLink::command(const Req& req) {
  return get<Req, proto::Ack>(req).value;
}

template <class E>
bool BoardLink::wait_event(E& out, double timeout_s) {
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    for (auto it = events_.begin(); it != events_.end(); ++it) {
      if (!proto::frame_is<E>(it->header)) continue;
      const bool ok = proto::decode_message(it->frame(), out) == proto::Status::ok;
      events_.erase(it);
      if (!ok) throw LinkError(std::string(E::kName) + ": undecodable event");
      return true;
    }
    const double left =
        timeout_s - std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (left <= 0) return false;
    const size_t before = events_.size();
    while (events_.size() == before) {
      const double rest = timeout_s - std::chrono::duration<double>(
                                          std::chrono::steady_clock::now() - t0).count();
      if (rest <= 0) break;
      pump(std::min(rest, 0.05));
    }
  }
}

}  // namespace onboard
