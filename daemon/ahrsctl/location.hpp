// --location LAT,LON[,HEIGHT] and --date on calibrate, heading and swing: the World Magnetic
// Model (daemon/wmm) gives the declination for true heading without typing it, and a
// calibration result's field strength and dip are checked against the model's.
#pragma once
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "client.hpp"

namespace ahrs::ahrsctl {

struct LocationOptions {
  std::string location;  // empty: none
  std::string date;      // empty: today
  // calibrate: the measured field (the fitted ellipsoid's mean radius, which includes the soft
  // iron's gain) within this many percent of the model's strength.
  double field_tolerance_pct = 30.0;
  // calibrate: the accelerometer's dip through the correction within this many degrees of the
  // model's inclination (the vertical axis, which the field's magnitude alone cannot check).
  double dip_tolerance_deg = 3.0;
};

// Adds --location and --date (and with `gate`, --wmm-field-tolerance and --wmm-dip-tolerance)
// to a subcommand.
void add_location_options(CLI::App* c, LocationOptions& o, bool gate);

// The declination at --location and --date (degrees, east +); nullopt without --location.
// CtlError(kExitUsage) for a bad location or a date outside the model's validity.
std::optional<double> location_declination(const LocationOptions& o);

// With --location: checks a calibration's result against the model: its field strength (the
// normalisation scale in uT over det(I - K)^(1/3)) and its dip (physical.dip_deg, from the
// accelerometer; not checked for a reduced model or without an accelerometer, and said so).
// Prints one line each on stderr; CtlError(kExitFailed) naming every check outside its
// tolerance. Nothing without --location.
void check_calibration(const ojson& result, const LocationOptions& o);

}  // namespace ahrs::ahrsctl
