#include "ahrs/app/cal_job.hpp"

#include <math.h>

#include "ahrs/app/run_settings.hpp"
#include "ahrs/protocol/crc32c.hpp"

namespace ahrs::app {

using ahrs::core::Status;

namespace {

uint32_t one_percent(uint32_t n) { return n >= 100 ? n / 100 : 1; }

}  // namespace

void CalJob::set_phase(CalPhase p) {
  phase_ = p;
  phase_changed_ = true;
  if (p == CalPhase::done || p == CalPhase::failed || p == CalPhase::cancelled) ended_ = true;
}

Status CalJob::start(const CalJobSettings& s, const SensorInfo& info, uint32_t dataset_id,
                     uint64_t now_us) {
  if (ahrs::core::validate(s.ga) != Status::ok || s.sample_divider == 0 ||
      !(s.coverage_target >= 0.0f && s.coverage_target <= 1.0f) || !(s.field_counts >= 0.0f) ||
      !(s.min_angle_deg >= 0.0f && s.min_angle_deg <= 60.0f) ||
      (s.gene_mask & ~ahrs::core::kAllGenes) != 0 ||
      s.refine_iterations > ahrs::core::kMaxRefineIterations ||
      (s.vertical && !(s.sin_inclination >= -ahrs::core::kMaxSinInclination &&
                       s.sin_inclination <= ahrs::core::kMaxSinInclination)))
    return Status::invalid_settings;
  if (s.sample_count > ahrs::core::kDatasetCapacity) return Status::capacity_exceeded;
  if (s.sample_count < static_cast<uint32_t>(ahrs::core::kGeneCount) || s.sample_count < s.ga.subset)
    return Status::too_few_samples;
  ga_.cancel();
  refine_.cancel();
  vertical_.cancel();
  settings_ = s;
  data_.count = 0;
  data_.mag_scale = info.mag_scale;
  data_.acc_scale = info.acc_scale;
  outcome_ = CalOutcome{};
  dataset_id_ = dataset_id;
  crc_ = 0;
  offered_ = 0;
  rejected_ = 0;
  min_cos_ = s.min_angle_deg > 0.0f ? cosf(s.min_angle_deg * 0.017453292f) : -2.0f;
  start_us_ = now_us;
  reported_us_ = now_us;
  reported_generation_ = 0;
  reported_samples_ = 0;
  coverage_.reset();
  live_ = CoverageVerdict{};
  judged_count_ = 0;
  ended_ = false;
  set_phase(CalPhase::collecting);
  return Status::ok;
}

bool CalJob::add_sample(const SensorReading& r) {
  if (phase_ != CalPhase::collecting) return false;
  if (offered_++ % settings_.sample_divider != 0) return false;
  if (min_cos_ >= -1.0f && !coverage_.far_from_kept(r.mag, data_, min_cos_)) {
    ++rejected_;
    return false;
  }
  ahrs::core::RawSample& s = data_.samples[data_.count];
  for (int i = 0; i < 3; ++i) {
    s.mag[i] = r.mag[i];
    s.acc[i] = r.acc[i];
  }
  crc_ = ahrs::protocol::crc32c_sample(crc_, s.mag, s.acc);
  coverage_.add(r.mag);
  ++data_.count;
  const bool full = data_.count >= settings_.sample_count;
  // The acceptance centre, re-binned at every 1 % of the collection.
  if (data_.count % one_percent(settings_.sample_count) == 0 || full) coverage_.refresh(data_);
  if (!full) return false;
  set_phase(CalPhase::normalising);
  return true;
}

void CalJob::judge_coverage() {
  // The sphere fit and the coverage gate over the samples so far (one determination, two more to
  // choose the model for gene_mask 0): O(n) in double, one piece of work() rather than part of
  // the sampling loop, and on exactly the samples the run stops with when it passes.
  live_ = live_coverage(data_, settings_.field_counts, settings_.gene_mask, settings_.ga);
  judged_count_ = data_.count;
}

bool CalJob::covered() const {
  // A coverage target ends collection early only when the coverage gate would pass, and never
  // below what the GA needs.
  return settings_.coverage_target > 0.0f && live_.passes &&
         live_.figure >= settings_.coverage_target && data_.count >= settings_.ga.subset &&
         data_.count >= static_cast<uint32_t>(ahrs::core::kGeneCount);
}

uint32_t CalJob::slice_generations() const {
  uint32_t n = kSliceResiduals / (settings_.ga.population * settings_.ga.subset);
  if (n == 0) n = 1;
  // Stop at the next 1 % boundary so that progress can be reported there.
  const ahrs::core::GaProgress p = ga_.progress();
  const uint32_t percent = one_percent(p.generations);
  const uint32_t next = (p.generation / percent + 1) * percent;
  if (p.generation + n > next) n = next - p.generation;
  return n;
}

bool CalJob::work(uint64_t now_us) {
  switch (phase_) {
    case CalPhase::collecting:
      if (settings_.collect_timeout_us != 0 && now_us - start_us_ >= settings_.collect_timeout_us) {
        outcome_.timed_out = true;
        set_phase(CalPhase::failed);
        return false;
      }
      // Judged again at every 1 % of the collection.
      if (data_.count >= judged_count_ + one_percent(settings_.sample_count)) {
        judge_coverage();
        if (covered()) set_phase(CalPhase::normalising);
      }
      return false;
    case CalPhase::normalising: {
      // The figure reported from now on is that of the whole dataset.
      if (judged_count_ != data_.count) judge_coverage();
      // Sphere fit over the whole dataset: one piece (some tens of ms of software double on the
      // M4F; it is not part of the GA's elapsed time).
      Status st = settings_.field_counts > 0.0f
                      ? ahrs::core::normalise_with_field(data_, settings_.field_counts, norm_)
                      : ahrs::core::normalise_sphere_fit(data_, norm_);
      if (st == Status::ok) {
        // gene_mask 0: the model this dataset's coverage determines (as the host's replay does).
        outcome_.gene_mask = resolve_gene_mask(settings_.ga, settings_.gene_mask, data_, norm_);
        ga_start_us_ = now_us;
        st = ga_.start(data_, norm_, settings_.ga);
      }
      if (st != Status::ok) {
        outcome_.status = st;
        set_phase(CalPhase::failed);
        return false;
      }
      set_phase(CalPhase::running);
      return true;
    }
    case CalPhase::running:
      if (ga_.step(slice_generations())) set_phase(CalPhase::finishing);
      return true;
    case CalPhase::finishing:
      return finish_ga(now_us);
    case CalPhase::refining:
      if (refine_.step(kRefineSliceSamples)) finish_refinement(now_us);
      return phase_ == CalPhase::refining || phase_ == CalPhase::vertical;
    case CalPhase::vertical:
      if (vertical_.step(kRefineSliceSamples)) finish_vertical(now_us);
      return phase_ == CalPhase::vertical;
    default:
      return false;
  }
}

// The whole dataset through every individual once: the largest single piece. Then the
// refinement, on a result that passed check_solution only (as core::refine_ga_result, which the
// host replays).
bool CalJob::finish_ga(uint64_t now_us) {
  outcome_.status = ga_.finish(outcome_.result);
  outcome_.elapsed_us = now_us - ga_start_us_;
  outcome_.ga_genes = outcome_.result.genes;
  outcome_.refine = ahrs::core::RefineResult{};
  outcome_.refine.genes = outcome_.result.genes;
  if (settings_.refine_iterations > 0 && outcome_.status == Status::ok) {
    ahrs::core::GaSettings ga = settings_.ga;
    ga.gene_mask = outcome_.gene_mask;
    outcome_.status = refine_.start(
        data_, norm_, outcome_.result.genes,
        ahrs::core::refine_settings_of(ga, outcome_.result.dip_ref, settings_.refine_iterations));
    if (outcome_.status == Status::ok) {
      set_phase(CalPhase::refining);
      return true;
    }
  }
  end_fit(now_us);
  return phase_ == CalPhase::vertical;
}

void CalJob::finish_refinement(uint64_t now_us) {
  (void)refine_.finish(outcome_.refine);
  ahrs::core::GaSettings ga = settings_.ga;
  ga.gene_mask = outcome_.gene_mask;
  outcome_.status = ahrs::core::refined_result(data_, ga, outcome_.refine, outcome_.result);
  outcome_.elapsed_us = now_us - ga_start_us_;
  end_fit(now_us);
}

// The GA (and refinement) ended: the vertical fit next when asked for and the run's model is the
// reduced one, on a result that passed check_solution only (as the refinement); otherwise done,
// or failed. finish() reports check_solution's verdict with the result: the quality gate's
// business.
void CalJob::end_fit(uint64_t now_us) {
  if (settings_.vertical && phase_ != CalPhase::vertical &&
      outcome_.gene_mask == ahrs::core::kYawGenes && outcome_.status == Status::ok) {
    ahrs::core::VerticalSettings vs;
    vs.sin_inclination = settings_.sin_inclination;
    vs.accel_tolerance = settings_.ga.accel_tolerance;
    outcome_.status = vertical_.start(data_, norm_, outcome_.result.genes, vs);
    if (outcome_.status == Status::ok) return set_phase(CalPhase::vertical);
  }
  outcome_.elapsed_us = now_us - ga_start_us_;
  set_phase(outcome_.status == Status::ok || outcome_.status == Status::mirror_solution ||
                    outcome_.status == Status::degenerate_solution
                ? CalPhase::done
                : CalPhase::failed);
}

void CalJob::finish_vertical(uint64_t now_us) {
  outcome_.status = vertical_.finish(outcome_.vertical);
  if (outcome_.status == Status::ok) {
    outcome_.horizontal = outcome_.result;
    outcome_.status =
        ahrs::core::vertical_result(data_, settings_.ga, outcome_.vertical, outcome_.result);
    outcome_.gene_mask = ahrs::core::kYawVerticalGenes;
  }
  end_fit(now_us);
}

void CalJob::cancel() {
  if (!active()) return;
  ga_.cancel();
  refine_.cancel();
  vertical_.cancel();
  set_phase(CalPhase::cancelled);
}

bool CalJob::take_ended() {
  const bool e = ended_;
  ended_ = false;
  return e;
}

CalProgress CalJob::progress(uint64_t now_us) const {
  CalProgress p{};
  p.phase = phase_;
  p.samples = data_.count;
  p.sample_count = settings_.sample_count;
  p.coverage = coverage();
  p.generations = settings_.ga.generations;
  if (phase_ >= CalPhase::running && phase_ != CalPhase::failed) {
    const ahrs::core::GaProgress g = ga_.progress();
    p.generation = g.generation;
    p.best_fitness = g.best_fitness;
    p.step = g.step;
  }
  if (phase_ == CalPhase::finishing || phase_ == CalPhase::refining || phase_ == CalPhase::done)
    p.generation = p.generations;
  // While refining, the objective it minimises at its current genes.
  if (phase_ == CalPhase::refining) p.best_fitness = refine_.progress().objective;
  if (phase_ == CalPhase::done) p.best_fitness = outcome_.result.fitness.sse;  // whole dataset
  p.elapsed_us = phase_ == CalPhase::idle ? 0 : now_us - start_us_;
  return p;
}

bool CalJob::progress_due(uint64_t now_us) const {
  if (phase_changed_) return true;
  if (!active()) return false;
  if (now_us - reported_us_ >= kProgressIntervalUs) return true;
  if (phase_ == CalPhase::collecting)
    return data_.count >= reported_samples_ + one_percent(settings_.sample_count);
  if (phase_ == CalPhase::running)
    return ga_.progress().generation >= reported_generation_ + one_percent(settings_.ga.generations);
  return false;
}

void CalJob::mark_reported(uint64_t now_us) {
  phase_changed_ = false;
  reported_us_ = now_us;
  reported_samples_ = data_.count;
  reported_generation_ = phase_ == CalPhase::running ? ga_.progress().generation : 0;
}

}  // namespace ahrs::app
