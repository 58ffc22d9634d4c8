// A calibration against the World Magnetic Model at the place the client names (calibrate's
// `location`, `date`, `wmm_field_tolerance`, `wmm_dip_tolerance`): the field the sensor measures
// against the model's strength, and the dip the accelerometer sees through the calibration
// against the model's inclination. The magnitude residual cannot show a wrong vertical axis;
// the dip does. A run that fails either ends "implausible" and cannot be stored.
#pragma once
#include <optional>
#include <string>

#include "ahrs/wmm/wmm.hpp"
#include "commands.hpp"

namespace ahrs::ahrsd {

struct PlaceCheck {
  std::string location;  // as the client wrote it
  double year = 0.0;
  wmm::Field field{};
  double field_tolerance_pct = 30.0;
  double dip_tolerance_deg = 3.0;
};

// The place as settings.json records it at the run's start (store reads it back: a run asked to
// be checked is storable only once found plausible).
ojson place_json(const PlaceCheck& p);

// The request's place and tolerances; nullopt without `location`. bad_parameter naming the
// parameter at fault (a bad place, a date outside the model's validity, a tolerance out of range).
std::optional<PlaceCheck> place_check_of(CommandContext& ctx);

struct Plausibility {
  ojson record;         // result.json's "location": model, place, declination, field, dip
  std::string refusal;  // every check outside its tolerance, in one sentence; empty: plausible
};

// result: result.json as result_json writes it (physical.measured_field_ut, physical.dip_deg,
// gene_mask). A reduced model is not checked (its scale is not the field's, its vertical axis
// not calibrated), nor a dip the run has none of; the record says why.
Plausibility check_plausibility(const PlaceCheck& place, const ojson& result);

}  // namespace ahrs::ahrsd
