// The refinement of refine.hpp. Derivatives, per sample, with e = A·n - ΔX, ρ = |e|, u = e/ρ:
// a scalar φ(e, A) has ∂φ/∂Δx_j = -a_j and ∂φ/∂k_ij = -a_i·n_j - B_ij, a = ∂φ/∂e, B = ∂φ/∂A
// (∂e/∂Δx = -I, ∂e_i/∂k_ij = -n_j, ∂A_ij/∂k_ij = -1). With t = Aᵀu, s = Aᵀw, P = AAᵀ:
//   r = 1 - ρ:      a = -u,                                          B = 0
//   c = ĝ·u:        a = w = (ĝ - c·u)/ρ,                             B = 0
//   q = uᵀPu = |t|²: a = 2(Pu - q·u)/ρ,                              B = 2·u ⊗ t
//   v = wᵀPw = |s|²: a = (2/ρ)(-(tᵀs)·w - (c/ρ)(Pw - (tᵀs)·u) - v·u), B = 2·w ⊗ s
// Half the gradient of F_w: Σ (r/q)∇r - (r²/2q²)∇q for the magnitude, and for the dip
// λ'·Σ (d - m)∇c/v - (d - m)²∇v/2v² (the ∂m terms cancel, m being the weighted mean), which is
// gathered from five running vectors so the data are passed once per trial. The Gauss-Newton
// matrix holds the weights: Σ ∇r∇rᵀ/q + λ'·(Σ ∇c∇cᵀ/v - (Σ∇c/v)(Σ∇c/v)ᵀ/Σ(1/v)).
#include "ahrs/core/refine.hpp"

namespace ahrs::core {
namespace {

// The relative decrease of the objective below which the descent has converged, and the
// |1 - k_ii| band that a trial may not enter (check_diagonal's degenerate threshold).
constexpr float kTolerance = 1e-6f;
constexpr float kSingularBand = 0.05f;
// Trials that need no pass (a failed factorisation, a step into the singular band) still count
// as trials, so the iteration bound holds; these are the damping increases allowed for them.
constexpr uint32_t kMaxDampingRetries = 24;

struct Lower {  // A = I - K
  float a00, a10, a11, a20, a21, a22;
};

Lower lower_of(const Coeffs& c) { return Lower{c.a00, c.a10, c.a11, c.a20, c.a21, c.a22}; }

Vec3f a_transpose(const Lower& a, Vec3f x) {
  return Vec3f{(a.a00 * x.x + a.a10 * x.y) + a.a20 * x.z, a.a11 * x.y + a.a21 * x.z, a.a22 * x.z};
}

Vec3f a_times(const Lower& a, Vec3f x) {
  return Vec3f{a.a00 * x.x, a.a10 * x.x + a.a11 * x.y, (a.a20 * x.x + a.a21 * x.y) + a.a22 * x.z};
}

float dot(Vec3f a, Vec3f b) { return (a.x * b.x + a.y * b.y) + a.z * b.z; }

// The gene vector of a scalar with ∂/∂e = a and ∂/∂A = b ⊗ t (header comment).
void gene_vector(Vec3f a, Vec3f n, Vec3f b, Vec3f t, float* out) {
  out[kDx0] = -a.x;
  out[kDx1] = -a.y;
  out[kDx2] = -a.z;
  out[kK00] = -(a.x * n.x) - b.x * t.x;
  out[kK10] = -(a.y * n.x) - b.y * t.x;
  out[kK11] = -(a.y * n.y) - b.y * t.y;
  out[kK20] = -(a.z * n.x) - b.z * t.x;
  out[kK21] = -(a.z * n.y) - b.z * t.y;
  out[kK22] = -(a.z * n.z) - b.z * t.z;
}

void add_scaled(float* acc, float w, const float* x) {
  for (int i = 0; i < kGeneCount; ++i) acc[i] = acc[i] + w * x[i];
}

// acc += w·x·xᵀ, lower triangle.
void rank_update(float* acc, float w, const float* x) {
  int k = 0;
  for (int i = 0; i < kGeneCount; ++i) {
    const float wx = w * x[i];
    for (int j = 0; j <= i; ++j, ++k) acc[k] = acc[k] + wx * x[j];
  }
}

void add_sums(RefineSums& to, const RefineSums& from) {
  for (int k = 0; k < kTriangle; ++k) {
    to.h[k] = to.h[k] + from.h[k];
    to.hc[k] = to.hc[k] + from.hc[k];
  }
  for (int i = 0; i < kGeneCount; ++i) {
    to.g[i] = to.g[i] + from.g[i];
    to.gc[i] = to.gc[i] + from.gc[i];
    to.gdc[i] = to.gdc[i] + from.gdc[i];
    to.v0[i] = to.v0[i] + from.v0[i];
    to.v1[i] = to.v1[i] + from.v1[i];
    to.v2[i] = to.v2[i] + from.v2[i];
  }
  to.f = to.f + from.f;
  to.t0 = to.t0 + from.t0;
  to.t1 = to.t1 + from.t1;
  to.t2 = to.t2 + from.t2;
}

// The dip part of one sample (F_w): c, w, v and their gene vectors.
void add_dip(RefineSums& s, const Lower& a, Vec3f n, Vec3f u, Vec3f t, float inv_rho, Vec3f g,
             float ref) {
  const float c = dot(g, u);
  const Vec3f w{(g.x - c * u.x) * inv_rho, (g.y - c * u.y) * inv_rho, (g.z - c * u.z) * inv_rho};
  const Vec3f sw = a_transpose(a, w);
  const float v = dot(sw, sw);
  if (!(v > 0.0f)) return;
  const float inv_v = 1.0f / v;
  const Vec3f pw = a_times(a, sw);
  const float ts = dot(t, sw);
  const float k = c * inv_rho;
  const float two = 2.0f * inv_rho;
  const Vec3f av{two * ((-(ts * w.x) - k * (pw.x - ts * u.x)) - v * u.x),
                 two * ((-(ts * w.y) - k * (pw.y - ts * u.y)) - v * u.y),
                 two * ((-(ts * w.z) - k * (pw.z - ts * u.z)) - v * u.z)};
  float dc[kGeneCount], dv[kGeneCount];
  gene_vector(w, n, Vec3f{0.0f, 0.0f, 0.0f}, Vec3f{0.0f, 0.0f, 0.0f}, dc);
  gene_vector(av, n, Vec3f{2.0f * w.x, 2.0f * w.y, 2.0f * w.z}, sw, dv);
  const float d = c - ref;
  const float iv2 = inv_v * inv_v;
  s.t0 = s.t0 + inv_v;
  s.t1 = s.t1 + d * inv_v;
  s.t2 = s.t2 + (d * d) * inv_v;
  add_scaled(s.gc, inv_v, dc);
  add_scaled(s.gdc, d * inv_v, dc);
  add_scaled(s.v0, iv2, dv);
  add_scaled(s.v1, d * iv2, dv);
  add_scaled(s.v2, (d * d) * iv2, dv);
  rank_update(s.hc, inv_v, dc);
}

// One sample's share of the sums. weighted: F_w (the accelerometer term is on), else F.
void add_sample(RefineSums& s, const Coeffs& cf, const Lower& a, Vec3f n, const Vec3f* g,
                float ref) {
  const Vec3f x = corrected(cf, n);
  const float rho = __builtin_sqrtf(norm2(x));
  if (!(rho > 0.0f)) return;  // |e| is not differentiable at 0 (as on the host)
  const float r = 1.0f - rho;
  const float inv_rho = 1.0f / rho;
  const Vec3f u{x.x * inv_rho, x.y * inv_rho, x.z * inv_rho};
  float j[kGeneCount];
  gene_vector(Vec3f{-u.x, -u.y, -u.z}, n, Vec3f{0.0f, 0.0f, 0.0f}, Vec3f{0.0f, 0.0f, 0.0f}, j);
  if (g == nullptr) {
    s.f = s.f + r * r;
    add_scaled(s.g, r, j);
    rank_update(s.h, 1.0f, j);
    return;
  }
  const Vec3f t = a_transpose(a, u);
  const float q = dot(t, t);
  if (!(q > 0.0f)) return;
  const float inv_q = 1.0f / q;
  const Vec3f pu = a_times(a, t);
  const float two = 2.0f * inv_rho;
  const Vec3f aq{two * (pu.x - q * u.x), two * (pu.y - q * u.y), two * (pu.z - q * u.z)};
  float dq[kGeneCount];
  gene_vector(aq, n, Vec3f{2.0f * u.x, 2.0f * u.y, 2.0f * u.z}, t, dq);
  const float r2q = (r * r) * inv_q;
  s.f = s.f + r2q;
  add_scaled(s.g, r * inv_q, j);
  add_scaled(s.g, -0.5f * (r2q * inv_q), dq);
  rank_update(s.h, inv_q, j);
  if (g->x != 0.0f || g->y != 0.0f || g->z != 0.0f) add_dip(s, a, n, u, t, inv_rho, *g, ref);
}

// The objective, half its gradient and the Gauss-Newton matrix (full 9×9) from complete sums.
float finalise(const RefineSums& s, float lambda, float* h, float* g) {
  float f = s.f;
  for (int i = 0; i < kGeneCount; ++i) g[i] = s.g[i];
  int k = 0;
  for (int i = 0; i < kGeneCount; ++i)
    for (int j = 0; j <= i; ++j, ++k) h[i * kGeneCount + j] = h[j * kGeneCount + i] = s.h[k];
  if (!(lambda > 0.0f) || !(s.t0 > 0.0f)) return f;
  const float m = s.t1 / s.t0;
  f = f + lambda * (s.t2 - s.t1 * m);
  for (int i = 0; i < kGeneCount; ++i) {
    const float v = (s.v2[i] - (2.0f * m) * s.v1[i]) + (m * m) * s.v0[i];
    g[i] = g[i] + lambda * ((s.gdc[i] - m * s.gc[i]) - 0.5f * v);
  }
  k = 0;
  for (int i = 0; i < kGeneCount; ++i)
    for (int j = 0; j <= i; ++j, ++k) {
      const float e = lambda * (s.hc[k] - (s.gc[i] * s.gc[j]) / s.t0);
      h[i * kGeneCount + j] = h[i * kGeneCount + j] + e;
      if (j != i) h[j * kGeneCount + i] = h[i * kGeneCount + j];
    }
  return f;
}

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
        add_sample(block, cf, a, n, &g, settings_.dip_ref);
      } else {
        add_sample(block, cf, a, n, nullptr, 0.0f);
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
  const float f = finalise(pass_, lambda_of(settings_, dip_), h, g);
  if (first_pass_) {
    first_pass_ = false;
    at_current_ = pass_;
    f_current_ = f_start_ = f;
    float top = 0.0f;
    for (uint32_t a = 0; a < fitted_count_; ++a) {
      const float d = h[fitted_[a] * kGeneCount + fitted_[a]];
      if (d > top) top = d;
    }
    mu_ = 1e-3f * top;
    if (!finite(f) || !(mu_ > 0.0f)) finished_ = true;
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
  (void)finalise(at_current_, lambda_of(settings_, dip_), h, g);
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
  RefineSums total{};
  for (uint32_t first = 0; first < data.count; first += kRefineBlock) {
    RefineSums block{};
    const uint32_t end = first + kRefineBlock < data.count ? first + kRefineBlock : data.count;
    for (uint32_t i = first; i < end; ++i) {
      const Vec3f n = normalised(norm, inv_scale, data.samples[i]);
      const Vec3f g = gravity_direction(data, i, s.accel_tolerance);
      add_sample(block, cf, a, n, dip ? &g : nullptr, s.dip_ref);
    }
    add_sums(total, block);
  }
  float h[kGeneCount * kGeneCount], g[kGeneCount];
  return finalise(total, lambda_of(s, dip), h, g);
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
                                             s.accel_tolerance, io.dip_ref)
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
