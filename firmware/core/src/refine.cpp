// The refinement of refine.hpp: the Levenberg-Marquardt steps over the sums of refine_sums.cpp.
#include "ahrs/core/refine.hpp"

#include "refine_sums.hpp"

namespace ahrs::core {
namespace {

using refine_detail::add_sample;
using refine_detail::add_sums;
using refine_detail::finalise_sums;
using refine_detail::Lower;
using refine_detail::lower_of;

// The relative decrease of the objective below which the descent has converged, and the
// |1 - k_ii| band that a trial may not enter (check_diagonal's degenerate threshold).
constexpr float kTolerance = 1e-6f;
constexpr float kSingularBand = 0.05f;
// Trials that need no pass (a failed factorisation, a step into the singular band) still count
// as trials, so the iteration bound holds; these are the damping increases allowed for them.
constexpr uint32_t kMaxDampingRetries = 24;
// The first damping μ. The damping is μ·H_aa, each gene's own diagonal entry (Marquardt's
// scaling), so μ is a pure number: 1e-3 makes the first step 99.9% of the Gauss-Newton step.
// (μ = 1e-3·max H_aa, the unscaled form's start, is of the order of 1 here, H_aa growing with
// the sample count: it shortened the first steps to about half Gauss-Newton's, and the descent
// needed 6-8 trials from the GA's answer where 2-3 now do.)
constexpr float kInitialDamping = 1e-3f;
// Converged when a nearly undamped step (μ < 1: at least about half the Gauss-Newton step)
// predicts a decrease below this fraction of the objective. 1e-9 of F is a gene offset of a few
// 1e-6 (½δᵀHδ with H of the order of the sample count), below what the float32 objective can
// tell apart: every further trial would be refused or gain a rounding, each at one pass.
constexpr float kPredictedTolerance = 1e-9f;
constexpr float kNearlyUndamped = 1.0f;

// Solves m·x = b (p×p, symmetric positive definite, row-major, overwritten) by Cholesky.
bool cholesky_solve(float* m, uint32_t p, float* b) {
  for (uint32_t j = 0; j < p; ++j) {
    float d = m[j * p + j];
    for (uint32_t k = 0; k < j; ++k) d = d - m[j * p + k] * m[j * p + k];
    if (!(d > 0.0f)) return false;
    const float l = __builtin_sqrtf(d);
    m[j * p + j] = l;
    for (uint32_t i = j + 1; i < p; ++i) {
      float e = m[i * p + j];
      for (uint32_t k = 0; k < j; ++k) e = e - m[i * p + k] * m[j * p + k];
      m[i * p + j] = e / l;
    }
  }
  for (uint32_t i = 0; i < p; ++i) {
    float e = b[i];
    for (uint32_t k = 0; k < i; ++k) e = e - m[i * p + k] * b[k];
    b[i] = e / m[i * p + i];
  }
  for (uint32_t i = p; i-- > 0;) {
    float e = b[i];
    for (uint32_t k = i + 1; k < p; ++k) e = e - m[k * p + i] * b[k];
    b[i] = e / m[i * p + i];
  }
  return true;
}

float lambda_of(const RefineSettings& s, bool dip) {
  return dip ? s.dip_weight * (1.0f - s.dip_ref * s.dip_ref) : 0.0f;
}

}  // namespace

Status validate(const RefineSettings& s) {
  const bool ok = s.iterations >= 1 && s.iterations <= kMaxRefineIterations &&
                  s.dip_weight >= 0.0f && s.dip_weight <= 1000.0f && s.accel_tolerance > 0.0f &&
                  s.accel_tolerance <= 1.0f && s.dip_ref >= -1.0f && s.dip_ref <= 1.0f &&
                  s.gene_mask != 0 && (s.gene_mask & ~kAllGenes) == 0;
  return ok ? Status::ok : Status::invalid_settings;
}

Status RefineRun::start(const Dataset& data, const Normalisation& norm, const Genes& start,
                        const RefineSettings& s) {
  running_ = false;
  if (validate(s) != Status::ok) return Status::invalid_settings;
  if (data.count > kDatasetCapacity) return Status::capacity_exceeded;
  if (data.count < static_cast<uint32_t>(kGeneCount)) return Status::too_few_samples;
  if (!(norm.scale > 0.0f) || !finite(norm.scale)) return Status::degenerate_data;
  for (float v : start.s)
    if (!finite(v)) return Status::not_finite;
  data_ = &data;
  norm_ = norm;
  inv_scale_ = 1.0f / norm.scale;
  settings_ = s;
  dip_ = s.dip_weight > 0.0f && data.acc_scale > 0.0f;
  fitted_count_ = 0;
  for (int j = 0; j < kGeneCount; ++j)
    if ((s.gene_mask >> j) & 1u) fitted_[fitted_count_++] = static_cast<uint8_t>(j);
  start_ = start;
  current_ = start;
  for (int j = 0; j < kGeneCount; ++j)
    if (!((s.gene_mask >> j) & 1u)) current_.s[j] = 0.0f;
  trial_ = current_;
  trials_ = 0;
  accepted_ = 0;
  mu_ = 0.0f;
  nu_ = 2.0f;
  predicted_ = 0.0f;
  first_pass_ = true;
  finished_ = false;
  running_ = true;
  begin_pass();
  return Status::ok;
}

void RefineRun::begin_pass() {
  pass_ = RefineSums{};
  next_sample_ = 0;
}

bool RefineRun::step(uint32_t max_samples) {
  if (!running_) return false;
  uint32_t visited = 0;
  const float lambda = lambda_of(settings_, dip_);
  const Coeffs cf = coeffs_of(trial_);
  const Lower a = lower_of(cf);
  while (!finished_ && (visited == 0 || visited + kRefineBlock <= max_samples)) {
    RefineSums block{};
    uint32_t end = next_sample_ + kRefineBlock;
    if (end > data_->count) end = data_->count;
    for (uint32_t i = next_sample_; i < end; ++i) {
      const Vec3f n = normalised(norm_, inv_scale_, data_->samples[i]);
      if (dip_) {
        const Vec3f g = gravity_direction(*data_, i, settings_.accel_tolerance);
        add_sample(block, cf, a, n, &g, settings_.dip_ref, lambda);
      } else {
        add_sample(block, cf, a, n, nullptr, 0.0f, 0.0f);
      }
    }
    add_sums(pass_, block);
    visited += end - next_sample_;
    next_sample_ = end;
    if (next_sample_ >= data_->count) {
      end_pass();
      break;  // the next pass runs at other genes: a new slice
    }
  }
  return finished_;
}

void RefineRun::end_pass() {
  float h[kGeneCount * kGeneCount], g[kGeneCount];
  const float f = finalise_sums(pass_, lambda_of(settings_, dip_), h, g);
  if (first_pass_) {
    first_pass_ = false;
    at_current_ = pass_;
    f_current_ = f_start_ = f;
    float top = 0.0f;
    for (uint32_t a = 0; a < fitted_count_; ++a) {
      const float d = h[fitted_[a] * kGeneCount + fitted_[a]];
      if (d > top) top = d;
    }
    mu_ = kInitialDamping;
    if (!finite(f) || !(top > 0.0f)) finished_ = true;
  } else {
    ++trials_;
    if (f < f_current_ && predicted_ > 0.0f) {
      const float decrease = (f_current_ - f) / f_current_;
      const float x = 2.0f * ((f_current_ - f) / predicted_) - 1.0f;
      float factor = 1.0f - (x * x) * x;
      if (factor < 1.0f / 3.0f) factor = 1.0f / 3.0f;
      mu_ = mu_ * factor;
      nu_ = 2.0f;
      current_ = trial_;
      at_current_ = pass_;
      f_current_ = f;
      ++accepted_;
      if (!(decrease > kTolerance)) finished_ = true;
    } else {
      mu_ = mu_ * nu_;
      nu_ = nu_ * 2.0f;
    }
  }
  if (!finished_ && trials_ >= settings_.iterations) finished_ = true;
  if (!finished_ && !propose()) finished_ = true;
  if (!finished_) begin_pass();
}

// The next trial from the sums at the current genes; false when there is none to make (the
// bound is reached, or the step is below rounding).
bool RefineRun::propose() {
  float h[kGeneCount * kGeneCount], g[kGeneCount];
  (void)finalise_sums(at_current_, lambda_of(settings_, dip_), h, g);
  const uint32_t p = fitted_count_;
  float top = 0.0f;
  for (uint32_t a = 0; a < p; ++a)
    if (h[fitted_[a] * kGeneCount + fitted_[a]] > top) top = h[fitted_[a] * kGeneCount + fitted_[a]];
  const float floor = 1e-12f * top;
  for (uint32_t retry = 0; retry < kMaxDampingRetries && trials_ < settings_.iterations; ++retry) {
    float m[kGeneCount * kGeneCount], delta[kGeneCount], damp[kGeneCount];
    for (uint32_t a = 0; a < p; ++a) {
      const uint32_t ga = fitted_[a];
      const float d = h[ga * kGeneCount + ga];
      damp[a] = d > floor ? d : floor;
      for (uint32_t b = 0; b < p; ++b) m[a * p + b] = h[ga * kGeneCount + fitted_[b]];
      m[a * p + a] = m[a * p + a] + mu_ * damp[a];
      delta[a] = -g[ga];
    }
    bool ok = cholesky_solve(m, p, delta);
    float predicted = 0.0f;
    bool moves = false;
    trial_ = current_;
    for (uint32_t a = 0; a < p && ok; ++a) {
      ok = finite(delta[a]);
      predicted = predicted + delta[a] * ((mu_ * damp[a]) * delta[a] - g[fitted_[a]]);
      const float before = current_.s[fitted_[a]];
      trial_.s[fitted_[a]] = before + delta[a];
      moves = moves || trial_.s[fitted_[a]] != before;
    }
    if (ok && !moves) return false;  // converged to rounding
    const bool singular = 1.0f - trial_.s[kK00] < kSingularBand ||
                          1.0f - trial_.s[kK11] < kSingularBand ||
                          1.0f - trial_.s[kK22] < kSingularBand;
    if (ok && !singular) {
      if (mu_ < kNearlyUndamped && predicted < kPredictedTolerance * f_current_) return false;
      predicted_ = predicted;
      return true;
    }
    // No pass for this trial: it is refused as it stands, with more damping.
    ++trials_;
    mu_ = mu_ * nu_;
    nu_ = nu_ * 2.0f;
  }
  return false;
}

RefineProgress RefineRun::progress() const {
  return RefineProgress{trials_, settings_.iterations, f_current_};
}

Status RefineRun::finish(RefineResult& out) {
  if (!done()) return Status::not_running;
  running_ = false;
  out.genes = current_;
  out.start_genes = start_;
  out.objective = f_current_;
  out.start_objective = f_start_;
  out.iterations = trials_;
  out.accepted = accepted_;
  return Status::ok;
}

float RefineRun::objective(const Genes& gn, const Dataset& data, const Normalisation& norm,
                           const RefineSettings& s) {
  const bool dip = s.dip_weight > 0.0f && data.acc_scale > 0.0f;
  const Coeffs cf = coeffs_of(gn);
  const Lower a = lower_of(cf);
  const float inv_scale = 1.0f / norm.scale;
  const float lambda = lambda_of(s, dip);
  RefineSums total{};
  for (uint32_t first = 0; first < data.count; first += kRefineBlock) {
    RefineSums block{};
    const uint32_t end = first + kRefineBlock < data.count ? first + kRefineBlock : data.count;
    for (uint32_t i = first; i < end; ++i) {
      const Vec3f n = normalised(norm, inv_scale, data.samples[i]);
      const Vec3f g = gravity_direction(data, i, s.accel_tolerance);
      add_sample(block, cf, a, n, dip ? &g : nullptr, s.dip_ref, lambda);
    }
    add_sums(total, block);
  }
  float h[kGeneCount * kGeneCount], g[kGeneCount];
  return finalise_sums(total, lambda, h, g);
}

RefineSettings refine_settings_of(const GaSettings& s, float dip_ref, uint32_t iterations) {
  RefineSettings r;
  r.iterations = iterations;
  r.dip_weight = s.dip_weight;
  r.accel_tolerance = s.accel_tolerance;
  r.dip_ref = dip_ref;
  r.gene_mask = s.gene_mask;
  return r;
}

Status refined_result(const Dataset& data, const GaSettings& s, const RefineResult& r,
                      GaResult& io) {
  io.genes = r.genes;
  const bool dip = s.dip_weight > 0.0f && data.acc_scale > 0.0f;
  io.fitness = dip ? dataset_fitness_centred(r.genes, data, io.norm, s.dip_weight,
                                             s.accel_tolerance, io.dip_ref, s.noise_weighted)
                   : dataset_fitness(r.genes, data, io.norm, 0.0f, s.accel_tolerance);
  return check_solution(r.genes, data, io.norm);
}

Status refine_ga_result(const Dataset& data, const GaSettings& s, uint32_t iterations,
                        Status ga_status, GaResult& io, RefineResult& out) {
  out = RefineResult{};
  out.genes = io.genes;
  out.start_genes = io.genes;
  if (ga_status != Status::ok) return ga_status;
  RefineRun run;
  const Status st = run.start(data, io.norm, io.genes, refine_settings_of(s, io.dip_ref, iterations));
  if (st != Status::ok) return st;
  while (!run.step(kDatasetCapacity)) {
  }
  (void)run.finish(out);
  return refined_result(data, s, out, io);
}

}  // namespace ahrs::core
