#include "ahrs/app/quality.hpp"

#include "ahrs/app/run_settings.hpp"
#include "ahrs/core/vertical.hpp"

#include <math.h>

namespace ahrs::app {

using ahrs::protocol::ErrorCode;

namespace {

GateVerdict verdict_of(const ahrs::core::GateVerdict& c) {
  GateVerdict v;
  v.figures = c.figures;
  if (c.ok) return v;
  v.status = gate_code(c.first);
  v.detail = c.detail;
  // Bit i of the core's reasons is gate i, which is bit (0x40 + i) - 0x40 of quality_reasons.
  v.reasons = c.reasons;
  return v;
}

bool all_finite(const ahrs::core::Genes& g) {
  for (float v : g.s)
    if (!ahrs::core::finite(v)) return false;
  return true;
}

}  // namespace

using ahrs::core::Gate;
static_assert(gate_code(Gate::field_radius) == ErrorCode::field_radius &&
              gate_code(Gate::gain_range) == ErrorCode::gain_range &&
              gate_code(Gate::off_diagonal) == ErrorCode::off_diagonal &&
              gate_code(Gate::residual) == ErrorCode::residual &&
              gate_code(Gate::coverage) == ErrorCode::coverage &&
              gate_code(Gate::dip_spread) == ErrorCode::dip_spread &&
              gate_code(Gate::mirror) == ErrorCode::mirror_solution &&
              gate_code(Gate::degenerate) == ErrorCode::degenerate_solution,
              "the core's gates are in the order of their protocol codes");
static_assert(ahrs::core::gate_bit(Gate::coverage) == ahrs::protocol::quality_bit(ErrorCode::coverage),
              "and their bits are the quality bits");

GateVerdict gate_on_device(const ahrs::core::GaResult& r, const ahrs::core::Dataset& data,
                           const ahrs::core::GaSettings& s, uint16_t gene_mask) {
  if (!all_finite(r.genes) || !(r.norm.scale > 0.0f)) {
    GateVerdict v;
    v.status = ErrorCode::fit_failed;  // not a quality question: the fit itself failed
    return v;
  }
  return verdict_of(ahrs::core::check_gates(r.genes, gene_mask, data, r.norm, board_gate_limits(),
                                            s.dip_weight, s.accel_tolerance));
}

GateVerdict gate_vertical(const ahrs::core::GaResult& horizontal, const ahrs::core::GaResult& r,
                          const ahrs::core::Dataset& data, const ahrs::core::GaSettings& s) {
  using ahrs::core::Gate;
  const GateVerdict v = gate_on_device(horizontal, data, s, ahrs::core::kYawGenes);
  if (v.status != ErrorCode::ok) return v;
  if (!all_finite(r.genes) || !(r.norm.scale > 0.0f)) {
    GateVerdict failed;
    failed.status = ErrorCode::fit_failed;
    return failed;
  }
  // The whole correction: its genes' validity, gains and off-diagonal terms, and the dip spread
  // (the dip is what the vertical fit made constant). Not the coverage (the determination cannot
  // see the dip's evidence for the vertical genes), nor what the horizontal result was judged on
  // above: the magnitude's residual and the field radius (after the vertical fit the magnitude
  // also carries the vertical scale k22, which level data cannot fit), and the corrected samples'
  // spread of directions (a board that only yaws sees the field on one cone around the vertical).
  ahrs::core::GateVerdict c =
      ahrs::core::check_parameters(r.genes, ahrs::core::kYawVerticalGenes, board_gate_limits());
  const ahrs::core::GateVerdict all =
      ahrs::core::check_gates(r.genes, ahrs::core::kYawVerticalGenes, data, r.norm,
                              board_gate_limits(), s.dip_weight, s.accel_tolerance);
  c.figures = all.figures;
  c.figures.coverage = v.figures.coverage;
  if ((all.reasons & ahrs::core::gate_bit(Gate::dip_spread)) != 0) {
    if (c.ok) c.first = Gate::dip_spread;
    c.ok = false;
    c.reasons |= ahrs::core::gate_bit(Gate::dip_spread);
  }
  return verdict_of(c);
}

GateVerdict gate_upload(const CalibrationRecord& c) {
  return verdict_of(ahrs::core::check_parameters(c.genes, c.gene_mask, board_gate_limits()));
}

// Dip of one sample in degrees; false when its accelerometer or corrected field is zero.
bool sample_dip(const ahrs::core::Genes& g, const ahrs::core::Normalisation& n, float inv_scale,
                const ahrs::core::RawSample& s, float& deg) {
  const ahrs::core::Vec3f b = ahrs::core::correct(g, ahrs::core::normalised(n, inv_scale, s));
  const float ax = s.acc[0], ay = s.acc[1], az = s.acc[2];
  const float la = sqrtf(ax * ax + ay * ay + az * az);
  const float lb = sqrtf(b.x * b.x + b.y * b.y + b.z * b.z);
  if (!(la > 0.0f) || !(lb > 0.0f)) return false;
  float sine = (ax * b.x + ay * b.y + az * b.z) / (la * lb);
  sine = sine > 1.0f ? 1.0f : sine < -1.0f ? -1.0f : sine;
  deg = asinf(sine) * 57.295779513f;
  return true;
}

DipStats dip_stats(const ahrs::core::Genes& g, const ahrs::core::Normalisation& n,
                   const ahrs::core::Dataset& data) {
  DipStats out;
  if (!(data.acc_scale > 0.0f) || !(n.scale > 0.0f)) return out;
  const float inv_scale = 1.0f / n.scale;
  // Two passes (mean, then spread) rather than a running sum of squares: float cancellation.
  float sum = 0.0f, deg = 0.0f;
  for (uint32_t i = 0; i < data.count; ++i) {
    if (!sample_dip(g, n, inv_scale, data.samples[i], deg)) continue;
    sum += deg;
    ++out.count;
  }
  if (out.count == 0) return out;
  out.mean_deg = sum / static_cast<float>(out.count);
  float sq = 0.0f;
  for (uint32_t i = 0; i < data.count; ++i) {
    if (!sample_dip(g, n, inv_scale, data.samples[i], deg)) continue;
    sq += (deg - out.mean_deg) * (deg - out.mean_deg);
  }
  out.spread_deg = sqrtf(sq / static_cast<float>(out.count));
  return out;
}

}  // namespace ahrs::app
