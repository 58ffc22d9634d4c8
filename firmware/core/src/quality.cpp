#include "ahrs/core/quality.hpp"

#include "ahrs/core/fitness.hpp"
#include "ahrs/core/ga.hpp"

namespace ahrs::core {
namespace {

constexpr double abs_d(double v) { return v < 0.0 ? -v : v; }
constexpr float abs_f(float v) { return v < 0.0f ? -v : v; }

// Full-sphere standard error per unit noise and per sqrt(sample) of each gene (header comment),
// squared, in gene order Δx0 Δx1 Δx2 k00 k10 k11 k20 k21 k22: 3 for Δx, 6 for k_ii, 15 for k_ij.
constexpr double kVariance[kGeneCount] = {3.0, 3.0, 3.0, 6.0, 15.0, 6.0, 15.0, 15.0, 6.0};
static_assert(kVariance[kK20] == 15.0 && kVariance[kK22] == 6.0, "k20 off-diagonal, k22 diagonal");

// A ridge of this much of each diagonal keeps the inverse finite; a gene in a null direction
// then gets a ratio of ~1e4 and more, reported as kUndetermined above kSingularRatio.
constexpr double kRidge = 1e-9;
constexpr float kSingularRatio = 1e3f;

// The Jacobian row of one sample: ∂/∂gene of a function of X = (I - K)·d - ΔX whose gradient
// with respect to X is w. ∂X/∂Δx_j = -e_j, ∂X/∂k_ij = -d_j·e_i (signs drop out of JᵀJ).
void jacobian_row(const float w[3], const Vec3f& d, float row[kGeneCount]) {
  row[kDx0] = w[0];
  row[kDx1] = w[1];
  row[kDx2] = w[2];
  row[kK00] = w[0] * d.x;
  row[kK10] = w[1] * d.x;
  row[kK11] = w[1] * d.y;
  row[kK20] = w[2] * d.x;
  row[kK21] = w[2] * d.y;
  row[kK22] = w[2] * d.z;
}

constexpr int kTriangle = kGeneCount * (kGeneCount + 1) / 2;  // 45 entries of a lower triangle
constexpr uint32_t kBlock = 64;                                // samples per float block

// Σ row·rowᵀ and Σ row, in float over blocks of kBlock samples (the board's FPU is single
// precision; software double per product would cost ~1 s on 4096 samples), each block then
// added into double: the float sums stay short, the total exact enough for a ratio.
struct OuterSum {
  double total[kTriangle] = {};
  double sum[kGeneCount] = {};
  float block[kTriangle] = {};
  float block_sum[kGeneCount] = {};
  uint32_t in_block = 0;
  uint32_t count = 0;

  void add(const float row[kGeneCount]) {
    int k = 0;
    for (int i = 0; i < kGeneCount; ++i) {
      block_sum[i] += row[i];
      for (int j = 0; j <= i; ++j) block[k++] += row[i] * row[j];
    }
    ++count;
    if (++in_block == kBlock) flush();
  }
  void flush() {
    for (int k = 0; k < kTriangle; ++k) {
      total[k] += static_cast<double>(block[k]);
      block[k] = 0.0f;
    }
    for (int i = 0; i < kGeneCount; ++i) {
      sum[i] += static_cast<double>(block_sum[i]);
      block_sum[i] = 0.0f;
    }
    in_block = 0;
  }
  double at(int i, int j) const {
    return i >= j ? total[i * (i + 1) / 2 + j] : total[j * (j + 1) / 2 + i];
  }
};

// Inverts the symmetric positive definite k×k matrix a in place (Gauss-Jordan without pivoting,
// stable for SPD). False when a pivot is not positive.
bool invert_spd(double a[kGeneCount][kGeneCount], int k) {
  for (int p = 0; p < k; ++p) {
    const double piv = a[p][p];
    if (!(piv > 0.0)) return false;
    const double inv = 1.0 / piv;
    for (int j = 0; j < k; ++j) a[p][j] *= inv;
    a[p][p] = inv;
    for (int i = 0; i < k; ++i) {
      if (i == p) continue;
      const double f = a[i][p];
      if (f == 0.0) continue;
      for (int j = 0; j < k; ++j) a[i][j] -= f * a[p][j];
      a[i][p] = -f * inv;
    }
  }
  return true;
}

void fail(GateVerdict& v, Gate g, uint32_t detail = 0) {
  if (v.ok) {
    v.ok = false;
    v.first = g;
    v.detail = detail;
  }
  v.reasons |= gate_bit(g);
}

// mirror / degenerate (diagonal and genes outside the mask): the solution itself is invalid.
// The diagonal is check_solution's own test (ga.hpp), with the gene it found.
void validity_gates(const Genes& g, uint16_t mask, GateVerdict& v) {
  const DiagonalCheck diag = check_diagonal(g);
  if (diag.mirror != kGeneCount) fail(v, Gate::mirror, static_cast<uint32_t>(diag.mirror));
  if (diag.degenerate != kGeneCount)
    fail(v, Gate::degenerate, static_cast<uint32_t>(diag.degenerate));
  for (int i = 0; i < kGeneCount; ++i)
    if ((mask & (1u << i)) == 0 && g.s[i] != 0.0f) {
      fail(v, Gate::degenerate, static_cast<uint32_t>(i));
      break;
    }
}

// The gain and off-diagonal bounds.
void bound_gates(const Genes& g, const GateLimits& lim, GateVerdict& v) {
  const int diag[3] = {kK00, kK11, kK22};
  for (int gene : diag)
    if (!(abs_f(g.s[gene]) <= lim.gain_max)) {
      fail(v, Gate::gain_range, static_cast<uint32_t>(gene));
      break;
    }
  const int off[3] = {kK10, kK20, kK21};
  for (int gene : off)
    if (!(abs_f(g.s[gene]) <= lim.off_diagonal_max)) {
      fail(v, Gate::off_diagonal, static_cast<uint32_t>(gene));
      break;
    }
}

// The limit of a figure judged against the noise (GateLimits::noise_factor): the larger of the
// fixed limit and the noise's allowance, the allowance at most the ceiling.
float noise_limit(float fixed, float allowance, float ceiling) {
  const float a = allowance < ceiling ? allowance : ceiling;
  return a > fixed ? a : fixed;
}

// The corrected field's noise per axis from consecutive samples (sample_noise of each axis,
// their root mean square): how far consecutive samples are from a straight-line motion.
float axis_noise(const Coeffs& c, const Dataset& data, const Normalisation& n, float inv_scale) {
  float sum = 0.0f;
  for (int axis = 0; axis < 3; ++axis) {
    const float s = sample_noise(data.count, [&](uint32_t i, float& v) {
      const Vec3f x = corrected(c, normalised(n, inv_scale, data.samples[i]));
      v = axis == 0 ? x.x : axis == 1 ? x.y : x.z;
      return true;
    });
    sum += s * s;
  }
  return __builtin_sqrtf(sum / 3.0f);
}

bool full_model(uint16_t mask) {
  return (mask & ((1u << kDx2) | (1u << kK20) | (1u << kK21) | (1u << kK22))) != 0;
}

// Whether `c` determines the model c.det.mask: cells and every gene's ratio. detail: the first
// undetermined gene, or kGeneCount when the cells are too few.
bool covered(const Coverage& c, const GateLimits& lim, uint32_t& detail) {
  for (int i = 0; i < kGeneCount; ++i)
    if ((c.det.mask & (1u << i)) != 0 && (c.det.determined & (1u << i)) == 0) {
      detail = static_cast<uint32_t>(i);
      return false;
    }
  const float need = full_model(c.det.mask) ? lim.coverage_min_full : lim.coverage_min_reduced;
  if (!(c.share >= need)) {
    detail = kGeneCount;
    return false;
  }
  return true;
}

}  // namespace

uint32_t coverage_cell(float x, float y, float z) {
  const float len = __builtin_sqrtf(x * x + y * y + z * z);
  const float uz = z / len;
  const uint32_t band = uz < -0.5f ? 0u : uz < 0.0f ? 1u : uz < 0.5f ? 2u : 3u;
  const float ax = abs_f(x);
  const float ay = abs_f(y);
  const uint32_t quadrant = (x < 0.0f ? 1u : 0u) * 2u + (y < 0.0f ? 1u : 0u);
  const uint32_t sector = quadrant * 2u + (ay > ax ? 1u : 0u);
  return band * 8u + sector;
}

uint32_t cells_hit(uint32_t cells) {
  uint32_t n = 0;
  for (uint32_t c = cells; c != 0; c &= c - 1) ++n;
  return n;
}

float coverage_share(uint32_t cells) {
  return static_cast<float>(cells_hit(cells)) / static_cast<float>(kCoverageCells);
}

uint32_t dataset_cells(const Dataset& data, const Normalisation& n) {
  if (!(n.scale > 0.0f)) return 0;
  const float inv_scale = 1.0f / n.scale;
  uint32_t cells = 0;
  for (uint32_t i = 0; i < data.count; ++i) {
    const Vec3f d = normalised(n, inv_scale, data.samples[i]);
    if (!(d.x * d.x + d.y * d.y + d.z * d.z > 0.0f)) continue;
    cells |= 1u << coverage_cell(d.x, d.y, d.z);
  }
  return cells;
}

namespace {

// The mean dip cosine of the corrected samples with a gravity direction, the c̄ at which
// determination() linearises the dip. Linearised as at the solution the fit aims for, |X| = 1
// and the dip cosine c = ĝ·X/|X| the same c̄ for every sample: then ∂c/∂X = ĝ - c̄·u. Taken at
// the measured c instead, a dataset that is still distorted (g = 0, before the fit) would seem
// to determine genes through the distortion itself, which the fit removes (a board that only
// yaws would seem to determine Δx2). So a first pass finds c̄.
double dip_mean_of(const Coeffs& c, const Dataset& data, const Normalisation& n, float inv_scale,
                   float accel_tolerance) {
  double sum = 0.0;
  uint32_t count = 0;
  for (uint32_t s = 0; s < data.count; ++s) {
    const Vec3f gd = gravity_direction(data, s, accel_tolerance);
    if (gd.x == 0.0f && gd.y == 0.0f && gd.z == 0.0f) continue;
    const Vec3f x = corrected(c, normalised(n, inv_scale, data.samples[s]));
    const float len = __builtin_sqrtf(norm2(x));
    if (!(len > 0.0f)) continue;
    sum += static_cast<double>(dip_cosine(x, len, gd));
    ++count;
  }
  return count > 0 ? sum / static_cast<double>(count) : 0.0;
}

// The Jacobian rows' outer sums: the magnitude's of every sample, and with `dip` the dip's of
// the samples with a gravity direction, linearised at cbar.
void add_rows(const Coeffs& c, const Dataset& data, const Normalisation& n, float inv_scale,
              bool dip, float cbar, float accel_tolerance, OuterSum& mag, OuterSum& dips) {
  for (uint32_t s = 0; s < data.count; ++s) {
    const Vec3f d = normalised(n, inv_scale, data.samples[s]);
    const Vec3f x = corrected(c, d);
    const float len = __builtin_sqrtf(norm2(x));
    if (!(len > 0.0f)) continue;
    const float u[3] = {x.x / len, x.y / len, x.z / len};
    float row[kGeneCount];
    jacobian_row(u, d, row);
    mag.add(row);
    if (!dip) continue;
    const Vec3f gd = gravity_direction(data, s, accel_tolerance);
    if (gd.x == 0.0f && gd.y == 0.0f && gd.z == 0.0f) continue;
    const float w[3] = {gd.x - cbar * u[0], gd.y - cbar * u[1], gd.z - cbar * u[2]};
    jacobian_row(w, d, row);
    dips.add(row);
  }
  mag.flush();
  dips.flush();
}

// The masked sub-matrix of the k genes idx: magnitude + λ·(dip rows about their mean), plus
// the ridge.
void masked_normal(const OuterSum& mag, const OuterSum& dips, float dip_weight,
                   const int idx[kGeneCount], int k, double a[kGeneCount][kGeneCount]) {
  const uint32_t n_dip = dips.count;
  for (int p = 0; p < k; ++p) {
    for (int q = 0; q <= p; ++q) {
      const int i = idx[p], j = idx[q];
      double v = mag.at(i, j);
      if (n_dip > 0)
        v += static_cast<double>(dip_weight) *
             (dips.at(i, j) - dips.sum[i] * dips.sum[j] / static_cast<double>(n_dip));
      a[p][q] = v;
      a[q][p] = v;
    }
  }
  for (int p = 0; p < k; ++p) a[p][p] += kRidge * abs_d(a[p][p]) + 1e-300;
}

// Each fitted gene's ratio from the inverted sub-matrix a (kUndetermined where it did not
// invert or the ratio is not finite), and which of them are within `limit`.
void set_ratios(const double a[kGeneCount][kGeneCount], bool inverted, const int idx[kGeneCount],
                int k, uint32_t samples, float limit, Determination& out) {
  const double count = static_cast<double>(samples);
  for (int p = 0; p < k; ++p) {
    const int i = idx[p];
    float ratio = kUndetermined;
    if (inverted && a[p][p] > 0.0) {
      const double rel = count * a[p][p] / kVariance[i];  // (standard error ratio)²
      const float r = __builtin_sqrtf(static_cast<float>(rel));
      if (finite(r) && r < kSingularRatio) ratio = r;
    }
    out.ratio[i] = ratio;
    if (ratio <= limit) out.determined = static_cast<uint16_t>(out.determined | (1u << i));
  }
}

}  // namespace

Determination determination(const Genes& g, const Dataset& data, const Normalisation& n,
                            uint16_t mask, float limit, float dip_weight, float accel_tolerance) {
  Determination out;
  out.mask = static_cast<uint16_t>(mask & kAllGenes);
  if (data.count == 0 || !(n.scale > 0.0f)) {
    for (int i = 0; i < kGeneCount; ++i)
      if ((out.mask & (1u << i)) != 0) out.ratio[i] = kUndetermined;
    return out;
  }
  const bool dip = dip_weight > 0.0f && data.acc_scale > 0.0f;
  const Coeffs c = coeffs_of(g);
  const float inv_scale = 1.0f / n.scale;
  const double dip_mean = dip ? dip_mean_of(c, data, n, inv_scale, accel_tolerance) : 0.0;
  OuterSum mag;  // magnitude rows
  OuterSum dips;  // dip rows, and their sum for the removal of their mean
  add_rows(c, data, n, inv_scale, dip, static_cast<float>(dip_mean), accel_tolerance, mag, dips);
  int idx[kGeneCount];
  int k = 0;
  for (int i = 0; i < kGeneCount; ++i)
    if ((out.mask & (1u << i)) != 0) idx[k++] = i;
  double a[kGeneCount][kGeneCount] = {};
  masked_normal(mag, dips, dip_weight, idx, k, a);
  const bool inverted = invert_spd(a, k);
  set_ratios(a, inverted, idx, k, data.count, limit, out);
  return out;
}

namespace {

// The coverage gate: the cells around the centre and the determination of every fitted gene.
void coverage_gate(const Genes& g, uint16_t gene_mask, const Dataset& data, const Normalisation& n,
                   const GateLimits& limits, float dip_weight, float accel_tolerance,
                   GateVerdict& v) {
  Coverage& c = v.figures.coverage;
  c.cells = dataset_cells(data, n);
  c.share = coverage_share(c.cells);
  c.det = determination(g, data, n, gene_mask, limits.determination_max, dip_weight,
                        accel_tolerance);
  uint32_t detail = 0;
  if (!covered(c, limits, detail)) fail(v, Gate::coverage, detail);
}

// Mean length of the corrected samples in input units (summed in dataset order, in float).
float field_radius(const Coeffs& c, const Dataset& data, const Normalisation& n, float inv_scale) {
  float sum_len = 0.0f;
  for (uint32_t s = 0; s < data.count; ++s)
    sum_len += __builtin_sqrtf(norm2(corrected(c, normalised(n, inv_scale, data.samples[s]))));
  const float mean_len = data.count > 0 ? sum_len / static_cast<float>(data.count) : 0.0f;
  return mean_len * n.scale * data.mag_scale;
}

// A reduced model leaves the vertical unknown: the sphere fit of a board that only yaws puts
// the centre in the plane of its samples, so the corrected field is the horizontal field alone
// (its radius may be below the minimum).
void radius_gate(float radius, uint16_t gene_mask, const GateLimits& limits, GateVerdict& v) {
  const bool full = full_model(gene_mask);
  if (!(radius <= limits.radius_max && (radius >= limits.radius_min || !full)))
    fail(v, Gate::field_radius);
}

}  // namespace

GateVerdict check_coverage(const Genes& g, uint16_t gene_mask, const Dataset& data,
                           const Normalisation& n, const GateLimits& limits, float dip_weight,
                           float accel_tolerance) {
  GateVerdict v;
  for (float s : g.s)
    if (!finite(s)) {
      fail(v, Gate::degenerate);
      return v;
    }
  coverage_gate(g, gene_mask, data, n, limits, dip_weight, accel_tolerance, v);
  QualityFigures& f = v.figures;
  f.field_radius = field_radius(coeffs_of(g), data, n, 1.0f / n.scale);
  radius_gate(f.field_radius, gene_mask, limits, v);
  return v;
}

GateVerdict check_parameters(const Genes& g, uint16_t gene_mask, const GateLimits& limits) {
  GateVerdict v;
  for (float s : g.s)
    if (!finite(s)) {
      fail(v, Gate::degenerate);
      return v;
    }
  validity_gates(g, gene_mask, v);
  bound_gates(g, limits, v);
  return v;
}

GateVerdict check_gates(const Genes& g, uint16_t gene_mask, const Dataset& data,
                        const Normalisation& n, const GateLimits& limits, float dip_weight,
                        float accel_tolerance) {
  GateVerdict v;
  QualityFigures& f = v.figures;
  for (float s : g.s)
    if (!finite(s)) {
      fail(v, Gate::degenerate);
      return v;
    }
  validity_gates(g, gene_mask, v);
  coverage_gate(g, gene_mask, data, n, limits, dip_weight, accel_tolerance, v);
  // check_solution's result: its diagonal part is validity_gates' above (the same reasons, so
  // failing degenerate again changes nothing); what it adds is every sample corrected towards one
  // point, after coverage, since that collapse is what a fit on data that do not determine it
  // tends to end in.
  if (check_solution(g, data, n) == Status::degenerate_solution) fail(v, Gate::degenerate);
  bound_gates(g, limits, v);

  // Statistics of the corrected samples: mean radius, rms, dip (from the fitness summary, the
  // dip cosine c = sin(dip): its spread in degrees is spread_c / cos(dip)).
  const FitnessSummary fs = dataset_fitness(g, data, n, dip_weight, accel_tolerance);
  const Coeffs c = coeffs_of(g);
  const float inv_scale = 1.0f / n.scale;
  f.field_radius = field_radius(c, data, n, inv_scale);
  f.rms = fs.rms;
  const bool smooth = axis_noise(c, data, n, inv_scale) <= limits.noise_smooth_max;
  if (smooth)
    f.rms_noise = sample_noise(data.count, [&](uint32_t s, float& r) {
      r = residual(c, normalised(n, inv_scale, data.samples[s]));
      return true;
    });
  f.residual_limit = noise_limit(limits.residual_max, limits.noise_factor * f.rms_noise,
                                 limits.residual_ceiling);
  // A reduced model leaves the vertical unknown (radius_gate): its dip means nothing either.
  const bool full = full_model(gene_mask);
  radius_gate(f.field_radius, gene_mask, limits, v);
  if (!(f.rms <= f.residual_limit)) fail(v, Gate::residual);
  f.dip_count = fs.dip_count;
  if (fs.dip_count > 0 && full) {
    constexpr float kDeg = 57.29577951f;
    const float cos2 = 1.0f - fs.dip_mean * fs.dip_mean;
    const float cosd = cos2 > 1e-12f ? __builtin_sqrtf(cos2) : 1e-6f;
    f.dip_spread_deg = fs.dip_spread / cosd * kDeg;
    const float noise_c = !smooth ? 0.0f : sample_noise(data.count, [&](uint32_t s, float& dc) {
      const Vec3f gd = gravity_direction(data, s, accel_tolerance);
      if (gd.x == 0.0f && gd.y == 0.0f && gd.z == 0.0f) return false;
      const Vec3f x = corrected(c, normalised(n, inv_scale, data.samples[s]));
      const float len = __builtin_sqrtf(norm2(x));
      if (!(len > 0.0f)) return false;
      dc = dip_cosine(x, len, gd);
      return true;
    });
    f.dip_noise_deg = noise_c / cosd * kDeg;
    f.dip_spread_limit_deg = noise_limit(limits.dip_spread_max_deg,
                                         limits.noise_factor * f.dip_noise_deg,
                                         limits.dip_spread_ceiling_deg);
    if (!(f.dip_spread_deg <= f.dip_spread_limit_deg)) fail(v, Gate::dip_spread);
  }
  return v;
}

uint16_t choose_gene_mask(const Dataset& data, const Normalisation& n, const GateLimits& limits,
                          float dip_weight, float accel_tolerance) {
  const Genes zero{};
  Coverage c;
  c.cells = dataset_cells(data, n);
  c.share = coverage_share(c.cells);
  uint32_t detail = 0;
  c.det = determination(zero, data, n, kAllGenes, limits.determination_max, dip_weight,
                        accel_tolerance);
  if (covered(c, limits, detail)) return kAllGenes;
  c.det = determination(zero, data, n, kYawGenes, limits.determination_max, dip_weight,
                        accel_tolerance);
  if (covered(c, limits, detail)) return kYawGenes;
  return kAllGenes;
}

namespace {

struct GateInfo {
  Gate gate;
  const char* name;
  const char* text;
};

// Every gate once, in the enum's order (gate_name indexes it).
constexpr GateInfo kGates[] = {
    {Gate::field_radius, "field_radius", "the corrected field radius is out of range"},
    {Gate::gain_range, "gain_range", "a diagonal gain is out of range"},
    {Gate::off_diagonal, "off_diagonal", "an off-diagonal (misalignment) term is too large"},
    {Gate::residual, "residual", "the fit residual is above what the sensor's own noise explains"},
    {Gate::coverage, "coverage",
     "the samples cover too little of the sphere of field directions for the parameters fitted"},
    {Gate::dip_spread, "dip_spread",
     "the dip angle varies between samples more than the sensors' own noise explains"},
    {Gate::mirror, "mirror", "the solution mirrors the field"},
    {Gate::degenerate, "degenerate", "the solution is degenerate"},
};

// The enum's own list, as a switch without a default: -Wswitch (an error in every build) names an
// enumerator left out here, and the static_assert below one left out of the table.
constexpr bool is_enumerator(Gate g) {
  switch (g) {
    case Gate::field_radius:
    case Gate::gain_range:
    case Gate::off_diagonal:
    case Gate::residual:
    case Gate::coverage:
    case Gate::dip_spread:
    case Gate::mirror:
    case Gate::degenerate:
      return true;
  }
  return false;
}

constexpr bool table_is_the_enum() {
  if (sizeof kGates / sizeof kGates[0] != kGateCount) return false;
  for (uint8_t v = 0; v < kGateCount; ++v)
    if (static_cast<uint8_t>(kGates[v].gate) != v || !is_enumerator(kGates[v].gate)) return false;
  return !is_enumerator(static_cast<Gate>(kGateCount));
}
static_assert(table_is_the_enum(), "kGates lists every gate once, in the enum's order");

}  // namespace

const char* gate_name(Gate g) {
  const auto v = static_cast<uint8_t>(g);
  return v < kGateCount ? kGates[v].name : "unknown";
}

const char* gate_text(Gate g) {
  const auto v = static_cast<uint8_t>(g);
  return v < kGateCount ? kGates[v].text : "unknown gate";
}

}  // namespace ahrs::core
