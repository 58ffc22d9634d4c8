#include "plausibility.hpp"

#include "ahrs/core/vertical.hpp"

#include <fmt/format.h>

#include <cmath>

#include "ahrs/control_codes.hpp"
#include "ahrs/core/model.hpp"

namespace ahrs::ahrsd {
namespace {

ojson not_checked(const std::string& why) { return {{"checked", false}, {"why", why}}; }

}  // namespace

ojson place_json(const PlaceCheck& p) {
  return {{"location", p.location}, {"date", p.year}, {"wmm_field_tolerance", p.field_tolerance_pct},
          {"wmm_dip_tolerance", p.dip_tolerance_deg}};
}

std::optional<PlaceCheck> place_check_of(CommandContext& ctx) {
  if (!ctx.has("location")) {
    for (const char* key : {"date", "wmm_field_tolerance", "wmm_dip_tolerance"})
      if (ctx.has(key))
        throw control::error("bad_parameter", std::string("calibrate: ") + key + " needs location");
    return std::nullopt;
  }
  PlaceCheck p;
  p.location = ctx.get_string("location", "");
  const std::string date = ctx.get_string("date", "today");
  try {
    p.year = wmm::parse_date(date);
    p.field = wmm::Model::wmm2025().at(wmm::parse_location(p.location), p.year);
  } catch (const Error& e) {
    throw control::error("bad_parameter", std::string("calibrate: location ") + p.location +
                                              ", date " + date + ": " + e.what());
  }
  p.field_tolerance_pct = ctx.get_number("wmm_field_tolerance", 30.0, 0.1, 100.0);
  p.dip_tolerance_deg = ctx.get_number("wmm_dip_tolerance", 3.0, 0.01, 90.0);
  return p;
}

namespace {

// One check: its record and, when it fails, why (empty: passed or not checked).
struct Check {
  ojson record;
  std::string refusal;
};

Check field_check(const PlaceCheck& place, const ojson& measured) {
  if (!measured.is_number())  // a singular correction: fail closed
    return {not_checked("the measured field could not be computed from the correction"),
            "the measured field could not be computed from the correction"};
  const double m = measured.get<double>();
  const double expected = place.field.f_nt / 1000.0;
  const double off = 100.0 * (m / expected - 1.0);
  const bool ok = std::fabs(off) <= place.field_tolerance_pct;
  Check c{{{"checked", true}, {"measured_ut", m}, {"expected_ut", expected},
           {"difference_pct", off}, {"tolerance_pct", place.field_tolerance_pct}, {"ok", ok}},
          ""};
  if (!ok)
    c.refusal = fmt::format("the measured field {:.1f} uT is {:+.1f} % from the model's {:.1f} uT "
                            "(tolerance {:g} %)", m, off, expected, place.field_tolerance_pct);
  return c;
}

Check dip_check(const PlaceCheck& place, const ojson& dip) {
  if (!dip.is_number())
    return {not_checked("no accelerometer reading near 1 g in the run's dataset"), ""};
  const double d = dip.get<double>();
  const double inclination = place.field.inclination_deg;
  const double off = d - inclination;
  const bool ok = std::fabs(off) <= place.dip_tolerance_deg;
  Check c{{{"checked", true}, {"accelerometer_deg", d}, {"expected_deg", inclination},
           {"difference_deg", off}, {"tolerance_deg", place.dip_tolerance_deg}, {"ok", ok}},
          ""};
  if (!ok)
    c.refusal = fmt::format("the accelerometer's dip {:.2f} deg is {:+.2f} deg from the model's "
                            "inclination {:.2f} deg (tolerance {:g} deg)",
                            d, off, inclination, place.dip_tolerance_deg);
  return c;
}

}  // namespace

Plausibility check_plausibility(const PlaceCheck& place, const ojson& result) {
  const ojson ph = result.value("physical", ojson::object());
  const unsigned mask = result.value("gene_mask", static_cast<unsigned>(core::kAllGenes));
  const bool full = mask == core::kAllGenes;
  Check field{not_checked("the reduced model's scale is not the field's"), ""};
  Check dip{not_checked(mask == core::kYawVerticalGenes
                            ? "the vertical axis was fitted to the model's inclination"
                            : "the reduced model leaves the vertical axis uncalibrated"),
            ""};
  if (full) {
    field = field_check(place, ph.value("measured_field_ut", ojson()));
    dip = dip_check(place, ph.value("dip_deg", ojson()));
  }
  Plausibility out;
  out.refusal = field.refusal;
  if (!dip.refusal.empty()) out.refusal += (out.refusal.empty() ? "" : "; ") + dip.refusal;
  out.record = {{"model", wmm::Model::wmm2025().name()}, {"location", place.location},
                {"date", place.year}, {"declination_deg", place.field.declination_deg},
                {"field", field.record}, {"dip", dip.record}, {"plausible", out.refusal.empty()}};
  return out;
}

}  // namespace ahrs::ahrsd
