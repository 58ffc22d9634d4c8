#include "quality_report.hpp"

#include <fmt/format.h>

#include <limits>

namespace ahrs::magcal {
namespace {

// Genes of each row of K and of bias in input units: row i of I - K_in is row i of A, and
// bias_in[i] adds Δx_i (correction.hpp).
constexpr uint16_t kRowGenes[3] = {(1u << core::kDx0) | (1u << core::kK00),
                                   (1u << core::kDx1) | (1u << core::kK10) | (1u << core::kK11),
                                   (1u << core::kDx2) | (1u << core::kK20) | (1u << core::kK21) |
                                       (1u << core::kK22)};

// How many times the noise a figure is (infinite for no measurable noise).
double times(float figure, float noise) {
  return noise > 0.0f ? static_cast<double>(figure) / static_cast<double>(noise)
                      : std::numeric_limits<double>::infinity();
}

std::string why(const core::GateVerdict& v, const core::GateLimits& l) {
  const core::QualityFigures& f = v.figures;
  switch (v.first) {
    case core::Gate::coverage: {
      const uint32_t gene = v.detail < core::kGeneCount ? v.detail : 0;
      const float ratio = f.coverage.det.ratio[gene];
      const std::string r = ratio >= core::kUndetermined ? std::string("not determined at all")
                                                         : fmt::format("ratio {:.3g}", ratio);
      return fmt::format("gene {} {} (limit {:.3g} times a full tumble's standard error); {} of "
                         "{} direction cells hit; turn the sensor through more orientations or "
                         "fit --model yaw",
                         core::kGeneNames[gene], r, l.determination_max,
                         core::cells_hit(f.coverage.cells), core::kCoverageCells);
    }
    case core::Gate::field_radius:
      return fmt::format("radius {:.4g}, allowed {:.4g}..{:.4g}", f.field_radius, l.radius_min,
                         l.radius_max);
    case core::Gate::residual:
      if (!(f.rms_noise > 0.0f))
        return fmt::format("rms {:.4g}, limit {:.4g}; the sensor's noise could not be measured "
                           "from consecutive samples (they are not of one continuous turn)",
                           f.rms, f.residual_limit);
      return fmt::format("rms {:.4g} is {:.3g} times the noise of consecutive samples, {:.4g}; "
                         "a good fit leaves about the noise: limit {:.4g}, the larger of {:.3g} "
                         "and {:.3g} times the noise, at most {:.3g}; the correction leaves an "
                         "error that follows the orientation",
                         f.rms, times(f.rms, f.rms_noise), f.rms_noise, f.residual_limit,
                         l.residual_max, l.noise_factor, l.residual_ceiling);
    case core::Gate::dip_spread:
      if (!(f.dip_noise_deg > 0.0f))
        return fmt::format("dip spread {:.3g}°, limit {:.3g}°; the noise could not be measured "
                           "from consecutive samples",
                           f.dip_spread_deg, f.dip_spread_limit_deg);
      return fmt::format("dip spread {:.3g}° is {:.3g} times the noise of consecutive samples, "
                         "{:.3g}°: limit {:.3g}°, the larger of {:.3g}° and {:.3g} times the "
                         "noise, at most {:.3g}°",
                         f.dip_spread_deg, times(f.dip_spread_deg, f.dip_noise_deg),
                         f.dip_noise_deg, f.dip_spread_limit_deg, l.dip_spread_max_deg,
                         l.noise_factor, l.dip_spread_ceiling_deg);
    case core::Gate::gain_range:
      return fmt::format("limit |k_ii| <= {:.3g}", l.gain_max);
    case core::Gate::off_diagonal:
      return fmt::format("limit |k_ij| <= {:.3g}", l.off_diagonal_max);
    case core::Gate::mirror:
    case core::Gate::degenerate:
      if (v.detail < core::kGeneCount) return fmt::format("gene {}", core::kGeneNames[v.detail]);
      return "";
  }
  return "";
}

}  // namespace

core::GateLimits gate_limits(const FitOptions& o) {
  core::GateLimits l;
  l.radius_min = 0.0f;
  l.radius_max = std::numeric_limits<float>::max();
  l.residual_max = o.residual_max;
  l.dip_spread_max_deg = o.dip_spread_max_deg;
  l.noise_factor = o.noise_factor;
  if (o.radius_range) {
    l.radius_min = o.radius_range->first;
    l.radius_max = o.radius_range->second;
  }
  return l;
}

std::string gate_message(const core::GateVerdict& v, const core::GateLimits& limits) {
  if (v.ok) return {};
  std::string m =
      fmt::format("quality gate {}: {}", core::gate_name(v.first), core::gate_text(v.first));
  const std::string detail = why(v, limits);
  if (!detail.empty()) m += " (" + detail + ")";
  std::string also;
  for (uint8_t g = 0; g < core::kGateCount; ++g) {
    const auto gate = static_cast<core::Gate>(g);
    if (gate != v.first && (v.reasons & core::gate_bit(gate)))
      also += (also.empty() ? "" : ", ") + std::string(core::gate_name(gate));
  }
  if (!also.empty()) m += "; also failed: " + also;
  return m;
}

nlohmann::json quality_json(const core::GateVerdict& v) {
  const core::QualityFigures& f = v.figures;
  nlohmann::json failed = nlohmann::json::array();
  for (uint8_t g = 0; g < core::kGateCount; ++g)
    if (v.reasons & (1u << g)) failed.push_back(core::gate_name(static_cast<core::Gate>(g)));
  nlohmann::json det = nlohmann::json::object();
  for (int i = 0; i < core::kGeneCount; ++i) {
    if (!(f.coverage.det.mask & (1u << i))) continue;
    const float r = f.coverage.det.ratio[i];
    det[core::kGeneNames[i]] = r >= core::kUndetermined ? nlohmann::json("undetermined") : nlohmann::json(r);
  }
  return {{"ok", v.ok},
          {"failed", failed},
          {"field_radius", f.field_radius},
          {"rms", f.rms},
          {"rms_noise", f.rms_noise},
          {"residual_limit", f.residual_limit},
          {"dip_spread_deg", f.dip_spread_deg},
          {"dip_noise_deg", f.dip_noise_deg},
          {"dip_spread_limit_deg", f.dip_spread_limit_deg},
          {"dip_count", f.dip_count},
          {"coverage",
           {{"cells_hit", core::cells_hit(f.coverage.cells)},
            {"cells", core::kCoverageCells},
            {"share", f.coverage.share},
            {"determination", det}}}};
}

nlohmann::json gene_names(uint16_t mask, bool fitted) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < core::kGeneCount; ++i)
    if (((mask >> i) & 1u) == (fitted ? 1u : 0u)) out.push_back(core::kGeneNames[i]);
  return out;
}

std::string model_name(uint16_t mask) {
  if (mask == core::kAllGenes) return "full";
  if (mask == core::kYawGenes) return "yaw";
  return fmt::format("0x{:03x}", mask);
}

void null_uncalibrated(nlohmann::ordered_json& result, uint16_t mask) {
  for (int i = 0; i < core::kGeneCount; ++i)
    if (!(mask & (1u << i))) result["solution"][static_cast<std::size_t>(i)] = nullptr;
  for (std::size_t row = 0; row < 3; ++row) {
    if ((mask & kRowGenes[row]) == kRowGenes[row]) continue;
    result["bias"][row] = nullptr;
    for (auto& v : result["K"][row]) v = nullptr;
  }
}

}  // namespace ahrs::magcal
