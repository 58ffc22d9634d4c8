// The station's judgement of each step, from the daemon's replies (daemon/CONTROL.md): pure
// functions, so the rules a board passes or fails by are tested on their own. Each returns
// nullopt when the step passes, else the reason in plain words, for an operator.
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "ahrs/station/result.hpp"
#include "profile.hpp"

namespace ahrs::station {

using ojson = nlohmann::ordered_json;
using Problem = std::optional<std::string>;

// The name of a step as recorded (failed_step) and shown ("identify", ...).
const char* step_name(Step s);

// identify: the board's entry of `info` (firmware, sensor_model) against the profile, and the
// label scan when the profile requires one.
Problem identify_problem(const Profile& p, const ojson& info, const std::string& scan);

// Which step a calibrate error belongs to: a coverage gate or a collection timeout is the
// collection's (the board was not turned enough), another gate the limits', the rest the
// calibration's.
Step step_of_calibrate_error(const std::string& code, const std::string& message);

// verify: anything but IDENTICAL is a FAIL (and the calibration is never stored).
Problem verify_problem(const ojson& verify_result);

// limits: the profile's gates and limits on the calibrate reply's result (its "result" object:
// physical, coverage, gene_mask).
Problem limits_problem(const Profile& p, const ojson& cal_result);

// readback: after the reset the board applies a stored calibration, bit for bit the one it
// applied when it was stored (`calibration` before and after).
Problem readback_problem(const ojson& before, const ojson& after);

// swing: the swing's reply against the profile's RMS and max.
Problem swing_problem(const Profile& p, const ojson& swing_result);

// Copies the figures of a calibrate reply's result into r (hard and soft iron, field,
// residual, coverage).
void take_figures(StationResult& r, const ojson& cal_result);

}  // namespace ahrs::station
