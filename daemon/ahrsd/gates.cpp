#include "gates.hpp"

#include "ahrs/core/ga.hpp"
#include "ahrs/protocol/registry.hpp"

namespace ahrs::ahrsd {

using ahrs::protocol::ErrorCode;

GateResult check_host_calibration(const core::Genes& genes, const core::Normalisation& norm,
                                  const core::Dataset& data) {
  GateResult g;
  switch (core::check_solution(genes, data, norm)) {
    case core::Status::ok: break;
    case core::Status::mirror_solution: g.code = ErrorCode::mirror_solution; break;
    case core::Status::degenerate_solution: g.code = ErrorCode::degenerate_solution; break;
    default: g.code = ErrorCode::fit_failed; break;
  }
  if (!g.ok()) g.reason = gate_sentence(g.code);
  return g;
}

std::string gate_sentence(ErrorCode code) {
  switch (code) {
    case ErrorCode::field_radius: return "the corrected field radius is out of range";
    case ErrorCode::gain_range: return "a diagonal gain is out of range";
    case ErrorCode::off_diagonal: return "an off-diagonal (misalignment) term is too large";
    case ErrorCode::residual: return "the fit residual is above the limit";
    case ErrorCode::coverage:
      return "the samples cover too little of the sphere of field directions: turn the board "
             "through more orientations";
    case ErrorCode::dip_spread: return "the dip angle varies too much between samples";
    case ErrorCode::mirror_solution:
      return "the solution mirrors the field (a diagonal element of I - K is not positive)";
    case ErrorCode::degenerate_solution:
      return "the solution is degenerate (I - K near singular, or every sample corrected to "
             "one point)";
    case ErrorCode::fit_failed: return "the fit ended with an invalid result";
    case ErrorCode::collect_timeout: return "collecting the dataset took longer than allowed";
    case ErrorCode::cancelled: return "the run was cancelled";
    default: return ahrs::protocol::error_code_text(code);
  }
}

}  // namespace ahrs::ahrsd
