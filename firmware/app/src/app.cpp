// The App's main loop, link handling, sampling and streams. Request handlers are in
// commands.cpp, the calibration run's reporting in calibrate.cpp.
#include "ahrs/app/app.hpp"

#include "ahrs/app/heading.hpp"
#include "ahrs/protocol/crc32c.hpp"
#include "ahrs/protocol/message.hpp"
#include "ahrs/protocol/registry.hpp"

namespace ahrs::app {

namespace proto = ahrs::protocol;

namespace {

// Calls App::on() for whichever message dispatch() decoded.
struct Dispatch {
  App& app;
  template <class M>
  void operator()(const M& m, const proto::FrameHeader& h) {
    app.on(m, h);
  }
};

// Appends text (and optionally a decimal number) to a log line, truncating at the limit.
void append(char* out, size_t cap, const char* text) {
  size_t n = 0;
  while (n < cap - 1 && out[n] != '\0') ++n;
  for (size_t i = 0; text[i] != '\0' && n < cap - 1; ++i) out[n++] = text[i];
  out[n] = '\0';
}
void append_number(char* out, size_t cap, uint32_t v) {
  char digits[11];
  int k = 10;
  digits[k] = '\0';
  do {
    digits[--k] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v != 0 && k > 0);
  append(out, cap, digits + k);
}

}  // namespace

App::App(Sensors& sensors, Clock& clock, Uart& uart, NvStorage& nv, Turntable* turntable,
         const char* serial, uint32_t boot_id)
    : sensors_(sensors), clock_(clock), uart_(uart), turntable_(turntable), boot_id_(boot_id),
      store_(nv) {
  size_t i = 0;
  for (; serial != nullptr && serial[i] != '\0' && i < proto::kSerialMax; ++i) serial_[i] = serial[i];
  serial_[i] = '\0';
}

void App::boot() {
  if (booted_) return;
  booted_ = true;
  const uint64_t now = clock_.now_us();
  sensor_info_ = sensors_.info();
  sensor_info_.model[sizeof sensor_info_.model - 1] = '\0';
  store_.scan();
  CalibrationRecord rec;
  if (store_.load(rec)) make_active(rec, store_.newest());
  if (boot_id_ == 0) {
    // No hardware entropy in the interface: mix what differs between boots (time to reach this
    // point, sensor noise, the stored sequence numbers) into a non-zero id.
    uint32_t h = proto::crc32c(reinterpret_cast<const uint8_t*>(serial_), sizeof serial_);
    SensorReading r{};
    if (sensors_.read(now, r)) h = proto::crc32c_sample(h, r.mag, r.acc);
    uint8_t extra[16];
    for (int k = 0; k < 8; ++k) extra[k] = static_cast<uint8_t>(now >> (8 * k));
    for (int k = 0; k < 4; ++k) extra[8 + k] = static_cast<uint8_t>(store_.slot(0).sequence >> (8 * k));
    for (int k = 0; k < 4; ++k) extra[12 + k] = static_cast<uint8_t>(store_.slot(1).sequence >> (8 * k));
    h = proto::crc32c(extra, sizeof extra, h);
    boot_id_ = h == 0 ? 1u : h;
  }
  next_dataset_id_ = boot_id_;
  (void)sampler_.set_rate(kDefaultRateHz, now);
  // One delimiter first (PROTOCOL.md section 2): it ends whatever partial frame the host's
  // decoder holds from before the reset, so the boot log that follows is not lost with it.
  const uint8_t delimiter = 0x00;
  (void)tx_.push(&delimiter, 1, TxQueue::Priority::reply);
  char version[proto::kLogTextMax + 1] = "ahrs firmware ";
  append_number(version, sizeof version, kFirmwareMajor);
  append(version, sizeof version, ".");
  append_number(version, sizeof version, kFirmwareMinor);
  append(version, sizeof version, ".");
  append_number(version, sizeof version, kFirmwarePatch);
  log(proto::LogLevel::info, proto::log_code::boot, version, 0, false);
  for (uint32_t s = 0; s < kSlotCount; ++s) {
    if (store_.slot(s).state != SlotState::corrupt) continue;
    char text[proto::kLogTextMax + 1] = "slot ";
    append_number(text, sizeof text, s);
    append(text, sizeof text, ": ");
    append(text, sizeof text, slot_fault_text(store_.slot(s).fault));
    append(text, sizeof text, ", not used");
    log(proto::LogLevel::warning, proto::log_code::slot_corrupt, text, 0, false);
  }
}

bool App::poll() {
  boot();
  receive();
  sample(clock_.now_us());
  calibration_work(clock_.now_us());
  tx_.drain(uart_);
  return job_.fitting();
}

// ---- link ----------------------------------------------------------------------------------

void App::receive() {
  uint8_t buf[kRxChunk];
  // Bounded: at most a few chunks per poll, so a flood of bytes cannot starve sampling.
  for (int round = 0; round < 8; ++round) {
    const size_t n = uart_.read(buf, sizeof buf);
    if (n == 0 || n > sizeof buf) return;
    for (size_t i = 0; i < n; ++i) {
      const proto::FeedResult r = decoder_.feed(buf[i]);
      if (r == proto::FeedResult::frame) {
        handle_frame(decoder_.frame());
      } else if (r == proto::FeedResult::error && decoder_.last_error() == proto::Status::bad_version) {
        handle_bad_version(decoder_.frame());
      }
    }
    tx_.drain(uart_);  // replies out before reading more, so the Uart never backs up for long
  }
}

void App::handle_bad_version(const proto::Frame& f) {
  // A request in a version this board does not speak: tell the host which ones it does.
  if (f.header.kind != proto::Kind::request) return;
  proto::Nack n;
  n.request_type = f.header.type;
  n.code = proto::ErrorCode::unsupported_version;
  n.detail = static_cast<uint32_t>(proto::kProtocolVersion) |
             (static_cast<uint32_t>(proto::kProtocolVersion) << 8);
  proto::FrameHeader h = f.header;
  h.version = proto::kProtocolVersion;
  replied_ = false;
  send_reply(proto::encode_reply(n, h, reply_));
}

void App::handle_frame(const proto::Frame& f) {
  switch (cache_.admit(f)) {
    case proto::SessionCache::Action::ignore:
      return;
    case proto::SessionCache::Action::replay:
      ++counters_.replays;
      if (!tx_.push(cache_.reply(), cache_.reply_size(), TxQueue::Priority::reply))
        ++counters_.replies_dropped;
      return;
    case proto::SessionCache::Action::reject_session:
      ++counters_.rejected;
      nack(f.header, proto::ErrorCode::bad_session, proto::kNoOffset, cache_.session());
      return;
    case proto::SessionCache::Action::reject_reused:
      ++counters_.rejected;
      nack(f.header, proto::ErrorCode::sequence_reused);
      return;
    case proto::SessionCache::Action::execute:
    case proto::SessionCache::Action::open_session:
      break;
  }
  ++counters_.requests;
  replied_ = false;
  Dispatch d{*this};
  proto::DecodeError err;
  const proto::Status st = proto::dispatch(f, d, &err);
  if (st != proto::Status::ok) {
    const proto::ErrorCode code = proto::nack_code(st);
    // bad_length: detail = the payload length received.
    nack(f.header, code, err.offset,
         code == proto::ErrorCode::bad_length ? static_cast<uint32_t>(f.payload_size) : 0u);
  }
  // Every executed request has exactly one reply, which a retry must receive unchanged.
  if (replied_) (void)cache_.store(f, reply_.bytes, reply_.size);
}

void App::send_reply(proto::Status encoded) {
  if (encoded != proto::Status::ok) {
    // Cannot happen for values the board produced itself (they are range-checked first).
    reply_.size = 0;
    return;
  }
  replied_ = true;
  if (tx_.push(reply_.bytes, reply_.size, TxQueue::Priority::reply)) return;
  tx_.drain(uart_);
  if (!tx_.push(reply_.bytes, reply_.size, TxQueue::Priority::reply)) ++counters_.replies_dropped;
}

bool App::send_event(proto::Status encoded, TxQueue::Priority prio) {
  if (encoded != proto::Status::ok) return false;
  ++event_seq_;  // counts every event frame, sent or dropped, so the host sees the gap
  if (tx_.push(event_.bytes, event_.size, prio)) return true;
  // A burst (catch-up samples after a late poll) may fill the queue while the Uart could take
  // more: move bytes out and try once more before dropping.
  tx_.drain(uart_);
  if (tx_.push(event_.bytes, event_.size, prio)) return true;
  ++counters_.events_dropped;
  return false;
}

void App::ack(const proto::FrameHeader& h, uint32_t value) {
  proto::Ack a;
  a.request_type = h.type;
  a.value = value;
  send_reply(proto::encode_reply(a, h, reply_));
}

void App::nack(const proto::FrameHeader& h, proto::ErrorCode code, uint16_t offset, uint32_t detail) {
  proto::Nack n;
  n.request_type = h.type;
  n.code = code;
  n.offset = offset;
  n.detail = detail;
  send_reply(proto::encode_reply(n, h, reply_));
}

void App::log(proto::LogLevel level, uint16_t code, const char* text, uint32_t number,
              bool with_number) {
  proto::Log l;
  l.level = level;
  l.code = code;
  append(l.text, sizeof l.text, text);
  if (with_number) append_number(l.text, sizeof l.text, number);
  // Warnings are rate limited (warn_rate_limited) and must get through a link saturated by
  // streams, which is exactly when they matter: they may use the reply reserve.
  (void)send_event(proto::encode_event(l, cache_.session(), event_seq_, event_),
                   level >= proto::LogLevel::warning ? TxQueue::Priority::reply
                                                     : TxQueue::Priority::event);
}

// ---- sampling and streams ------------------------------------------------------------------

void App::sample(uint64_t now_us) {
  Sampler::Tick tick;
  // Bounded catch-up per poll (the rest comes next poll); the sampler itself skips ticks older
  // than kMaxCatchUpUs.
  for (int k = 0; k < kMaxSamplesPerPoll && sampler_.due(now_us, tick); ++k) {
    sample_seq_ += tick.skipped;
    const uint32_t seq = sample_seq_++;
    SensorReading r{};
    if (!sensors_.read(tick.time_us, r)) {
      ++counters_.sensor_failures;
      continue;
    }
    ++counters_.samples;
    if (job_.collecting()) job_.add_sample(r);
    stream(r, tick.time_us, seq);
  }
  warn_rate_limited(now_us);
}

void App::stream(const SensorReading& r, uint64_t t_us, uint32_t seq) {
  if (raw_on_ && raw_count_++ % raw_divider_ == 0) {
    proto::RawSample m;
    m.device_time_us = t_us;
    m.sequence = seq;
    for (int i = 0; i < 3; ++i) {
      m.mag[i] = r.mag[i];
      m.acc[i] = r.acc[i];
      m.gyro[i] = r.gyro[i];
    }
    m.temperature_centi = r.temperature_centi;
    m.mag_scale = sensor_info_.mag_scale;
    m.acc_scale = sensor_info_.acc_scale;
    m.gyro_scale = sensor_info_.gyro_scale;
    (void)send_event(proto::encode_event(m, cache_.session(), event_seq_, event_),
                     TxQueue::Priority::event);
  }
  if (heading_on_ && heading_count_++ % heading_divider_ == 0) {
    const bool calibrated = active_.source != CalSource::none;
    const ahrs::core::Vec3f field =
        calibrated ? apply_calibration(active_, r.mag)
                   : ahrs::core::Vec3f{static_cast<float>(r.mag[0]), static_cast<float>(r.mag[1]),
                                       static_cast<float>(r.mag[2])};
    const ahrs::core::Vec3f acc{static_cast<float>(r.acc[0]), static_cast<float>(r.acc[1]),
                                static_cast<float>(r.acc[2])};
    const Attitude a = tilt_compensated(acc, field);
    proto::HeadingSample m;
    m.device_time_us = t_us;
    m.sequence = seq;
    m.heading_deg = heading_ref_ == proto::HeadingReference::true_north
                        ? wrap_360(a.heading_deg + declination_deg_)
                        : a.heading_deg;
    m.pitch_deg = a.pitch_deg;
    m.roll_deg = a.roll_deg;
    m.gyro_rate_dps = rate_magnitude(r.gyro, sensor_info_.gyro_scale);
    m.calibrated = calibrated;
    m.reference = heading_ref_;
    (void)send_event(proto::encode_event(m, cache_.session(), event_seq_, event_),
                     TxQueue::Priority::event);
  }
}

uint32_t App::link_rejects() const {
  const proto::DecoderCounters& d = decoder_.counters();
  return d.crc_errors + d.oversize + d.short_frames + d.bad_header;
}

void App::warn_rate_limited(uint64_t now_us) {
  // At most one warning per second for each kind of loss, carrying the running total.
  if (now_us - last_warning_us_ < kLogIntervalUs) return;
  if (counters_.events_dropped != dropped_logged_) {
    dropped_logged_ = counters_.events_dropped;
    last_warning_us_ = now_us;
    log(proto::LogLevel::warning, proto::log_code::stream_overrun, "link too slow, frames dropped: ",
        dropped_logged_, true);
  } else if (link_rejects() != link_rejects_logged_) {
    link_rejects_logged_ = link_rejects();
    last_warning_us_ = now_us;
    log(proto::LogLevel::warning, proto::log_code::link_error, "frames rejected (CRC, size), total: ",
        link_rejects_logged_, true);
  } else if (counters_.sensor_failures != sensor_failures_logged_) {
    sensor_failures_logged_ = counters_.sensor_failures;
    last_warning_us_ = now_us;
    log(proto::LogLevel::warning, proto::log_code::sensor_fault, "sensor read failed, total: ",
        sensor_failures_logged_, true);
  }
}

}  // namespace ahrs::app
