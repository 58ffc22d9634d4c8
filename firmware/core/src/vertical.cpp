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

constexpr int kVertical[3] = {kDx2, kK20, kK21};
constexpr int kJoint[kJointGeneCount] = {kDx0, kDx1, kDx2, kK00, kK10, kK11, kK20, kK21};

float abs_of(float v) { return v < 0.0f ? -v : v; }

void add(float* into, const float* from, int n) {
  for (int k = 0; k < n; ++k) into[k] += from[k];
}

// Index of (i, j), j <= i, in a lower triangle stored row by row.
constexpr int tri(int i, int j) { return i * (i + 1) / 2 + j; }

// ∂X/∂gene: the component of X = (I - K)·n - Δx a gene moves, and by how much (-1 for a Δx,
// minus a component of n for a k).
struct Partial {
  int axis;
  float value;
};
Partial partial(int gene, Vec3f n) {
  switch (gene) {
    case kDx0: return {0, -1.0f};
    case kDx1: return {1, -1.0f};
    case kDx2: return {2, -1.0f};
    case kK00: return {0, -n.x};
    case kK10: return {1, -n.x};
    case kK11: return {1, -n.y};
    case kK20: return {2, -n.x};
    default: return {2, -n.y};  // kK21
  }
}

// Solves H·x = -b for the symmetric n×n H (lower triangle, row by row) by LDLᵀ. False when a
// pivot is not positive (singular or indefinite) or anything is not finite.
bool solve(const float* h, const float* b, int n, float* x) {
  float l[kJointGeneCount * (kJointGeneCount + 1) / 2];
  float d[kJointGeneCount];
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j <= i; ++j) {
      float s = h[tri(i, j)];
      for (int k = 0; k < j; ++k) s -= l[tri(i, k)] * l[tri(j, k)] * d[k];
      if (j < i) {
        l[tri(i, j)] = s / d[j];
      } else {
        if (!(s > 0.0f)) return false;
        d[i] = s;
      }
    }
  }
  float y[kJointGeneCount];
  for (int i = 0; i < n; ++i) {
    y[i] = -b[i];
    for (int k = 0; k < i; ++k) y[i] -= l[tri(i, k)] * y[k];
  }
  for (int i = n - 1; i >= 0; --i) {
    x[i] = y[i] / d[i];
    for (int k = i + 1; k < n; ++k) x[i] -= l[tri(k, i)] * x[k];
    if (!finite(x[i])) return false;
  }
  return true;
}

// One sample's residuals at the current genes: the dip's r (weight w; 0 without a gravity
// direction) and the magnitude's m (the joint stage's; 0 in stage 1), with their derivatives by
// the components of X.
struct Residuals {
  float r, w, m;
  float dc[3], dm[3];
};

// The sample's rows of the normal equations over the stage's genes G, known when compiled so
// that the rows' axes and the triangle's indices are constants (the joint stage's pass costs a
// third of what a loop over a runtime gene list did on the Cortex-M4F).
template <int N, const int (&G)[N], class S>
void add_rows(const Residuals& e, Vec3f n, S& into) {
  float dr[N], dm[N];
  for (int k = 0; k < N; ++k) {
    const Partial p = partial(G[k], n);
    dr[k] = e.dc[p.axis] * p.value;
    dm[k] = e.dm[p.axis] * p.value;
  }
  for (int k = 0; k < N; ++k) {
    const float wr = e.w * dr[k];
    for (int j = 0; j <= k; ++j) {
      float& h = into.h[tri(k, j)];
      h = __builtin_fmaf(wr, dr[j], __builtin_fmaf(dm[k], dm[j], h));
    }
    into.b[k] = __builtin_fmaf(wr, e.r, __builtin_fmaf(dm[k], e.m, into.b[k]));
  }
  into.sse = __builtin_fmaf(e.w * e.r, e.r, __builtin_fmaf(e.m, e.m, into.sse));
}

}  // namespace

Status validate(const VerticalSettings& s) {
  if (!finite(s.sin_inclination) || abs_of(s.sin_inclination) > kMaxSinInclination)
    return Status::invalid_settings;
  if (s.passes < 1 || s.passes > 100) return Status::invalid_settings;
  if (!finite(s.accel_tolerance) || s.accel_tolerance < 0.0f) return Status::invalid_settings;
  if (!finite(s.joint_weight) || s.joint_weight < 0.0f || s.joint_weight > 1e6f)
    return Status::invalid_settings;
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
  for (int j : kVertical) genes_.s[j] = 0.0f;
  genes_.s[kK22] = 0.0f;
  coeffs_ = coeffs_of(genes_);
  fitted_ = kVertical;
  count_ = 3;
  joint_ = false;
  pass_ = Sums{};
  block_ = Sums{};
  block_count_ = 0;
  next_sample_ = 0;
  passes_ = 0;
  stage_passes_ = 0;
  joint_passes_ = 0;
  rms_ = 0.0f;
  status_ = Status::ok;
  finished_ = false;
  running_ = true;
  return Status::ok;
}

// One sample into the stage's sums at genes_. The dip residual r = c - sin I, c = ĝ·X/|X|, has
// ∂c/∂X_a = (g_a - c·X_a/|X|)/|X|; the magnitude residual m = 1 - |X| (the joint stage's) has
// ∂m/∂X_a = -X_a/|X|; each gene moves one component of X (partial()). The joint stage's
// objective is Σ m² + w·Σ r², stage 1's Σ r² over the samples with a gravity direction.
void VerticalRun::visit(uint32_t i, Sums& into) const {
  const Vec3f g = gravity_direction(*data_, i, settings_.accel_tolerance);
  const bool dip = g.x != 0.0f || g.y != 0.0f || g.z != 0.0f;
  if (!dip && !joint_) return;
  const Vec3f n = normalised(norm_, inv_scale_, data_->samples[i]);
  const Vec3f x = corrected(coeffs_, n);
  const float len = __builtin_sqrtf(norm2(x));
  const float inv = 1.0f / (len + 1e-30f);
  const float xs[3] = {x.x, x.y, x.z};
  const float gs[3] = {g.x, g.y, g.z};
  Residuals e{};
  if (dip) {
    const float c = dip_cosine(x, len, g);
    e.r = c - settings_.sin_inclination;
    e.w = joint_ ? settings_.joint_weight : 1.0f;
    for (int a = 0; a < 3; ++a) e.dc[a] = (gs[a] - c * xs[a] * inv) * inv;
    into.dip_sse = __builtin_fmaf(e.r, e.r, into.dip_sse);
  }
  if (joint_) {
    e.m = 1.0f - len;
    for (int a = 0; a < 3; ++a) e.dm[a] = -xs[a] * inv;
    add_rows<kJointGeneCount, kJoint>(e, n, into);
  } else {
    add_rows<3, kVertical>(e, n, into);
  }
}

void VerticalRun::add_block() {
  add(pass_.h, block_.h, tri(count_, 0));
  add(pass_.b, block_.b, count_);
  pass_.sse += block_.sse;
  pass_.dip_sse += block_.dip_sse;
  block_ = Sums{};
  block_count_ = 0;
}

bool VerticalRun::step(uint32_t max_samples) {
  if (!running_ || finished_) return true;
  if (max_samples < kBlock) max_samples = kBlock;
  for (uint32_t done = 0; done < max_samples && next_sample_ < data_->count; ++done) {
    visit(next_sample_++, block_);
    if (++block_count_ == kBlock) add_block();
  }
  if (next_sample_ == data_->count) end_pass();
  return finished_;
}

// A pass ended at genes_. Gauss-Newton with step halving: a pass that lowered the stage's
// objective is accepted and its normal equations give the next step; one that did not halves the
// step from the accepted genes (the dip saturates towards the vertical, so a full step from a
// start far off can overshoot). A stage ends at a negligible step or at a decrease float32
// cannot resolve, at the accepted genes; stage 1 then hands over to the joint stage.
void VerticalRun::end_pass() {
  add_block();
  ++passes_;
  ++stage_passes_;
  if (joint_) ++joint_passes_;
  const Sums sums = pass_;
  pass_ = Sums{};
  next_sample_ = 0;
  const bool accepted = stage_passes_ == 1 || sums.sse < best_sse_;
  const bool settled =
      accepted && stage_passes_ > 1 && best_sse_ - sums.sse <= kSettled * best_sse_;
  if (accepted) {
    best_ = genes_;
    best_sse_ = sums.sse;
    best_dip_sse_ = sums.dip_sse;
  }
  if (!finite(best_sse_)) return end(Status::not_finite);
  if (settled) return end_stage();
  // Out of passes with a step still to take: the dip does not settle the vertical axis.
  if (stage_passes_ >= settings_.passes) return end(Status::degenerate_data);
  if (accepted) {
    float h[kTriangle8];
    for (int k = 0; k < tri(count_, 0); ++k) h[k] = sums.h[k];
    for (int k = 0; k < count_; ++k) {
      float& diag = h[tri(k, k)];
      diag = __builtin_fmaf(kDamping, diag, diag);
    }
    if (!solve(h, sums.b, count_, step_)) return end(Status::degenerate_data);
  } else {
    for (int k = 0; k < count_; ++k) step_[k] = 0.5f * step_[k];
  }
  bool small = true;
  for (int k = 0; k < count_; ++k) small = small && abs_of(step_[k]) < kConverged;
  if (small) return end_stage();
  genes_ = best_;
  for (int k = 0; k < count_; ++k) genes_.s[fitted_[k]] += step_[k];
  coeffs_ = coeffs_of(genes_);
}

// Stage 1 converged: the joint stage from its answer (unless its weight is 0), or done.
void VerticalRun::end_stage() {
  if (joint_ || !(settings_.joint_weight > 0.0f)) return end(Status::ok);
  joint_ = true;
  fitted_ = kJoint;
  count_ = kJointGeneCount;
  stage_passes_ = 0;
  genes_ = best_;
  coeffs_ = coeffs_of(genes_);
}

// Done, at the accepted genes.
void VerticalRun::end(Status st) {
  status_ = st;
  genes_ = best_;
  rms_ = __builtin_sqrtf(best_dip_sse_ / static_cast<float>(samples_));
  finished_ = true;
}

Status VerticalRun::finish(VerticalResult& out) {
  if (!running_ || !finished_) return Status::not_running;
  running_ = false;
  out.genes = genes_;
  out.passes = passes_;
  out.joint_passes = joint_passes_;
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
                                             s.accel_tolerance, io.dip_ref, s.noise_weighted)
                   : dataset_fitness(io.genes, data, io.norm, 0.0f, s.accel_tolerance);
  for (float g : io.genes.s)
    if (!finite(g)) return Status::not_finite;
  const DiagonalCheck diag = check_diagonal(io.genes);
  if (diag.mirror != kGeneCount) return Status::mirror_solution;
  if (diag.degenerate != kGeneCount) return Status::degenerate_solution;
  // The joint stage moves the x and y rows too: the test the GA's result passed, on them, with
  // the z row the identity's as in the reduced model the GA fitted.
  Genes horizontal = io.genes;
  for (int j : kVertical) horizontal.s[j] = 0.0f;
  return check_solution(horizontal, data, io.norm);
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
