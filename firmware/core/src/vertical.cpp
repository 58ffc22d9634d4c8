#include "ahrs/core/vertical.hpp"

#include <initializer_list>

namespace ahrs::core {
namespace {

// Samples summed into one partial sum before it joins the pass's total (as kRefineBlock).
constexpr uint32_t kBlock = 64;
// A step this small in every gene (normalised units) ends the fit: a float near 0.3 resolves
// 3e-8, and a heading moves by about 1e-6 rad per 1e-6 of Δx2.
constexpr float kConverged = 1e-6f;
// Relative damping of the normal equations' diagonal: keeps k20, k21 defined when the headings
// do not cover the circle, without moving a well-posed answer.
constexpr float kDamping = 1e-6f;
// A relative decrease of the misfit this small is the float32 sums' rounding (kBlock-blocked
// sums of a few thousand samples keep about 1e-6 of their total).
constexpr float kSettled = 1e-5f;

constexpr int kFitted[3] = {kDx2, kK20, kK21};

float abs_of(float v) { return v < 0.0f ? -v : v; }

void add(float* into, const float* from, int n) {
  for (int k = 0; k < n; ++k) into[k] += from[k];
}

// Solves H·x = -b for the symmetric 3×3 H (lower triangle 00, 10, 11, 20, 21, 22) by LDLᵀ.
// False when a pivot is not positive (singular or indefinite) or anything is not finite.
bool solve3(const float h[6], const float b[3], float x[3]) {
  const float d0 = h[0];
  if (!(d0 > 0.0f)) return false;
  const float l10 = h[1] / d0, l20 = h[3] / d0;
  const float d1 = h[2] - l10 * l10 * d0;
  if (!(d1 > 0.0f)) return false;
  const float l21 = (h[4] - l20 * l10 * d0) / d1;
  const float d2 = h[5] - l20 * l20 * d0 - l21 * l21 * d1;
  if (!(d2 > 0.0f)) return false;
  const float y0 = -b[0], y1 = -b[1] - l10 * y0, y2 = -b[2] - l20 * y0 - l21 * y1;
  x[2] = y2 / d2;
  x[1] = y1 / d1 - l21 * x[2];
  x[0] = y0 / d0 - l10 * x[1] - l20 * x[2];
  return finite(x[0]) && finite(x[1]) && finite(x[2]);
}

}  // namespace

Status validate(const VerticalSettings& s) {
  if (!finite(s.sin_inclination) || abs_of(s.sin_inclination) > kMaxSinInclination)
    return Status::invalid_settings;
  if (s.passes < 1 || s.passes > 100) return Status::invalid_settings;
  if (!finite(s.accel_tolerance) || s.accel_tolerance < 0.0f) return Status::invalid_settings;
  return Status::ok;
}

Status VerticalRun::start(const Dataset& data, const Normalisation& norm, const Genes& start,
                          const VerticalSettings& s) {
  running_ = false;
  if (const Status st = validate(s); st != Status::ok) return st;
  if (!(norm.scale > 0.0f) || !finite(norm.scale)) return Status::invalid_settings;
  samples_ = 0;
  for (uint32_t i = 0; i < data.count; ++i) {
    const Vec3f g = gravity_direction(data, i, s.accel_tolerance);
    if (g.x != 0.0f || g.y != 0.0f || g.z != 0.0f) ++samples_;
  }
  if (samples_ < static_cast<uint32_t>(kGeneCount)) return Status::too_few_samples;
  data_ = &data;
  norm_ = norm;
  inv_scale_ = 1.0f / norm.scale;
  settings_ = s;
  genes_ = start;
  for (int j : kFitted) genes_.s[j] = 0.0f;
  genes_.s[kK22] = 0.0f;
  coeffs_ = coeffs_of(genes_);
  pass_ = Sums{};
  block_ = Sums{};
  block_count_ = 0;
  next_sample_ = 0;
  passes_ = 0;
  rms_ = 0.0f;
  status_ = Status::ok;
  finished_ = false;
  running_ = true;
  return Status::ok;
}

// One sample into the sums at genes_: r = ĝ·X/|X| - sin I and ∇r = -q·(1, n_x, n_y), where
// q = ∂c/∂X_z = (g_z - c·X_z/|X|)/|X| (X_z = ... - k20·n_x - k21·n_y - Δx2).
void VerticalRun::visit(uint32_t i, Sums& into) const {
  const Vec3f g = gravity_direction(*data_, i, settings_.accel_tolerance);
  if (g.x == 0.0f && g.y == 0.0f && g.z == 0.0f) return;
  const Vec3f n = normalised(norm_, inv_scale_, data_->samples[i]);
  const Vec3f x = corrected(coeffs_, n);
  const float len = __builtin_sqrtf(norm2(x));
  const float c = dip_cosine(x, len, g);
  const float r = c - settings_.sin_inclination;
  const float q = (g.z - c * x.z / (len + 1e-30f)) / (len + 1e-30f);
  const float d[3] = {-q, -q * n.x, -q * n.y};
  into.h[0] = __builtin_fmaf(d[0], d[0], into.h[0]);
  into.h[1] = __builtin_fmaf(d[1], d[0], into.h[1]);
  into.h[2] = __builtin_fmaf(d[1], d[1], into.h[2]);
  into.h[3] = __builtin_fmaf(d[2], d[0], into.h[3]);
  into.h[4] = __builtin_fmaf(d[2], d[1], into.h[4]);
  into.h[5] = __builtin_fmaf(d[2], d[2], into.h[5]);
  for (int k = 0; k < 3; ++k) into.b[k] = __builtin_fmaf(r, d[k], into.b[k]);
  into.sse = __builtin_fmaf(r, r, into.sse);
}

bool VerticalRun::step(uint32_t max_samples) {
  if (!running_ || finished_) return true;
  if (max_samples < kBlock) max_samples = kBlock;
  for (uint32_t done = 0; done < max_samples && next_sample_ < data_->count; ++done) {
    visit(next_sample_++, block_);
    if (++block_count_ == kBlock) {
      add(pass_.h, block_.h, 6);
      add(pass_.b, block_.b, 3);
      pass_.sse += block_.sse;
      block_ = Sums{};
      block_count_ = 0;
    }
  }
  if (next_sample_ == data_->count) end_pass();
  return finished_;
}

// A pass ended at genes_. Gauss-Newton with step halving: a pass that lowered the misfit is
// accepted and its normal equations give the next step; one that did not halves the step from
// the accepted genes (the dip saturates towards the vertical, so a full step from a start far
// off can overshoot). It ends at a negligible step or after the last pass, at the accepted genes.
void VerticalRun::end_pass() {
  add(pass_.h, block_.h, 6);
  add(pass_.b, block_.b, 3);
  pass_.sse += block_.sse;
  ++passes_;
  const Sums sums = pass_;
  pass_ = Sums{};
  block_ = Sums{};
  block_count_ = 0;
  next_sample_ = 0;
  const bool accepted = passes_ == 1 || sums.sse < best_sse_;
  // A pass that lowers the misfit by less than float32 can resolve ends the fit there: the steps
  // left are rounding.
  const bool settled = accepted && passes_ > 1 && best_sse_ - sums.sse <= kSettled * best_sse_;
  if (accepted) {
    best_ = genes_;
    best_sse_ = sums.sse;
  }
  if (!finite(best_sse_)) return end(Status::not_finite);
  if (settled) return end(Status::ok);
  // Out of passes with a step still to take: the dip does not settle the vertical axis.
  if (passes_ >= settings_.passes) return end(Status::degenerate_data);
  if (accepted) {
    float h[6];
    for (int k = 0; k < 6; ++k) h[k] = sums.h[k];
    h[0] = __builtin_fmaf(kDamping, h[0], h[0]);
    h[2] = __builtin_fmaf(kDamping, h[2], h[2]);
    h[5] = __builtin_fmaf(kDamping, h[5], h[5]);
    if (!solve3(h, sums.b, step_)) return end(Status::degenerate_data);
  } else {
    for (float& d : step_) d = 0.5f * d;
  }
  if (abs_of(step_[0]) < kConverged && abs_of(step_[1]) < kConverged &&
      abs_of(step_[2]) < kConverged)
    return end(Status::ok);
  genes_ = best_;
  for (int k = 0; k < 3; ++k) genes_.s[kFitted[k]] += step_[k];
  coeffs_ = coeffs_of(genes_);
}

// Done, at the accepted genes.
void VerticalRun::end(Status st) {
  status_ = st;
  genes_ = best_;
  rms_ = __builtin_sqrtf(best_sse_ / static_cast<float>(samples_));
  finished_ = true;
}

Status VerticalRun::finish(VerticalResult& out) {
  if (!running_ || !finished_) return Status::not_running;
  running_ = false;
  out.genes = genes_;
  out.passes = passes_;
  out.samples = samples_;
  out.rms = rms_;
  return status_;
}

Status vertical_result(const Dataset& data, const GaSettings& s, const VerticalResult& v,
                       GaResult& io) {
  const float inv_scale = 1.0f / io.norm.scale;
  const Coeffs c = coeffs_of(v.genes);
  float sum = 0.0f, block = 0.0f;
  for (uint32_t i = 0; i < data.count; ++i) {
    block += __builtin_sqrtf(norm2(corrected(c, normalised(io.norm, inv_scale, data.samples[i]))));
    if ((i + 1) % kBlock == 0) {
      sum += block;
      block = 0.0f;
    }
  }
  sum += block;
  const float m = sum / static_cast<float>(data.count);
  if (!(m > 0.0f) || !finite(m)) return Status::degenerate_solution;
  io.genes = v.genes;
  for (int j : {kDx0, kDx1, kDx2}) io.genes.s[j] = v.genes.s[j] / m;
  io.norm.scale = io.norm.scale * m;
  const bool dip = s.dip_weight > 0.0f && data.acc_scale > 0.0f;
  io.fitness = dip ? dataset_fitness_centred(io.genes, data, io.norm, s.dip_weight,
                                             s.accel_tolerance, io.dip_ref)
                   : dataset_fitness(io.genes, data, io.norm, 0.0f, s.accel_tolerance);
  for (float g : io.genes.s)
    if (!finite(g)) return Status::not_finite;
  const DiagonalCheck diag = check_diagonal(io.genes);
  if (diag.mirror != kGeneCount) return Status::mirror_solution;
  if (diag.degenerate != kGeneCount) return Status::degenerate_solution;
  return Status::ok;
}

Status fit_vertical(const Dataset& data, const Normalisation& norm, const Genes& start,
                    const VerticalSettings& s, VerticalResult& out) {
  out = VerticalResult{};
  out.genes = start;
  VerticalRun run;
  if (const Status st = run.start(data, norm, start, s); st != Status::ok) return st;
  while (!run.step(kDatasetCapacity)) {
  }
  return run.finish(out);
}

}  // namespace ahrs::core
