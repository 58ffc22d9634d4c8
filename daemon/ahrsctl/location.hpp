// --location LAT,LON[,HEIGHT] and --date on calibrate, heading and swing: the World Magnetic
// Model (daemon/wmm) gives the declination for true heading without typing it, and the daemon
// checks a calibration's field strength and dip against the model's.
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
// ahrs::Error (usage) for a bad location or a date outside the model's validity.
std::optional<double> location_declination(const LocationOptions& o);

// calibrate --location: the daemon checks the result against the model (location, date,
// wmm_field_tolerance, wmm_dip_tolerance in the request) and refuses an implausible one
// (gate_refused; the run cannot be stored). Adds those parameters to p; nothing without
// --location.
void add_place_params(const LocationOptions& o, ojson& p);

// The daemon's checks of a calibration at the place (the result's "location"), one line each on
// stderr; nothing when the result has none.
void print_place_checks(const ojson& result);

}  // namespace ahrs::ahrsctl
