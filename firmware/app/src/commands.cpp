// Request handlers: one App::on() per request of the protocol. Each validates its fields (a bad
// one is refused with nack bad_value and the field's payload offset, and nothing is executed),
// then acts and replies exactly once. The session rule is applied before any of these runs
// (App::handle_frame), so none of them needs to care about retries.
#include "ahrs/app/app.hpp"
#include "ahrs/app/quality.hpp"
#include "ahrs/app/run_settings.hpp"
#include "ahrs/protocol/codec.hpp"
#include "ahrs/protocol/message.hpp"

namespace ahrs::app {

namespace proto = ahrs::protocol;
using proto::ErrorCode;
using proto::FrameHeader;

namespace {

bool in(float v, float lo, float hi) { return v >= lo && v <= hi; }

// The first field of a cal_start the board cannot run, or nullptr (the ranges of
// ahrs::core::validate, checked field by field so the nack can name the field).
const void* bad_cal_start_field(const proto::CalStart& m) {
  if (m.dataset_size < ahrs::core::kGeneCount || m.dataset_size > ahrs::core::kDatasetCapacity)
    return &m.dataset_size;
  if (m.sample_divider < 1) return &m.sample_divider;
  // Any set of genes (0: chosen by coverage), but not bits beyond the nine.
  if ((m.gene_mask & ~proto::kAllGenes) != 0) return &m.gene_mask;
  if (m.population < ahrs::core::kMinPopulation || m.population > ahrs::core::kMaxPopulation)
    return &m.population;
  if (m.subset < ahrs::core::kMinSubset || m.subset > ahrs::core::kMaxSubset ||
      m.subset > m.dataset_size)
    return &m.subset;
  if (m.generations < 1 || m.generations > ahrs::core::kMaxGenerations) return &m.generations;
  if (m.elite + 2u > m.population) return &m.elite;
  if (!in(m.mutation_probability, 0.0f, 1.0f)) return &m.mutation_probability;
  if (!in(m.crossover_probability, 0.0f, 1.0f)) return &m.crossover_probability;
  if (!(m.h0 > 0.0f && m.h0 <= 1.0f)) return &m.h0;
  if (!(m.tolerance > 0.0f && m.tolerance < m.h0)) return &m.tolerance;
  if (m.selection == proto::Selection::tournament &&
      (m.tournament_size < 2 || m.tournament_size > m.population))
    return &m.tournament_size;
  if (!(m.bound_bias > 0.0f && m.bound_bias <= 100.0f)) return &m.bound_bias;
  if (!(m.bound_gain > 0.0f && m.bound_gain < 1.0f)) return &m.bound_gain;
  if (!(m.bound_misalignment > 0.0f && m.bound_misalignment <= 1.0f)) return &m.bound_misalignment;
  if (!(m.field_ut >= 0.0f)) return &m.field_ut;
  // The accelerometer term needs a weight; 100 already lets the dip outweigh the magnitude.
  if (!(m.accel_weight >= 0.0f && m.accel_weight <= 100.0f)) return &m.accel_weight;
  if (m.use_accelerometer && !(m.accel_weight > 0.0f)) return &m.accel_weight;
  // Beyond 60° hardly a dozen directions fit on the sphere.
  if (!in(m.min_angle_deg, 0.0f, 60.0f)) return &m.min_angle_deg;
  if (!in(m.coverage_target, 0.0f, 1.0f)) return &m.coverage_target;
  return bad_method_field(m);
}

}  // namespace

void App::on(const proto::Hello& m, const FrameHeader& h) {
  if (m.min_version > m.max_version) {
    cache_.reset();  // a refused hello opens no session, whatever the reason
    return nack(h, ErrorCode::bad_value, payload_offset(m, &m.max_version));
  }
  if (m.min_version > proto::kProtocolVersion || m.max_version < proto::kProtocolVersion) {
    cache_.reset();  // no common version: no session opens
    return nack(h, ErrorCode::unsupported_version, proto::kNoOffset,
                static_cast<uint32_t>(proto::kProtocolVersion) |
                    (static_cast<uint32_t>(proto::kProtocolVersion) << 8));
  }
  // A new session starts with both streams stopped (PROTOCOL.md section 6): the new host has
  // not asked for them.
  raw_on_ = false;
  heading_on_ = false;
  proto::Info info;
  fill_info(info);
  send_reply(proto::encode_reply(info, h, reply_));
}

void App::on(const proto::Ping&, const FrameHeader& h) {
  proto::PingReply r;
  r.device_time_us = clock_.now_us();
  send_reply(proto::encode_reply(r, h, reply_));
}

void App::on(const proto::SetSampleRate& m, const FrameHeader& h) {
  if (m.rate_hz < kMinRateHz || m.rate_hz > kMaxRateHz)
    return nack(h, ErrorCode::bad_value, payload_offset(m, &m.rate_hz), kMaxRateHz);
  // The dataset of a run is collected at one rate.
  if (!set_sample_rate(m.rate_hz)) return nack(h, ErrorCode::busy);
  ack(h, m.rate_hz);
}

bool App::set_sample_rate(uint32_t rate_hz) {
  if (job_.active()) return false;
  return sampler_.set_rate(rate_hz, clock_.now_us());
}

void App::on(const proto::RawStream& m, const FrameHeader& h) {
  if (m.divider < 1) return nack(h, ErrorCode::bad_value, payload_offset(m, &m.divider), 1);
  raw_on_ = m.enable;
  raw_divider_ = m.divider;
  raw_count_ = 0;
  ack(h);
}

void App::on(const proto::HeadingStream& m, const FrameHeader& h) {
  if (m.divider < 1) return nack(h, ErrorCode::bad_value, payload_offset(m, &m.divider), 1);
  if (!in(m.declination_deg, -180.0f, 180.0f))
    return nack(h, ErrorCode::bad_value, payload_offset(m, &m.declination_deg));
  heading_on_ = m.enable;
  heading_divider_ = m.divider;
  heading_count_ = 0;
  heading_ref_ = m.reference;
  declination_deg_ = m.declination_deg;
  ack(h);
}

void App::on(const proto::CalStart& m, const FrameHeader& h) { start_calibration(m, h, nullptr); }

void App::on(const proto::CalStartVertical& m, const FrameHeader& h) {
  // The dip needs gravity: a board without an accelerometer does not take the request (its
  // capability bit is clear), rather than collect and fit only to fail at the end.
  if (!(sensor_info_.acc_scale > 0.0f)) return nack(h, ErrorCode::unknown_message);
  if (!in(m.sin_inclination, -ahrs::core::kMaxSinInclination, ahrs::core::kMaxSinInclination))
    return nack(h, ErrorCode::bad_value, payload_offset(m, &m.sin_inclination));
  // `start` is the payload's first field: cal_start's offsets are this message's too.
  start_calibration(m.start, h, &m.sin_inclination);
}

// cal_start, and cal_start_vertical with the inclination's sine.
void App::start_calibration(const proto::CalStart& m, const FrameHeader& h,
                            const float* sin_inclination) {
  if (job_.active()) return nack(h, ErrorCode::busy);
  if (const void* bad = bad_cal_start_field(m)) return nack(h, ErrorCode::bad_value, payload_offset(m, bad));
  CalJobSettings s;
  s.ga = ga_settings_of(m);
  s.gene_mask = m.gene_mask;
  s.min_angle_deg = m.min_angle_deg;
  s.sample_count = m.dataset_size;
  s.sample_divider = m.sample_divider;
  s.collect_timeout_us = static_cast<uint64_t>(m.collect_timeout_s) * 1000000u;
  s.field_counts = m.field_ut > 0.0f ? m.field_ut / sensor_info_.mag_scale : 0.0f;
  s.coverage_target = m.coverage_target;
  s.refine_iterations = refine_iterations_of(m);
  s.vertical = sin_inclination != nullptr;
  s.sin_inclination = sin_inclination ? *sin_inclination : 0.0f;
  uint32_t id = ++next_dataset_id_;
  if (id == 0) id = ++next_dataset_id_;  // 0 means "no dataset"
  if (job_.start(s, sensor_info_, id, clock_.now_us()) != ahrs::core::Status::ok)
    return nack(h, ErrorCode::bad_value);  // a combination the field checks above let through
  run_settings_ = m;
  ack(h, id);
}

void App::on(const proto::CalStatus&, const FrameHeader& h) {
  const proto::CalProgress p = progress_message(clock_.now_us());
  send_reply(proto::encode_reply(p, h, reply_));
}

void App::on(const proto::CalResultGet&, const FrameHeader& h) {
  if (!has_result_) return nack(h, ErrorCode::no_dataset, proto::kNoOffset, job_.dataset_id());
  send_reply(proto::encode_reply(last_result_, h, reply_));
}

void App::on(const proto::CalCancel&, const FrameHeader& h) {
  if (!job_.active()) return nack(h, ErrorCode::not_running);
  job_.cancel();  // the cal_result event (status cancelled) follows from calibration_work()
  ack(h);
}

void App::on(const proto::CalGet&, const FrameHeader& h) {
  proto::CalStateReply r;
  r.state = cal_state();
  r.active_slot = r.state == proto::CalState::stored ? static_cast<uint8_t>(active_slot_) : proto::kNoSlot;
  fill_params(r.params);
  for (uint32_t i = 0; i < kSlotCount; ++i) {
    r.slots[i].state = store_.slot(i).state;
    r.slots[i].sequence = store_.slot(i).sequence;
  }
  send_reply(proto::encode_reply(r, h, reply_));
}

void App::on(const proto::CalSet& m, const FrameHeader& h) {
  const proto::CalParams& p = m.params;
  if (p.source == proto::CalSource::none) return nack(h, ErrorCode::bad_value, payload_offset(m, &p.source));
  if ((p.gene_mask & ~proto::kAllGenes) != 0) return nack(h, ErrorCode::bad_value, payload_offset(m, &p.gene_mask));
  if (!(p.scale > 0.0f)) return nack(h, ErrorCode::bad_value, payload_offset(m, &p.scale));
  if (job_.active()) return nack(h, ErrorCode::busy);  // the run's result would replace it
  CalibrationRecord c;
  for (int i = 0; i < ahrs::core::kGeneCount; ++i) c.genes.s[i] = p.genes[i];
  for (int i = 0; i < 3; ++i) c.norm.centre[i] = p.centre[i];
  c.norm.scale = p.scale;
  c.fitness_rms = p.rms;
  c.dataset_id = p.dataset_id;
  c.source = p.source;
  c.method = p.method;
  c.gene_mask = p.gene_mask;
  const GateVerdict v = gate_upload(c);
  if (v.status != ErrorCode::ok) return nack(h, v.status, proto::kNoOffset, v.detail);
  make_active(c, -1);
  ack(h);
}

void App::on(const proto::CalStore& m, const FrameHeader& h) {
  if (m.slot != 0 && m.slot != 1 && m.slot != proto::kAutoSlot)
    return nack(h, ErrorCode::bad_value, payload_offset(m, &m.slot));
  if (job_.active()) return nack(h, ErrorCode::busy);
  if (active_.source == CalSource::none) return nack(h, ErrorCode::not_calibrated);
  const int slot = m.slot == proto::kAutoSlot ? kAnySlot : static_cast<int>(m.slot);
  const StoreStatus st = store_.store(active_, slot);
  if (st != StoreStatus::ok) {
    if (active_slot_ >= 0 && store_.slot(static_cast<uint32_t>(active_slot_)).state != SlotState::valid)
      active_slot_ = -1;
    return nack(h, ErrorCode::storage_failure, proto::kNoOffset, store_.last_target());
  }
  active_slot_ = store_.newest();
  proto::CalStored r;
  r.slot = static_cast<uint8_t>(active_slot_);
  r.sequence = store_.slot(static_cast<uint32_t>(active_slot_)).sequence;
  send_reply(proto::encode_reply(r, h, reply_));
}

void App::on(const proto::CalErase& m, const FrameHeader& h) {
  if (m.slot != 0 && m.slot != 1 && m.slot != proto::kAutoSlot)
    return nack(h, ErrorCode::bad_value, payload_offset(m, &m.slot));
  if (job_.active()) return nack(h, ErrorCode::busy);
  uint32_t erased = 0;
  const StoreStatus st = store_.erase(m.slot == proto::kAutoSlot ? kAnySlot : static_cast<int>(m.slot), erased);
  // The calibration stays applied; it is just no longer the stored one.
  if (active_slot_ >= 0 && (erased & (1u << active_slot_)) != 0) active_slot_ = -1;
  if (st != StoreStatus::ok) return nack(h, ErrorCode::storage_failure, proto::kNoOffset, store_.last_target());
  ack(h, erased);
}

void App::on(const proto::DatasetInfoGet&, const FrameHeader& h) {
  if (!job_.has_dataset()) return nack(h, ErrorCode::no_dataset, proto::kNoOffset, 0);
  const ahrs::core::Dataset& d = job_.dataset();
  proto::DatasetInfo r;
  r.dataset_id = job_.dataset_id();
  r.count = static_cast<uint16_t>(d.count);
  r.capacity = static_cast<uint16_t>(ahrs::core::kDatasetCapacity);
  r.mag_scale = d.mag_scale;
  r.acc_scale = d.acc_scale;
  r.crc = job_.dataset_crc();
  r.settings = run_settings_;
  send_reply(proto::encode_reply(r, h, reply_));
}

void App::on(const proto::DatasetRead& m, const FrameHeader& h) {
  if (!job_.has_dataset() || m.dataset_id != job_.dataset_id())
    return nack(h, ErrorCode::no_dataset, payload_offset(m, &m.dataset_id),
                job_.has_dataset() ? job_.dataset_id() : 0);
  const ahrs::core::Dataset& d = job_.dataset();
  if (m.count < 1 || m.count > proto::kMaxChunkSamples)
    return nack(h, ErrorCode::bad_value, payload_offset(m, &m.count), proto::kMaxChunkSamples);
  if (m.offset > d.count || d.count - m.offset < m.count)
    return nack(h, ErrorCode::bad_value, payload_offset(m, &m.offset), d.count);
  proto::DatasetChunk r;
  r.dataset_id = m.dataset_id;
  r.offset = m.offset;
  r.count = m.count;
  for (uint32_t i = 0; i < m.count; ++i) {
    const ahrs::core::RawSample& s = d.samples[m.offset + i];
    for (int k = 0; k < 3; ++k) {
      r.samples[i].mag[k] = s.mag[k];
      r.samples[i].acc[k] = s.acc[k];
    }
  }
  send_reply(proto::encode_reply(r, h, reply_));
}

void App::on(const proto::Turntable& m, const FrameHeader& h) {
  // A real board has no turntable: to the host it is a message this board does not know.
  if (turntable_ == nullptr) return nack(h, ErrorCode::unknown_message);
  if (m.mode == proto::TurntableMode::resume_manoeuvre) {
    turntable_->resume_manoeuvre();
    return ack(h);
  }
  if (!(m.heading_deg >= 0.0f && m.heading_deg < 360.0f))
    return nack(h, ErrorCode::bad_value, payload_offset(m, &m.heading_deg));
  if (!in(m.pitch_deg, -90.0f, 90.0f)) return nack(h, ErrorCode::bad_value, payload_offset(m, &m.pitch_deg));
  if (!in(m.roll_deg, -180.0f, 180.0f)) return nack(h, ErrorCode::bad_value, payload_offset(m, &m.roll_deg));
  turntable_->hold(m.heading_deg, m.pitch_deg, m.roll_deg);
  ack(h);
}

}  // namespace ahrs::app
