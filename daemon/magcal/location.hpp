// magcal fit --location: the World Magnetic Model (daemon/wmm) at the recording's place and date
// gives the declination (true heading = magnetic heading + declination) and a plausibility gate:
// the fitted field strength against WMM's F and the dip seen by the accelerometer against WMM's
// inclination, each within a tolerance.
#pragma once
#include <cstdint>
#include <optional>
#include <span>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/normalise.hpp"
#include "ahrs/hostcal/result.hpp"
#include "ahrs/wmm/wmm.hpp"
#include "methods.hpp"

namespace ahrs::magcal {

// --location, --date, --input-unit, --wmm-field-tolerance, --wmm-dip-tolerance.
void add_location_options(CLI::App* c, FitOptions& o);

struct LocationField {
  wmm::Location where;
  double year = 0.0;
  wmm::Field field;
};

// WMM's field at --location and --date; nullopt without --location. Throws ahrs::Error (usage)
// naming the option (bad form, date outside the model's validity).
std::optional<LocationField> location_field(const FitOptions& o);

// The "location" object of the result: the model's field and declination, and the two checks
// (each with its figures, or "not checked" and why). Throws ahrs::Error (refused: exit 4, nothing
// written) when a check is outside its tolerance.
nlohmann::json check_location(const LocationField& lf, const FitOptions& o,
                              const hostcal::FitReport& rep, const core::Dataset& data,
                              uint16_t mask);

// A yaw-only fit with --location and the accelerometer: the vertical hard iron and the vertical
// axis's pick-up (dx2, k20, k21; k22 stays 0) from the dip at WMM's inclination
// (est::fit_yaw_vertical), written into rep (genes, "model": "yaw+vertical", "vertical"). Returns
// the genes now calibrated (mask plus those, and k22 as a deliberate 0), or mask unchanged when
// there is no gravity. Throws ahrs::Error (failed) when the vertical fit fails.
uint16_t fit_vertical(const LocationField& lf, std::span<const hostcal::Vec3d> normalised,
                      std::span<const hostcal::Vec3d> gravity, hostcal::FitReport& rep,
                      uint16_t mask);

}  // namespace ahrs::magcal
