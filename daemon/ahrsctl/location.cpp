#include "location.hpp"

#include <cmath>
#include <cstdio>

#include "ahrs/core/model.hpp"
#include "ahrs/wmm/wmm.hpp"

namespace ahrs::ahrsctl {
namespace {

wmm::Field field_at(const LocationOptions& o) {
  try {
    return wmm::Model::wmm2025().at(wmm::parse_location(o.location), wmm::parse_date(o.date));
  } catch (const wmm::Error& e) {
    throw CtlError(kExitUsage, std::string("--location: ") + e.what());
  }
}

}  // namespace

void add_location_options(CLI::App* c, LocationOptions& o, bool gate) {
  CLI::Option* loc = c->add_option(
      "--location", o.location,
      "LAT,LON[,HEIGHT]: the World Magnetic Model's declination there (degrees, metres above "
      "WGS-84)" + std::string(gate ? "; checks the result's field strength and dip against the model's"
                                   : " for true heading"));
  c->add_option("--date", o.date, "date for --location: YYYY-MM-DD or a decimal year (default "
                                  "today)")
      ->needs(loc);
  if (gate)
    c->add_option("--wmm-field-tolerance", o.field_tolerance_pct,
                  "--location: the measured field within this many percent of the model's")
        ->check(CLI::Range(0.1, 100.0))
        ->capture_default_str();
  if (gate)
    c->add_option("--wmm-dip-tolerance", o.dip_tolerance_deg,
                  "--location: the accelerometer's dip within this many degrees of the model's "
                  "inclination")
        ->check(CLI::Range(0.01, 90.0))
        ->capture_default_str();
}

std::optional<double> location_declination(const LocationOptions& o) {
  if (o.location.empty()) return std::nullopt;
  return field_at(o).declination_deg;
}

namespace {

// The field strength check: empty when plausible, else why not.
std::string check_field(const ojson& res, const wmm::Field& f, const LocationOptions& o) {
  const ojson& g = res.at("solution");  // normalised genes: k00, k11, k22 at 3, 5, 8
  const double det = (1.0 - g[3].get<double>()) * (1.0 - g[5].get<double>()) *
                     (1.0 - g[8].get<double>());
  const double measured_nt = res.at("normalisation").at("scale").get<double>() * 1000.0 /
                             std::cbrt(det);
  const double off = 100.0 * (measured_nt / f.f_nt - 1.0);
  const bool ok = std::fabs(off) <= o.field_tolerance_pct;
  std::fprintf(stderr, "location: measured field %.0f nT, %s's %.0f nT there (%+.1f %%, "
                       "tolerance %g %%): %s; declination %+.2f deg\n",
               measured_nt, wmm::Model::wmm2025().name().c_str(), f.f_nt, off,
               o.field_tolerance_pct, ok ? "plausible" : "NOT plausible", f.declination_deg);
  if (ok) return "";
  char why[160];
  std::snprintf(why, sizeof why, "the measured field %.0f nT is %+.1f %% from the model's %.0f nT",
                measured_nt, off, f.f_nt);
  return why;
}

// The dip check: empty when plausible or not checkable (said so), else why not.
std::string check_dip(const ojson& res, const wmm::Field& f, const LocationOptions& o) {
  const ojson dip = res.contains("physical") ? res["physical"].value("dip_deg", ojson()) : ojson();
  if (!dip.is_number()) {
    std::fprintf(stderr, "location: dip not checked: no accelerometer reading near 1 g in the "
                         "dataset, or it was not downloaded\n");
    return "";
  }
  const double off = dip.get<double>() - f.inclination_deg;
  const bool ok = std::fabs(off) <= o.dip_tolerance_deg;
  std::fprintf(stderr, "location: accelerometer dip %.2f deg, the model's inclination %.2f deg "
                       "(%+.2f deg, tolerance %g deg): %s\n",
               dip.get<double>(), f.inclination_deg, off, o.dip_tolerance_deg,
               ok ? "plausible" : "NOT plausible");
  if (ok) return "";
  char why[160];
  std::snprintf(why, sizeof why, "the accelerometer's dip %.2f deg is %+.2f deg from the model's "
                "inclination %.2f deg", dip.get<double>(), off, f.inclination_deg);
  return why;
}

}  // namespace

void check_calibration(const ojson& result, const LocationOptions& o) {
  if (o.location.empty()) return;
  const wmm::Field f = field_at(o);
  const ojson& res = result.at("result");
  if (res.value("gene_mask", static_cast<unsigned>(core::kAllGenes)) != core::kAllGenes) {
    std::fprintf(stderr, "location: field strength and dip not checked: the reduced model's "
                         "scale is not the field's and its vertical axis is not calibrated\n");
    return;
  }
  const std::string field = check_field(res, f, o);
  const std::string dip = check_dip(res, f, o);
  if (field.empty() && dip.empty()) return;
  throw CtlError(kExitFailed, "calibrate: the calibration is not plausible at " + o.location + ": " +
                                  field + (field.empty() || dip.empty() ? "" : "; ") + dip +
                                  ": check the place, the date and for iron nearby; do not store");
}

}  // namespace ahrs::ahrsctl
