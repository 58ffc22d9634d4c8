#include "ahrs/app/cal_job.hpp"

#include <math.h>

#include "crc.hpp"

namespace ahrs::app {

using ahrs::core::Status;

void sample_encode(const ahrs::core::RawSample& s, uint8_t out[12]) {
  for (int i = 0; i < 3; ++i) {
    const uint16_t m = static_cast<uint16_t>(s.mag[i]);
    const uint16_t a = static_cast<uint16_t>(s.acc[i]);
    out[2 * i] = static_cast<uint8_t>(m);
    out[2 * i + 1] = static_cast<uint8_t>(m >> 8);
    out[6 + 2 * i] = static_cast<uint8_t>(a);
    out[6 + 2 * i + 1] = static_cast<uint8_t>(a >> 8);
  }
}

uint32_t dataset_crc32c(const ahrs::core::Dataset& d) {
  uint32_t crc = 0;
  uint8_t b[12];
  for (uint32_t i = 0; i < d.count; ++i) {
    sample_encode(d.samples[i], b);
    crc = crc32c(crc, b, sizeof b);
  }
  return crc;
}

Status CalJob::start(const CalJobSettings& s, const SensorInfo& info, uint32_t dataset_id) {
  if (ahrs::core::validate(s.ga) != Status::ok) return Status::invalid_settings;
  if (s.sample_count > ahrs::core::kDatasetCapacity) return Status::capacity_exceeded;
  if (s.sample_count < static_cast<uint32_t>(ahrs::core::kGeneCount) || s.sample_count < s.ga.subset)
    return Status::too_few_samples;
  ga_.cancel();
  settings_ = s;
  data_.count = 0;
  data_.mag_scale = info.mag_scale;
  data_.acc_scale = info.acc_scale;
  dataset_ready_ = false;
  outcome_ = CalOutcome{};
  outcome_.dataset_id = dataset_id;
  reported_generation_ = 0;
  reported_samples_ = 0;
  cells_ = 0;
  set_phase(CalPhase::collecting);
  return Status::ok;
}

bool CalJob::add_sample(const SensorReading& r) {
  if (phase_ != CalPhase::collecting) return false;
  ahrs::core::RawSample& s = data_.samples[data_.count];
  for (int i = 0; i < 3; ++i) {
    s.mag[i] = r.mag[i];
    s.acc[i] = r.acc[i];
  }
  if (data_.count == 0) {
    for (int i = 0; i < 3; ++i) lo_[i] = hi_[i] = r.mag[i];
  }
  for (int i = 0; i < 3; ++i) {
    if (r.mag[i] < lo_[i]) lo_[i] = r.mag[i];
    if (r.mag[i] > hi_[i]) hi_[i] = r.mag[i];
  }
  ++data_.count;
  uint32_t percent = settings_.sample_count / 100;
  if (percent == 0) percent = 1;
  if (data_.count % percent == 0 || data_.count == settings_.sample_count) cover();
  if (data_.count < settings_.sample_count) return false;
  outcome_.dataset_crc = dataset_crc32c(data_);
  dataset_ready_ = true;
  set_phase(CalPhase::normalising);
  return true;
}

// Coverage as a live hint for the technician: the direction of each sample from the centre of the
// bounding box so far, binned into 4 bands of equal z (equal area, Archimedes) × 8 sectors of 45°.
// Recomputed over all samples at every 1 % of the collection, so cells follow the centre as it
// settles (about 0.4 M sample visits over a whole 4096-sample collection).
void CalJob::cover() {
  float c[3];
  for (int i = 0; i < 3; ++i) c[i] = 0.5f * (static_cast<float>(lo_[i]) + static_cast<float>(hi_[i]));
  uint32_t cells = 0;
  for (uint32_t k = 0; k < data_.count; ++k) {
    const int16_t* m = data_.samples[k].mag;
    const float x = static_cast<float>(m[0]) - c[0];
    const float y = static_cast<float>(m[1]) - c[1];
    const float z = static_cast<float>(m[2]) - c[2];
    const float len = sqrtf(x * x + y * y + z * z);
    if (!(len > 0.0f)) continue;
    const float uz = z / len;
    uint32_t band = uz < -0.5f ? 0u : uz < 0.0f ? 1u : uz < 0.5f ? 2u : 3u;
    const float ax = x < 0.0f ? -x : x;
    const float ay = y < 0.0f ? -y : y;
    const uint32_t quadrant = (x < 0.0f ? 1u : 0u) * 2u + (y < 0.0f ? 1u : 0u);
    const uint32_t sector = quadrant * 2u + (ay > ax ? 1u : 0u);
    cells |= 1u << (band * 8u + sector);
  }
  cells_ = cells;
}

uint32_t CalJob::slice_generations() const {
  const uint32_t per_gen = settings_.ga.population * settings_.ga.subset;
  uint32_t n = kSliceResiduals / per_gen;
  if (n == 0) n = 1;
  // Stop at the next 1 % boundary so that progress can be reported there.
  const ahrs::core::GaProgress p = ga_.progress();
  uint32_t percent = p.generations / 100;
  if (percent == 0) percent = 1;
  const uint32_t next = (p.generation / percent + 1) * percent;
  if (p.generation + n > next) n = next - p.generation;
  return n;
}

void CalJob::fail(Status s) {
  outcome_.status = s;
  set_phase(CalPhase::failed);
}

bool CalJob::work(uint64_t now_us) {
  switch (phase_) {
    case CalPhase::normalising: {
      // Sphere fit over 4096 samples: one piece (about 40 ms of software double on the M4F).
      const Status st = ahrs::core::normalise_sphere_fit(data_, norm_);
      if (st != Status::ok) { fail(st); return false; }
      ga_start_us_ = now_us;
      const Status g = ga_.start(data_, norm_, settings_.ga);
      if (g != Status::ok) { fail(g); return false; }
      set_phase(CalPhase::running);
      return true;
    }
    case CalPhase::running:
      if (ga_.step(slice_generations())) set_phase(CalPhase::finishing);
      return true;
    case CalPhase::finishing: {
      // The whole dataset through all individuals once: the largest single piece (~30 ms).
      outcome_.status = ga_.finish(outcome_.result);
      outcome_.elapsed_us = now_us - ga_start_us_;
      set_phase(outcome_.status == Status::ok ? CalPhase::done : CalPhase::failed);
      return false;
    }
    default:
      return false;
  }
}

void CalJob::cancel() {
  if (!active()) return;
  ga_.cancel();
  set_phase(CalPhase::cancelled);
}

CalProgress CalJob::progress() const {
  CalProgress p{};
  p.phase = phase_;
  p.samples = data_.count;
  p.sample_count = settings_.sample_count;
  uint32_t hit = 0;
  for (uint32_t c = cells_; c != 0; c &= c - 1) ++hit;
  p.coverage = static_cast<float>(hit) / static_cast<float>(kCoverageCells);
  if (phase_ >= CalPhase::running) {
    const ahrs::core::GaProgress g = ga_.progress();
    p.generation = g.generation;
    p.generations = g.generations;
    p.best_fitness = g.best_fitness;
    p.step = g.step;
  } else {
    p.generations = settings_.ga.generations;
  }
  if (phase_ == CalPhase::done || phase_ == CalPhase::finishing) p.generation = p.generations;
  return p;
}

bool CalJob::progress_due(uint64_t now_us) const {
  if (phase_changed_) return true;
  if (!active()) return false;
  if (now_us - reported_us_ >= kProgressIntervalUs) return true;
  if (phase_ == CalPhase::collecting) {
    uint32_t percent = settings_.sample_count / 100;
    if (percent == 0) percent = 1;
    return data_.count >= reported_samples_ + percent;
  }
  if (phase_ == CalPhase::running) {
    const ahrs::core::GaProgress g = ga_.progress();
    uint32_t percent = g.generations / 100;
    if (percent == 0) percent = 1;
    return g.generation >= reported_generation_ + percent;
  }
  return false;
}

void CalJob::mark_reported(uint64_t now_us) {
  phase_changed_ = false;
  reported_us_ = now_us;
  reported_samples_ = data_.count;
  reported_generation_ = phase_ >= CalPhase::running ? ga_.progress().generation : 0;
}

}  // namespace ahrs::app
