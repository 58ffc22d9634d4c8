#include "ahrs/app/quality.hpp"

#include <math.h>

namespace ahrs::app {

using ahrs::core::Status;
using ahrs::protocol::ErrorCode;

namespace {

void fail(GateVerdict& v, ErrorCode e, uint32_t detail = 0) {
  if (v.status == ErrorCode::ok) {
    v.status = e;
    v.detail = detail;
  }
  v.reasons |= ahrs::protocol::quality_bit(e);
}

// The diagonal of I - K: positive (else the field is mirrored) and clear of zero (else the
// correction flattens the field), as check_solution requires of GA results. Returns the gene
// index of the first bad element, or -1.
int bad_diagonal(const ahrs::core::Genes& g, ErrorCode& code) {
  const int genes[3] = {ahrs::core::kK00, ahrs::core::kK11, ahrs::core::kK22};
  for (int gene : genes) {
    const float d = 1.0f - g.s[gene];
    if (!(d > 0.0f)) {
      code = ErrorCode::mirror_solution;
      return gene;
    }
    if (d < 0.05f) {
      code = ErrorCode::degenerate_solution;
      return gene;
    }
  }
  return -1;
}

}  // namespace

GateVerdict gate_on_device(const ahrs::core::GaResult& r, const ahrs::core::Dataset& data) {
  GateVerdict v;
  switch (ahrs::core::check_solution(r.genes, data, r.norm)) {
    case Status::ok:
      break;
    case Status::mirror_solution: {
      ErrorCode c = ErrorCode::mirror_solution;
      const int gene = bad_diagonal(r.genes, c);
      fail(v, ErrorCode::mirror_solution, gene < 0 ? 0u : static_cast<uint32_t>(gene));
      break;
    }
    case Status::degenerate_solution:
      fail(v, ErrorCode::degenerate_solution);
      break;
    default:  // not finite: not a quality question, the fit itself failed
      v.status = ErrorCode::fit_failed;
      break;
  }
  return v;
}

GateVerdict gate_upload(const CalibrationRecord& c) {
  GateVerdict v;
  ErrorCode code = ErrorCode::ok;
  const int gene = bad_diagonal(c.genes, code);
  if (gene >= 0) fail(v, code, static_cast<uint32_t>(gene));
  return v;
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
