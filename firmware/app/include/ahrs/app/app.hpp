// The board's firmware application: one object that owns every buffer, driven by poll() from the
// main loop, talking to the hardware only through the interfaces of hal.hpp (passed by
// reference; no globals), so the very same code runs on the Cortex-M4F and in the emulator.
//
// Each poll():
//   1. reads the bytes the Uart has, decodes frames (ahrs_protocol) and executes requests under
//      the session rule (SessionCache: a repeated request is answered from the cached reply and
//      never executed twice, a new session never sees an old reply);
//   2. takes every sensor sample that is due (Sampler: device time from the Clock), feeds the
//      calibration dataset while one is collected, and queues raw/heading stream events;
//   3. does one bounded piece of the on-device calibration (CalJob), reports progress and, at
//      the end, the result, which passes the quality gate (quality.hpp) before it becomes active;
//   4. moves queued bytes to the Uart without ever blocking (TxQueue: a frame that does not fit
//      is dropped and counted; the host sees the gap in the sequence numbers).
// poll() returns true while calibration work is pending: the main loop must then call it again
// at once (never idle or sleep while the GA runs; its cost is measured on the board).
//
// Memory: the App holds about 66 KB (the 48 KB dataset, the GA's ~14 KB, 2 KB transmit queue,
// frame buffers), so the ports give it static storage (e.g. `static ahrs::app::App app(...)`),
// never a small stack.
#pragma once
#include <cstddef>
#include <cstdint>

#include "ahrs/app/cal_job.hpp"
#include "ahrs/app/cal_store.hpp"
#include "ahrs/app/calibration.hpp"
#include "ahrs/hal/hal.hpp"
#include "ahrs/app/sampler.hpp"
#include "ahrs/app/tx_queue.hpp"
#include "ahrs/protocol/frame.hpp"
#include "ahrs/protocol/msg_calibration.hpp"
#include "ahrs/protocol/msg_dataset.hpp"
#include "ahrs/protocol/msg_emulator.hpp"
#include "ahrs/protocol/msg_link.hpp"
#include "ahrs/protocol/msg_stream.hpp"
#include "ahrs/protocol/session.hpp"
#include "ahrs/version.hpp"

namespace ahrs::app {

// The project's version (top-level CMakeLists.txt), which every host program's --version prints.
inline constexpr uint8_t kFirmwareMajor = ahrs::kVersionMajor;
inline constexpr uint8_t kFirmwareMinor = ahrs::kVersionMinor;
inline constexpr uint8_t kFirmwarePatch = ahrs::kVersionPatch;
inline constexpr size_t kRxChunk = 64;                  // bytes read from the Uart per call
inline constexpr uint64_t kLogIntervalUs = 1000000;     // rate limit of repeated warnings
inline constexpr int kMaxSamplesPerPoll = 64;           // catch-up bound of one poll()

struct AppCounters {
  uint32_t samples = 0;            // sensor samples taken
  uint32_t sensor_failures = 0;    // Sensors::read returned false
  uint32_t requests = 0;           // requests executed
  uint32_t replays = 0;            // repeated requests answered from the cached reply
  uint32_t rejected = 0;           // requests refused by the session rule
  uint32_t events_dropped = 0;     // stream/progress/log frames dropped: Uart full
  uint32_t replies_dropped = 0;    // replies dropped: Uart full (the host's retry gets the cache)
};

class App {
 public:
  // serial: the board serial number (up to 24 characters, copied). boot_id 0: derived at boot
  // from the clock, the first sensor reading and the NV contents (a real port passes a hardware
  // random number when it has one).
  App(Sensors& sensors, Clock& clock, Uart& uart, NvStorage& nv, Turntable* turntable,
      const char* serial, uint32_t boot_id = 0);

  App(const App&) = delete;
  App& operator=(const App&) = delete;

  // Loads the newest valid calibration, reports corrupt slots and announces the boot. Called by
  // the first poll() when not called before; idempotent.
  void boot();

  // One turn of the main loop. True while calibration work is pending (do not sleep).
  bool poll();

  // For the ports: sets the sample rate as set_sample_rate does (e.g. ahrs-emu --rate at boot).
  // False when out of range (kMinRateHz..kMaxRateHz) or while a calibration collects or fits.
  [[nodiscard]] bool set_sample_rate(uint32_t rate_hz);

  // Emulator fault injection only: called with the GA result right after the run, before it is
  // checked, reported and applied (e.g. to change one gene so host verification must fail).
  using ResultHook = void (*)(void* ctx, ahrs::core::GaResult& result);
  void set_result_hook(ResultHook hook, void* ctx) {
    result_hook_ = hook;
    result_ctx_ = ctx;
  }

  // For the ports, tests and the emulator's diagnostics.
  const AppCounters& counters() const { return counters_; }
  const ahrs::protocol::DecoderCounters& link_counters() const { return decoder_.counters(); }
  const CalibrationRecord& active_calibration() const { return active_; }
  ahrs::protocol::CalState cal_state() const;
  const CalJob& job() const { return job_; }
  const CalStore& store() const { return store_; }
  const Sampler& sampler() const { return sampler_; }
  uint32_t boot_id() const { return boot_id_; }
  uint32_t sample_sequence() const { return sample_seq_; }

  // Message handlers, one per request (commands.cpp). Public only so that the protocol
  // library's dispatch() can reach them; not meant to be called directly.
  void on(const ahrs::protocol::Hello& m, const ahrs::protocol::FrameHeader& h);
  void on(const ahrs::protocol::Ping& m, const ahrs::protocol::FrameHeader& h);
  void on(const ahrs::protocol::SetSampleRate& m, const ahrs::protocol::FrameHeader& h);
  void on(const ahrs::protocol::RawStream& m, const ahrs::protocol::FrameHeader& h);
  void on(const ahrs::protocol::HeadingStream& m, const ahrs::protocol::FrameHeader& h);
  void on(const ahrs::protocol::CalStart& m, const ahrs::protocol::FrameHeader& h);
  void on(const ahrs::protocol::CalStartVertical& m, const ahrs::protocol::FrameHeader& h);
  void on(const ahrs::protocol::CalStatus& m, const ahrs::protocol::FrameHeader& h);
  void on(const ahrs::protocol::CalResultGet& m, const ahrs::protocol::FrameHeader& h);
  void on(const ahrs::protocol::CalCancel& m, const ahrs::protocol::FrameHeader& h);
  void on(const ahrs::protocol::CalGet& m, const ahrs::protocol::FrameHeader& h);
  void on(const ahrs::protocol::CalSet& m, const ahrs::protocol::FrameHeader& h);
  void on(const ahrs::protocol::CalStore& m, const ahrs::protocol::FrameHeader& h);
  void on(const ahrs::protocol::CalErase& m, const ahrs::protocol::FrameHeader& h);
  void on(const ahrs::protocol::DatasetInfoGet& m, const ahrs::protocol::FrameHeader& h);
  void on(const ahrs::protocol::DatasetRead& m, const ahrs::protocol::FrameHeader& h);
  void on(const ahrs::protocol::Turntable& m, const ahrs::protocol::FrameHeader& h);
  // Any message that is not a request the board executes (e.g. a reply sent to the board).
  template <class M>
  void on(const M&, const ahrs::protocol::FrameHeader& h) {
    nack(h, ahrs::protocol::ErrorCode::unknown_message);
  }

 private:
  // Link (app.cpp).
  void receive();
  void handle_frame(const ahrs::protocol::Frame& f);
  void handle_bad_version(const ahrs::protocol::Frame& f);
  void ack(const ahrs::protocol::FrameHeader& h, uint32_t value = 0);
  void nack(const ahrs::protocol::FrameHeader& h, ahrs::protocol::ErrorCode code,
            uint16_t offset = 0xffff, uint32_t detail = 0);
  // Sends the frame in reply_ (a reply) / event_ (an event, +1 event sequence).
  void send_reply(ahrs::protocol::Status encoded);
  bool send_event(ahrs::protocol::Status encoded, TxQueue::Priority prio);
  void log(ahrs::protocol::LogLevel level, uint16_t code, const char* text, uint32_t number,
           bool with_number);

  // Sampling and streams (app.cpp).
  void sample(uint64_t now_us);
  void stream(const SensorReading& r, uint64_t t_us, uint32_t seq);
  void warn_rate_limited(uint64_t now_us);
  uint32_t link_rejects() const;

  // cal_start and cal_start_vertical (commands.cpp); sin_inclination null for cal_start.
  void start_calibration(const ahrs::protocol::CalStart& m, const ahrs::protocol::FrameHeader& h,
                         const float* sin_inclination);
  // Calibration (calibrate.cpp).
  void calibration_work(uint64_t now_us);
  void report_progress(uint64_t now_us);
  void end_of_run();
  void make_active(const CalibrationRecord& c, int slot);
  ahrs::protocol::CalProgress progress_message(uint64_t now_us) const;
  void fill_info(ahrs::protocol::Info& info) const;
  void fill_params(ahrs::protocol::CalParams& p) const;

  Sensors& sensors_;
  Clock& clock_;
  Uart& uart_;
  Turntable* turntable_;
  SensorInfo sensor_info_{};
  char serial_[ahrs::protocol::kSerialMax + 1] = {};
  uint32_t boot_id_;
  bool booted_ = false;

  ahrs::protocol::FrameDecoder decoder_{};   // 272-byte frame buffer
  ahrs::protocol::SessionCache cache_{};     // the last reply, 275 bytes
  TxQueue tx_{};                             // 2 KB ring
  ahrs::protocol::EncodedFrame reply_{};     // the reply being built, 275 bytes
  ahrs::protocol::EncodedFrame event_{};     // the event being built, 275 bytes
  bool replied_ = false;                     // a handler produced reply_
  uint32_t event_seq_ = 0;

  Sampler sampler_{};
  uint32_t sample_seq_ = 0;                  // +1 per sensor sample (and per skipped tick)
  bool raw_on_ = false;
  uint16_t raw_divider_ = 1;
  uint32_t raw_count_ = 0;
  bool heading_on_ = false;
  uint16_t heading_divider_ = 1;
  uint32_t heading_count_ = 0;
  ahrs::protocol::HeadingReference heading_ref_ = ahrs::protocol::HeadingReference::magnetic;
  float declination_deg_ = 0.0f;

  CalJob job_{};                             // the dataset (48 KB) and the GA
  ahrs::protocol::CalStart run_settings_{};  // the last cal_start, as the host sent it
  ahrs::protocol::CalResult last_result_{};  // the last run's outcome
  bool has_result_ = false;
  uint32_t next_dataset_id_ = 0;

  CalStore store_;
  CalibrationRecord active_{};               // source none: uncalibrated
  int active_slot_ = -1;                     // slot the active calibration was loaded/stored in

  ResultHook result_hook_ = nullptr;
  void* result_ctx_ = nullptr;
  AppCounters counters_{};
  uint32_t dropped_logged_ = 0;
  uint32_t sensor_failures_logged_ = 0;
  uint32_t link_rejects_logged_ = 0;
  uint64_t last_warning_us_ = 0;
};

}  // namespace ahrs::app
