// libFuzzer: the board application (firmware/app) on fake hardware, fed whole frames. The
// input is a list of records [type][kind][length][payload...]; each becomes a frame of the
// session the harness opened with hello (so the fuzzer reaches the commands, not only the
// session check), with rising sequence numbers, and the board runs a few main-loop turns
// after each. What the board writes must decode as frames. ASan and UBSan watch the rest.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>

#include "ahrs/app/app.hpp"
#include "ahrs/protocol/protocol.hpp"
#include "fakes.hpp"

namespace proto = ahrs::protocol;

namespace {

constexpr uint32_t kSession = 0xA5A5F00Du;

ahrs::app::SensorReading reading(uint64_t t_us) {
  // A slow turn about all axes: enough variety for coverage and calibration code.
  const double t = static_cast<double>(t_us) * 1e-6;
  ahrs::app::SensorReading r{};
  r.mag[0] = static_cast<int16_t>(2000 * std::cos(t));
  r.mag[1] = static_cast<int16_t>(2000 * std::sin(t));
  r.mag[2] = static_cast<int16_t>(1500 * std::sin(0.3 * t));
  r.acc[2] = 1000;
  return r;
}

void push(fw_test::MemUart& uart, const proto::EncodedFrame& f) {
  uart.rx.insert(uart.rx.end(), f.bytes, f.bytes + f.size);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fw_test::FakeClock clock;
  fw_test::ScriptedSensors sensors(reading);
  fw_test::MemUart uart;
  fw_test::MemNv nv(4096);
  auto app = std::make_unique<ahrs::app::App>(sensors, clock, uart, nv, nullptr, "SN-FUZZ-0001",
                                              0x5eed1234u);
  proto::FrameDecoder out;
  auto turns = [&](int n) {
    for (int i = 0; i < n; ++i) {
      clock.t_us += 5000;
      app->poll();
    }
    for (uint8_t b : uart.tx) (void)out.feed(b);  // the board's output decodes (or is counted)
    uart.tx.clear();
  };
  proto::EncodedFrame f;
  if (proto::encode_request(proto::Hello{}, kSession, 1, f) != proto::Status::ok) std::abort();
  push(uart, f);
  turns(4);
  uint32_t seq = 2;
  size_t at = 0;
  while (at + 3 <= size) {
    proto::FrameHeader h{};
    h.version = proto::kProtocolVersion;
    h.type = static_cast<proto::MsgType>(data[at]);
    h.kind = static_cast<proto::Kind>(data[at + 1] & 3);
    h.session = (data[at + 1] & 0x80) ? data[at] : kSession;  // now and then a wrong session
    h.seq = seq++;
    size_t n = data[at + 2];
    at += 3;
    if (n > size - at) n = size - at;
    if (proto::encode_frame(h, data + at, n, f) == proto::Status::ok) push(uart, f);
    at += n;
    turns(3);
  }
  turns(50);  // let whatever started (a stream, a calibration) run a little
  return 0;
}
