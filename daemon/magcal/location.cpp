#include "location.hpp"

#include <fmt/format.h>

#include <cmath>

#include "ahrs/estimators/yaw_vertical.hpp"
#include "ahrs/hostcal/correction.hpp"
#include "commands.hpp"

namespace ahrs::magcal {
namespace {

// nT per input unit; 0 for "none" (the strength is then not checked).
double nt_per_unit(const std::string& unit) {
  if (unit == "uT") return 1000.0;
  if (unit == "nT") return 1.0;
  if (unit == "G") return 1e5;
  if (unit == "mG") return 100.0;
  return 0.0;
}

nlohmann::json not_checked(const std::string& why) { return {{"checked", false}, {"why", why}}; }

}  // namespace

void add_location_options(CLI::App* c, FitOptions& o) {
  CLI::Option* loc = c->add_option(
      "--location", o.location,
      "LAT,LON[,HEIGHT] where the recording was made (degrees, metres above WGS-84): the "
      "World Magnetic Model's declination goes into the result (true heading = magnetic + "
      "declination_deg) and its field strength and inclination gate the result");
  c->add_option("--date", o.date, "date of the recording for --location: YYYY-MM-DD or a "
                                  "decimal year (default: today; WMM2025: 2025.0 to 2030.0)")
      ->needs(loc);
  c->add_option("--input-unit", o.input_unit,
                "unit of the CSV's mx, my, mz for the --location field-strength check; none: "
                "not checked (raw counts)")
      ->check(CLI::IsMember({"uT", "nT", "G", "mG", "none"}))
      ->capture_default_str();
  c->add_option("--wmm-field-tolerance", o.wmm_field_tolerance_pct,
                "--location: the fitted field strength within this many percent of WMM's")
      ->check(CLI::Range(0.1f, 100.0f))
      ->capture_default_str();
  c->add_option("--wmm-dip-tolerance", o.wmm_dip_tolerance_deg,
                "--location: the accelerometer's dip within this many degrees of WMM's "
                "inclination")
      ->check(CLI::Range(0.01f, 90.0f))
      ->capture_default_str();
}

std::optional<LocationField> location_field(const FitOptions& o) {
  if (o.location.empty()) return std::nullopt;
  try {
    LocationField lf;
    lf.where = wmm::parse_location(o.location);
    lf.year = wmm::parse_date(o.date);
    lf.field = wmm::Model::wmm2025().at(lf.where, lf.year);
    return lf;
  } catch (const Error& e) {
    throw Error(Fault::usage, std::string("fit: --location: ") + e.what());
  }
}

nlohmann::json check_location(const LocationField& lf, const FitOptions& o,
                              const hostcal::FitReport& rep, const core::Dataset& data,
                              uint16_t mask) {
  const wmm::Field& f = lf.field;
  const bool full = mask == core::kAllGenes;
  std::string refused;
  nlohmann::json field_check, dip_check;
  const double per_unit = nt_per_unit(o.input_unit);
  if (!full) {
    field_check = not_checked("the reduced model's scale is not the field strength");
  } else if (per_unit == 0.0) {
    field_check = not_checked("--input-unit none");
  } else {
    // The field the sensor measures: the mean radius of the fitted ellipsoid, the normalisation
    // scale over det(I - K)^(1/3) (K lower-triangular, in normalised units). A calibration
    // cannot tell a gain error from the earth field's strength (the soft iron absorbs either),
    // so this is the earth field seen through the sensor's gain and the vehicle's soft iron:
    // wrong units, a wrong gain or a magnetised place show here.
    const double det = (1.0 - rep.genes[3]) * (1.0 - rep.genes[5]) * (1.0 - rep.genes[8]);
    const double fitted =
        static_cast<double>(rep.norm.scale) * rep.unit * per_unit / std::cbrt(det);
    const double off = 100.0 * (fitted / f.f_nt - 1.0);
    const bool ok = std::fabs(off) <= o.wmm_field_tolerance_pct;
    field_check = {{"checked", true}, {"measured_nt", fitted}, {"expected_nt", f.f_nt},
                   {"difference_pct", off}, {"tolerance_pct", o.wmm_field_tolerance_pct},
                   {"ok", ok}};
    if (!ok)
      refused = fmt::format("the measured field {:.0f} nT is {:+.1f}% from WMM's {:.0f} nT "
                            "(tolerance {:g}%)",
                            fitted, off, f.f_nt, o.wmm_field_tolerance_pct);
  }
  const std::optional<double> dip =
      hostcal::accelerometer_dip_deg(rep.genes, data, rep.norm, o.accel_tolerance);
  if (rep.extra.contains("vertical")) {
    dip_check = not_checked("the vertical axis was fitted to this inclination");
  } else if (!full) {
    dip_check = not_checked("the reduced model leaves the vertical axis uncalibrated");
  } else if (!dip) {
    dip_check = not_checked("no accelerometer reading within 1 g");
  } else {
    const double off = *dip - f.inclination_deg;
    const bool ok = std::fabs(off) <= o.wmm_dip_tolerance_deg;
    dip_check = {{"checked", true}, {"accelerometer_deg", *dip},
                 {"expected_deg", f.inclination_deg}, {"difference_deg", off},
                 {"tolerance_deg", o.wmm_dip_tolerance_deg}, {"ok", ok}};
    if (!ok)
      refused += (refused.empty() ? "" : "; ") +
                 fmt::format("the accelerometer's dip {:.2f}° is {:+.2f}° from WMM's inclination "
                             "{:.2f}° (tolerance {:g}°)",
                             *dip, off, f.inclination_deg, o.wmm_dip_tolerance_deg);
  }
  if (!refused.empty())
    throw Error(Fault::refused,
                fmt::format("{}: plausibility against {} at {}: {}", rep.method,
                            wmm::Model::wmm2025().name(), o.location, refused),
                // The nearest of the core's gates, for the messages only.
                core::gate_name(field_check.value("ok", true) ? core::Gate::dip_spread
                                                              : core::Gate::field_radius));
  return {{"model", wmm::Model::wmm2025().name()},
          {"latitude_deg", lf.where.lat_deg},
          {"longitude_deg", lf.where.lon_deg},
          {"height_m", lf.where.height_km * 1000.0},
          {"date", lf.year},
          {"declination_deg", f.declination_deg},
          {"true_heading", "magnetic heading + declination_deg"},
          {"inclination_deg", f.inclination_deg},
          {"field_nt", f.f_nt},
          {"north_nt", f.x_nt},
          {"east_nt", f.y_nt},
          {"down_nt", f.z_nt},
          {"field_check", field_check},
          {"dip_check", dip_check}};
}

uint16_t fit_vertical(const LocationField& lf, std::span<const hostcal::Vec3d> normalised,
                      std::span<const hostcal::Vec3d> gravity, hostcal::FitReport& rep,
                      uint16_t mask) {
  if (gravity.empty()) return mask;
  // The vertical axis from the dip alone first, then every gene together (est::fit_yaw_joint:
  // fitted apart, the horizontal genes are pulled by the vertical reading left uncorrected).
  const est::YawVerticalFit first =
      est::fit_yaw_vertical(normalised, gravity, rep.genes, lf.field.inclination_deg);
  if (first.error)
    throw Error(Fault::failed,
                rep.method + ": vertical axis from WMM's inclination: " + first.why());
  const est::YawVerticalFit v =
      est::fit_yaw_joint(normalised, gravity, first.genes, lf.field.inclination_deg);
  if (v.error)
    throw Error(Fault::failed, rep.method + ": the yaw and vertical genes together: " + v.why());
  rep.genes = v.genes;
  rep.extra["model"] = "yaw+vertical";
  rep.extra["fixed"] = nlohmann::json::array();
  rep.extra["vertical"] = {
      {"from", "the dip at " + wmm::Model::wmm2025().name() + "'s inclination"},
      {"fit", "joint: every gene on the magnitude and the dip (the dip's weight 9)"},
      {"inclination_deg", lf.field.inclination_deg},
      {"dip_rms_deg", v.dip_rms_deg},
      {"samples", v.samples},
      {"iterations", v.iterations},
      {"k22", "0: on level data the vertical scale and dx2 are one unknown"}};
  return core::kAllGenes;
}

}  // namespace ahrs::magcal
