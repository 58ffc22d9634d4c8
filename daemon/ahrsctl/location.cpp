#include "location.hpp"

#include <cmath>
#include <cstdio>

#include "ahrs/wmm/wmm.hpp"

namespace ahrs::ahrsctl {
namespace {

wmm::Field field_at(const LocationOptions& o) {
  try {
    return wmm::Model::wmm2025().at(wmm::parse_location(o.location), wmm::parse_date(o.date));
  } catch (const Error& e) {
    throw Error(Fault::usage, std::string("--location: ") + e.what());
  }
}

}  // namespace

void add_location_options(CLI::App* c, LocationOptions& o, bool gate) {
  CLI::Option* loc = c->add_option(
      "--location", o.location,
      "LAT,LON[,HEIGHT]: the World Magnetic Model's declination there (degrees, metres above "
      "WGS-84)" + std::string(gate ? "; checks the result's field strength and dip against the "
                                     "model's; with --genes yaw (or auto) on the device, the "
                                     "vertical axis from the dip at its inclination"
                                   : " for true heading"));
  c->add_option("--date", o.date, "date for --location: YYYY-MM-DD or a decimal year (default "
                                  "today)")
      ->needs(loc);
  if (!gate) return;
  c->add_option("--wmm-field-tolerance", o.field_tolerance_pct,
                "--location: the measured field within this many percent of the model's")
      ->check(CLI::Range(0.1, 100.0))
      ->capture_default_str()
      ->needs(loc);
  c->add_option("--wmm-dip-tolerance", o.dip_tolerance_deg,
                "--location: the accelerometer's dip within this many degrees of the model's "
                "inclination")
      ->check(CLI::Range(0.01, 90.0))
      ->capture_default_str()
      ->needs(loc);
}

std::optional<double> location_declination(const LocationOptions& o) {
  if (o.location.empty()) return std::nullopt;
  return field_at(o).declination_deg;
}

void add_place_params(const LocationOptions& o, ojson& p) {
  if (o.location.empty()) return;
  p["location"] = o.location;
  if (!o.date.empty()) p["date"] = o.date;
  p["wmm_field_tolerance"] = o.field_tolerance_pct;
  p["wmm_dip_tolerance"] = o.dip_tolerance_deg;
}

void print_place_checks(const ojson& result) {
  const ojson res = result.value("result", ojson::object());
  if (!res.contains("location")) return;
  const ojson& l = res["location"];
  const ojson f = l.value("field", ojson::object()), d = l.value("dip", ojson::object());
  if (f.value("checked", false))
    std::fprintf(stderr, "location: measured field %.2f uT, %s's %.2f uT there (%+.1f %%, "
                         "tolerance %g %%): %s\n",
                 f.value("measured_ut", 0.0), l.value("model", "?").c_str(), f.value("expected_ut", 0.0),
                 f.value("difference_pct", 0.0), f.value("tolerance_pct", 0.0),
                 f.value("ok", false) ? "plausible" : "NOT plausible");
  else
    std::fprintf(stderr, "location: field strength not checked: %s\n", f.value("why", "?").c_str());
  if (d.value("checked", false))
    std::fprintf(stderr, "location: accelerometer dip %.2f deg, the model's inclination %.2f deg "
                         "(%+.2f deg, tolerance %g deg): %s\n",
                 d.value("accelerometer_deg", 0.0), d.value("expected_deg", 0.0),
                 d.value("difference_deg", 0.0), d.value("tolerance_deg", 0.0),
                 d.value("ok", false) ? "plausible" : "NOT plausible");
  else
    std::fprintf(stderr, "location: dip not checked: %s\n", d.value("why", "?").c_str());
  std::fprintf(stderr, "location: declination %+.2f deg\n", l.value("declination_deg", 0.0));
}

}  // namespace ahrs::ahrsctl
