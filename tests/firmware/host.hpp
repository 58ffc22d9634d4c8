// A minimal host for the firmware tests: speaks the protocol to an App over the in-memory UART,
// polling the App itself (there is no other thread), and keeps every event it receives.
#pragma once
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "ahrs/app/app.hpp"
#include "ahrs/protocol/protocol.hpp"
#include "fakes.hpp"

namespace fw_test {

namespace proto = ahrs::protocol;

// A received frame, copied out of the decoder, with the device time at which it was seen.
struct Received {
  proto::FrameHeader header;
  std::vector<uint8_t> payload;
  uint64_t seen_us = 0;

  proto::Frame frame() const {
    proto::Frame f;
    f.header = header;
    f.payload = payload.data();
    f.payload_size = payload.size();
    return f;
  }
  template <class M>
  bool is() const {
    return proto::frame_is<M>(header);
  }
  template <class M>
  M as() const {
    M m{};
    EXPECT_TRUE(is<M>()) << "frame type " << int(static_cast<uint8_t>(header.type)) << " kind "
                         << int(static_cast<uint8_t>(header.kind));
    EXPECT_EQ(proto::decode_message(frame(), m), proto::Status::ok);
    return m;
  }
};

// The board and its fake hardware, plus the host side of the link.
class Bench {
 public:
  explicit Bench(ScriptedSensors::Script script, bool with_turntable = false,
                 uint32_t nv_size = 4096)
      : sensors(std::move(script)), nv(nv_size) {
    app = std::make_unique<ahrs::app::App>(sensors, clock, uart, nv,
                                           with_turntable ? &turntable : nullptr, "SN-TEST-0001",
                                           0x5eed1234u);
  }

  // The App holds references to the members: a Bench never moves (returned by elision only).
  Bench(const Bench&) = delete;
  Bench(Bench&&) = delete;

  // Power cycle: a new App on the same NV memory (the old one is gone), clock from zero.
  void reboot(uint32_t boot_id = 0x5eed5678u) {
    app.reset();
    uart.rx.clear();
    uart.tx.clear();
    clock.t_us = 0;
    decoder = proto::FrameDecoder{};
    app = std::make_unique<ahrs::app::App>(sensors, clock, uart, nv, nullptr, "SN-TEST-0001", boot_id);
  }

  // One main-loop turn of the board at the current device time, then the host reads the link.
  void poll() {
    app->poll();
    drain();
  }
  // Runs the board for `us` microseconds of device time in steps of `step_us`.
  void run_for(uint64_t us, uint64_t step_us = 1000) {
    const uint64_t end = clock.t_us + us;
    while (clock.t_us < end) {
      clock.t_us += step_us;
      poll();
    }
  }

  void drain() {
    for (uint8_t b : uart.tx) {
      const proto::FeedResult r = decoder.feed(b);
      if (r != proto::FeedResult::frame) continue;
      const proto::Frame& f = decoder.frame();
      Received rx;
      rx.header = f.header;
      rx.payload.assign(f.payload, f.payload + f.payload_size);
      rx.seen_us = clock.t_us;
      if (f.header.kind == proto::Kind::event) {
        events.push_back(std::move(rx));
      } else {
        replies.push_back(std::move(rx));
      }
    }
    raw_tx.insert(raw_tx.end(), uart.tx.begin(), uart.tx.end());
    uart.tx.clear();
  }

  // Puts raw bytes on the board's receive line.
  void send_bytes(const uint8_t* p, size_t n) { uart.rx.insert(uart.rx.end(), p, p + n); }

  template <class M>
  proto::EncodedFrame encode(const M& m, uint32_t session_id, uint32_t seq_no) {
    proto::EncodedFrame f;
    EXPECT_EQ(proto::encode_request(m, session_id, seq_no, f), proto::Status::ok);
    return f;
  }

  // Sends a request (with an explicit session and seq, or the bench's own) and polls the board
  // until the reply with that seq arrives. The clock does not move unless step_us > 0.
  template <class M>
  std::optional<Received> request_as(const M& m, uint32_t session_id, uint32_t seq_no,
                                     uint64_t step_us = 0, int max_polls = 100) {
    const proto::EncodedFrame f = encode(m, session_id, seq_no);
    send_bytes(f.bytes, f.size);
    return await_reply(seq_no, step_us, max_polls);
  }
  template <class M>
  std::optional<Received> request(const M& m, uint64_t step_us = 0, int max_polls = 100) {
    return request_as(m, session, ++seq, step_us, max_polls);
  }

  std::optional<Received> await_reply(uint32_t seq_no, uint64_t step_us = 0, int max_polls = 100) {
    for (int i = 0; i < max_polls; ++i) {
      clock.t_us += step_us;
      poll();
      for (size_t k = 0; k < replies.size(); ++k) {
        if (replies[k].header.seq == seq_no) {
          Received r = replies[k];
          replies.erase(replies.begin() + static_cast<long>(k));
          return r;
        }
      }
    }
    return std::nullopt;
  }

  // Opens a session; returns the Info reply.
  proto::Info hello(uint32_t session_id = 0xA5A5F00Du) {
    session = session_id;
    auto r = request(proto::Hello{});
    EXPECT_TRUE(r.has_value());
    if (!r) return proto::Info{};
    return r->as<proto::Info>();
  }

  // Events of one type received so far.
  template <class M>
  std::vector<M> events_of() const {
    std::vector<M> out;
    for (const Received& e : events)
      if (e.is<M>()) out.push_back(e.as<M>());
    return out;
  }
  template <class M>
  std::vector<const Received*> frames_of() const {
    std::vector<const Received*> out;
    for (const Received& e : events)
      if (e.is<M>()) out.push_back(&e);
    return out;
  }

  FakeClock clock;
  ScriptedSensors sensors;
  MemUart uart;
  MemNv nv;
  struct FakeTurntable : ahrs::app::Turntable {
    void hold(float h, float p, float r) override {
      ++holds;
      heading = h;
      pitch = p;
      roll = r;
    }
    void resume_manoeuvre() override { ++resumes; }
    int holds = 0, resumes = 0;
    float heading = 0, pitch = 0, roll = 0;
  } turntable;
  std::unique_ptr<ahrs::app::App> app;

  proto::FrameDecoder decoder;
  std::vector<Received> replies;
  std::vector<Received> events;
  std::vector<uint8_t> raw_tx;
  uint32_t session = 0;
  uint32_t seq = 0;
};

// Expects a nack with this code (and offset, when given) and returns it.
inline proto::Nack expect_nack(const std::optional<Received>& r, proto::ErrorCode code) {
  EXPECT_TRUE(r.has_value());
  if (!r) return proto::Nack{};
  EXPECT_TRUE(r->is<proto::Nack>()) << "expected a nack, got type "
                                    << int(static_cast<uint8_t>(r->header.type));
  if (!r->is<proto::Nack>()) return proto::Nack{};
  const proto::Nack n = r->as<proto::Nack>();
  EXPECT_EQ(static_cast<int>(n.code), static_cast<int>(code))
      << "nack " << proto::error_code_text(n.code) << ", expected " << proto::error_code_text(code);
  return n;
}

inline proto::Ack expect_ack(const std::optional<Received>& r) {
  EXPECT_TRUE(r.has_value());
  if (!r) return proto::Ack{};
  if (r->is<proto::Nack>()) {
    ADD_FAILURE() << "nack " << proto::error_code_text(r->as<proto::Nack>().code);
    return proto::Ack{};
  }
  return r->as<proto::Ack>();
}

}  // namespace fw_test
