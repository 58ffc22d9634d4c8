// The on-device calibration as the host sees it: progress events while the run collects and
// fits, the result event at its end, the quality gate before the result becomes active; and the
// board's state reports (info, calibration state).
#include "ahrs/app/app.hpp"
#include "ahrs/app/quality.hpp"
#include "ahrs/protocol/message.hpp"

namespace ahrs::app {

namespace proto = ahrs::protocol;
using proto::ErrorCode;

namespace {

proto::CalPhase wire_phase(CalPhase p) {
  switch (p) {
    case CalPhase::idle: return proto::CalPhase::idle;
    case CalPhase::collecting: return proto::CalPhase::collecting;
    case CalPhase::normalising:
    case CalPhase::running:
    case CalPhase::finishing:
    case CalPhase::refining:
    case CalPhase::vertical: return proto::CalPhase::fitting;
    case CalPhase::done: return proto::CalPhase::done;
    case CalPhase::failed: return proto::CalPhase::failed;
    case CalPhase::cancelled: return proto::CalPhase::cancelled;
  }
  return proto::CalPhase::failed;
}

// The wire refuses NaN and infinity: a diverged fit must still be reported (as fit_failed),
// so its non-finite numbers are sent as 0.
float finite_or_zero(float v) { return core::finite(v) ? v : 0.0f; }

void sanitise(proto::CalResult& r) {
  bool all_finite = true;
  auto fix = [&all_finite](float& v) {
    const float f = finite_or_zero(v);
    all_finite = all_finite && f == v;
    v = f;
  };
  for (float& g : r.genes) fix(g);
  for (float& x : r.centre) fix(x);
  fix(r.scale);
  fix(r.sse);
  fix(r.rms);
  fix(r.mean_abs);
  fix(r.coverage);
  fix(r.dip_deg);
  fix(r.dip_spread_deg);
  for (float& g : r.ga_genes) fix(g);
  fix(r.objective);
  fix(r.ga_objective);
  if (!all_finite && r.status == ErrorCode::ok) r.status = ErrorCode::fit_failed;
}

}  // namespace

void App::calibration_work(uint64_t now_us) {
  job_.work(now_us);
  if (job_.progress_due(now_us)) report_progress(now_us);
  if (job_.take_ended()) end_of_run();
}

void App::report_progress(uint64_t now_us) {
  const proto::CalProgress p = progress_message(now_us);
  (void)send_event(proto::encode_event(p, cache_.session(), event_seq_, event_),
                   TxQueue::Priority::event);
  job_.mark_reported(now_us);
}

proto::CalProgress App::progress_message(uint64_t now_us) const {
  const CalProgress c = job_.progress(now_us);
  proto::CalProgress p;
  p.dataset_id = job_.dataset_id();
  p.phase = wire_phase(c.phase);
  p.samples_collected = static_cast<uint16_t>(c.samples);
  p.samples_target = static_cast<uint16_t>(c.sample_count);
  p.coverage = c.coverage;
  p.generation = c.generation;
  p.generations = c.generations;
  p.best_fitness = finite_or_zero(c.best_fitness);
  p.mutation_step = finite_or_zero(c.step);
  p.elapsed_us = c.elapsed_us;
  return p;
}

void App::end_of_run() {
  const CalOutcome& o = job_.outcome();
  const ahrs::core::Dataset& d = job_.dataset();
  proto::CalResult r;
  r.dataset_id = job_.dataset_id();
  r.gene_mask = o.gene_mask;
  r.seed = job_.settings().ga.seed;
  r.dataset_count = static_cast<uint16_t>(d.count);
  r.dataset_crc = job_.dataset_crc();
  r.coverage = job_.coverage();
  r.method = job_.settings().refine_iterations > 0 ? proto::CalMethod::on_device_ga_lm
                                                   : proto::CalMethod::on_device_ga;
  switch (job_.phase()) {
    case CalPhase::cancelled:
      r.status = ErrorCode::cancelled;
      break;
    case CalPhase::failed:
      r.status = o.timed_out ? ErrorCode::collect_timeout : ErrorCode::fit_failed;
      break;
    default: {
      ahrs::core::GaResult& res = job_.mutable_result();
      if (result_hook_ != nullptr) result_hook_(result_ctx_, res);
      for (int i = 0; i < ahrs::core::kGeneCount; ++i) r.genes[i] = res.genes.s[i];
      for (int i = 0; i < 3; ++i) r.centre[i] = res.norm.centre[i];
      r.scale = res.norm.scale;
      r.sse = res.fitness.sse;
      r.rms = res.fitness.rms;
      r.mean_abs = res.fitness.mean_abs;
      r.generations = res.generations;
      r.elapsed_us = o.elapsed_us;
      for (int i = 0; i < ahrs::core::kGeneCount; ++i) r.ga_genes[i] = o.ga_genes.s[i];
      r.refine_trials = static_cast<uint16_t>(o.refine.iterations);
      if (r.method == proto::CalMethod::on_device_ga_lm) {
        r.objective = o.refine.objective;
        r.ga_objective = o.refine.start_objective;
      }
      // The quality gate: nothing becomes active (or can be stored) without passing it.
      const DipStats dip = dip_stats(res.genes, res.norm, d);
      const GateVerdict v =
          o.gene_mask == ahrs::core::kYawVerticalGenes
              ? gate_vertical(o.horizontal, res, d, job_.settings().ga)
              : gate_on_device(res, d, job_.settings().ga, o.gene_mask);
      // The coverage as the gate judged it, in the measure the live figure used.
      r.coverage = coverage_figure(v.figures, v.reasons);
      r.dip_deg = dip.mean_deg;
      // The spread as the gate judged it: over the samples the accelerometer term counts.
      r.dip_spread_deg = v.figures.dip_count > 0 ? v.figures.dip_spread_deg : dip.spread_deg;
      r.status = v.status;
      r.quality_reasons = v.reasons;
      sanitise(r);
      if (r.status == ErrorCode::ok) {
        CalibrationRecord c;
        c.genes = res.genes;
        c.norm = res.norm;
        c.fitness_rms = res.fitness.rms;
        c.generations = res.generations;
        c.seed = res.seed;
        c.dataset_id = job_.dataset_id();
        c.dataset_crc = job_.dataset_crc();
        c.sample_count = d.count;
        c.source = CalSource::on_device_ga;
        c.method = proto::FitMethod::ga;
        c.gene_mask = o.gene_mask;  // the others are 0: never reported as calibrated
        make_active(c, -1);
      }
      break;
    }
  }
  last_result_ = r;
  has_result_ = true;
  // The one event of the run that matters most: it may use the reply reserve of the queue.
  (void)send_event(proto::encode_event(r, cache_.session(), event_seq_, event_),
                   TxQueue::Priority::reply);
}

void App::make_active(const CalibrationRecord& c, int slot) {
  active_ = c;
  active_slot_ = slot;
}

proto::CalState App::cal_state() const {
  if (active_.source == CalSource::none) return proto::CalState::none;
  if (active_slot_ >= 0 && store_.slot(static_cast<uint32_t>(active_slot_)).state == SlotState::valid)
    return proto::CalState::stored;
  return proto::CalState::active;
}

void App::fill_params(proto::CalParams& p) const {
  if (active_.source == CalSource::none) {
    p = proto::CalParams{};
    p.gene_mask = 0;  // all zero with state none: no gene is calibrated
    return;
  }
  p.source = active_.source;
  p.method = active_.method;
  p.gene_mask = active_.gene_mask;
  for (int i = 0; i < ahrs::core::kGeneCount; ++i) p.genes[i] = active_.genes.s[i];
  for (int i = 0; i < 3; ++i) p.centre[i] = active_.norm.centre[i];
  p.scale = active_.norm.scale;
  p.rms = active_.fitness_rms;
  p.dataset_id = active_.dataset_id;
}

void App::fill_info(proto::Info& info) const {
  info.protocol_version = proto::kProtocolVersion;
  info.firmware_major = kFirmwareMajor;
  info.firmware_minor = kFirmwareMinor;
  info.firmware_patch = kFirmwarePatch;
  info.boot_id = boot_id_;
  info.capabilities = proto::capability::gyro | proto::capability::temperature |
                      proto::capability::accel_term | proto::capability::sample_acceptance |
                      (sensor_info_.acc_scale > 0.0f ? proto::capability::vertical_fit : 0u) |
                      (turntable_ != nullptr ? proto::capability::turntable : 0u);
  info.mag_scale = sensor_info_.mag_scale;
  info.acc_scale = sensor_info_.acc_scale;
  info.gyro_scale = sensor_info_.gyro_scale;
  info.mag_full_scale = sensor_info_.mag_full_scale;
  info.acc_full_scale = sensor_info_.acc_full_scale;
  info.gyro_full_scale = sensor_info_.gyro_full_scale;
  info.sample_rate_hz = static_cast<uint16_t>(sampler_.rate_hz());
  info.max_sample_rate_hz = static_cast<uint16_t>(kMaxRateHz);
  info.dataset_capacity = static_cast<uint16_t>(ahrs::core::kDatasetCapacity);
  info.cal_state = cal_state();
  for (uint32_t i = 0; i < kSlotCount; ++i) {
    info.slots[i].state = store_.slot(i).state;
    info.slots[i].sequence = store_.slot(i).sequence;
  }
  size_t i = 0;
  for (; serial_[i] != '\0'; ++i) info.serial[i] = serial_[i];
  info.serial[i] = '\0';
  for (i = 0; sensor_info_.model[i] != '\0' && i < proto::kModelMax; ++i) info.sensor_model[i] = sensor_info_.model[i];
  info.sensor_model[i] = '\0';
}

}  // namespace ahrs::app
