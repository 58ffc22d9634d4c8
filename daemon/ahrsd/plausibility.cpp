#include "plausibility.hpp"

#include <fmt/format.h>

#include <cmath>

#include "ahrs/core/model.hpp"
#include "errors.hpp"

namespace ahrs::ahrsd {
namespace {

ojson not_checked(const std::string& why) { return {{"checked", false}, {"why", why}}; }

}  // namespace

std::optional<PlaceCheck> place_check_of(CommandContext& ctx) {
  if (!ctx.has("location")) {
    for (const char* key : {"date", "wmm_field_tolerance", "wmm_dip_tolerance"})
      if (ctx.has(key))
        throw CommandError("bad_parameter", std::string("calibrate: ") + key + " needs location");
    return std::nullopt;
  }
  PlaceCheck p;
  p.location = ctx.get_string("location", "");
  const std::string date = ctx.get_string("date", "today");
  try {
    p.year = wmm::parse_date(date);
    p.field = wmm::Model::wmm2025().at(wmm::parse_location(p.location), p.year);
  } catch (const wmm::Error& e) {
    throw CommandError("bad_parameter", std::string("calibrate: location ") + p.location + ", date " +
                                            date + ": " + e.what());
  }
  p.field_tolerance_pct = ctx.get_number("wmm_field_tolerance", 30.0, 0.1, 100.0);
  p.dip_tolerance_deg = ctx.get_number("wmm_dip_tolerance", 3.0, 0.01, 90.0);
  return p;
}

Plausibility check_plausibility(const PlaceCheck& place, const ojson& result) {
  const wmm::Field& f = place.field;
  Plausibility out;
  ojson field_check, dip_check;
  const ojson ph = result.value("physical", ojson::object());
  const bool full = result.value("gene_mask", static_cast<unsigned>(core::kAllGenes)) == core::kAllGenes;
  const ojson measured = ph.value("measured_field_ut", ojson());
  const ojson dip = ph.value("dip_deg", ojson());
  auto refuse = [&](const std::string& why) {
    out.refusal += (out.refusal.empty() ? "" : "; ") + why;
  };
  if (!full) {
    field_check = not_checked("the reduced model's scale is not the field's");
    dip_check = not_checked("the reduced model leaves the vertical axis uncalibrated");
  } else {
    const double m = measured.get<double>();
    const double expected = f.f_nt / 1000.0;
    const double off = 100.0 * (m / expected - 1.0);
    const bool ok = std::fabs(off) <= place.field_tolerance_pct;
    field_check = {{"checked", true}, {"measured_ut", m}, {"expected_ut", expected},
                   {"difference_pct", off}, {"tolerance_pct", place.field_tolerance_pct}, {"ok", ok}};
    if (!ok)
      refuse(fmt::format("the measured field {:.1f} uT is {:+.1f} % from the model's {:.1f} uT "
                         "(tolerance {:g} %)", m, off, expected, place.field_tolerance_pct));
    if (!dip.is_number()) {
      dip_check = not_checked("no accelerometer reading near 1 g in the run's dataset, or no dataset");
    } else {
      const double d = dip.get<double>();
      const double doff = d - f.inclination_deg;
      const bool dok = std::fabs(doff) <= place.dip_tolerance_deg;
      dip_check = {{"checked", true}, {"accelerometer_deg", d}, {"expected_deg", f.inclination_deg},
                   {"difference_deg", doff}, {"tolerance_deg", place.dip_tolerance_deg}, {"ok", dok}};
      if (!dok)
        refuse(fmt::format("the accelerometer's dip {:.2f} deg is {:+.2f} deg from the model's "
                           "inclination {:.2f} deg (tolerance {:g} deg)",
                           d, doff, f.inclination_deg, place.dip_tolerance_deg));
    }
  }
  out.record = {{"model", wmm::Model::wmm2025().name()}, {"location", place.location},
                {"date", place.year}, {"declination_deg", f.declination_deg},
                {"field", field_check}, {"dip", dip_check}, {"plausible", out.refusal.empty()}};
  return out;
}

}  // namespace ahrs::ahrsd
