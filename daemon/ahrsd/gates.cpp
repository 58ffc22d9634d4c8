#include "gates.hpp"

#include <cstdio>

#include "ahrs/app/quality.hpp"
#include "ahrs/app/run_settings.hpp"
#include "ahrs/protocol/registry.hpp"

namespace ahrs::ahrsd {

using ahrs::protocol::ErrorCode;

namespace {

bool names_gene(ErrorCode c) {
  return c == ErrorCode::gain_range || c == ErrorCode::off_diagonal ||
         c == ErrorCode::mirror_solution || c == ErrorCode::degenerate_solution ||
         c == ErrorCode::coverage;
}

}  // namespace

GateResult check_host_calibration(const core::Genes& genes, const core::Normalisation& norm,
                                  const core::Dataset& data, uint16_t gene_mask,
                                  float dip_weight) {
  const core::GaSettings defaults{};
  const core::GateVerdict v = core::check_gates(genes, gene_mask, data, norm,
                                                app::board_gate_limits(), dip_weight,
                                                defaults.accel_tolerance);
  GateResult g;
  g.figures = v.figures;
  if (v.ok) return g;
  g.code = app::gate_code(v.first);
  g.reasons = v.reasons;
  g.detail = v.detail;
  g.reason = gate_sentence(g.code, g.detail);
  const std::string rest = reasons_sentence(v.reasons & ~protocol::quality_bit(g.code));
  if (!rest.empty()) g.reason += "; also " + rest;
  return g;
}

namespace {

// What the host adds to a gate's sentence (core::gate_text): the limits it was held to, the
// likely cause, what to do.
std::string gate_advice(core::Gate g) {
  const core::GateLimits& l = app::board_gate_limits();
  char buf[320];
  switch (g) {
    case core::Gate::field_radius: return " (next to iron, or a wrong sensor scale)";
    case core::Gate::gain_range:
    case core::Gate::off_diagonal: return "";
    case core::Gate::residual:
      std::snprintf(buf, sizeof buf,
                    " (more than %g %% of the field and %g times the noise measured from "
                    "consecutive samples, or above %g %%): the correction leaves an error that "
                    "follows the orientation",
                    static_cast<double>(l.residual_max) * 100.0, static_cast<double>(l.noise_factor),
                    static_cast<double>(l.residual_ceiling) * 100.0);
      return buf;
    case core::Gate::coverage:
      return ": turn the board through more orientations, use the accelerometer term, or fit the "
             "reduced model (gene mask 0: chosen by coverage)";
    case core::Gate::dip_spread:
      std::snprintf(buf, sizeof buf,
                    " (more than %g degrees and %g times its noise from consecutive samples, or "
                    "above %g degrees: the board moved or accelerated, or iron nearby)",
                    static_cast<double>(l.dip_spread_max_deg), static_cast<double>(l.noise_factor),
                    static_cast<double>(l.dip_spread_ceiling_deg));
      return buf;
    case core::Gate::mirror: return " (a diagonal element of I - K is not positive)";
    case core::Gate::degenerate:
      return " (I - K near singular, every sample corrected to one point, or a gene outside the "
             "fitted model not zero)";
  }
  return "";
}

}  // namespace

std::string gate_sentence(ErrorCode code) {
  if (protocol::is_quality_gate(code)) {
    const core::Gate g = app::gate_of(code);
    return core::gate_text(g) + gate_advice(g);
  }
  switch (code) {
    case ErrorCode::fit_failed: return "the fit ended with an invalid result";
    case ErrorCode::collect_timeout: return "collecting the dataset took longer than allowed";
    case ErrorCode::cancelled: return "the run was cancelled";
    default: return ahrs::protocol::error_code_text(code);
  }
}

std::string gate_sentence(ErrorCode code, uint32_t detail) {
  std::string s = gate_sentence(code);
  if (!names_gene(code)) return s;
  if (detail < static_cast<uint32_t>(core::kGeneCount))
    s += code == ErrorCode::coverage ? std::string(" (") + core::kGeneNames[detail] + " is not determined)"
                                     : std::string(" (") + core::kGeneNames[detail] + ")";
  else if (code == ErrorCode::coverage)
    s += " (too few of the 32 direction cells)";
  return s;
}

std::string reasons_sentence(uint32_t reasons) {
  std::string out;
  for (uint8_t bit = 0; bit < 32; ++bit) {
    if ((reasons & (1u << bit)) == 0) continue;
    const auto code = static_cast<ErrorCode>(protocol::kFirstQualityCode + bit);
    if (!protocol::is_quality_gate(code)) continue;
    if (!out.empty()) out += "; ";
    out += gate_sentence(code);
  }
  return out;
}

}  // namespace ahrs::ahrsd
