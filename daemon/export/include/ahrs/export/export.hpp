// The calibration exported for autopilots and plain firmware.
//
// The project's correction is  c = D - K·D - bias = A·D - bias  with A = I - K lower-triangular
// and |c| ≈ 1 (hostcal/correction.hpp). ArduPilot and PX4 instead subtract a hard-iron offset
// first and then apply a SYMMETRIC soft-iron matrix:
//   ArduPilot (AP_Compass_Backend::correct_field):  field = M·(COMPASS_SCALE·(raw + OFS)),
//             raw and OFS in milligauss, note the + (OFS is minus the offset);
//   PX4 (sensor_calibration/Magnetometer.hpp Correct): field = S·(raw - OFF), in gauss.
// Both fill M from the diagonal (DIA / XSCALE..) and the off-diagonals in the order xy, xz, yz
// (ArduPilot's ODI_X/Y/Z, PX4's XODIAG/YODIAG/ZODIAG).
//
// The offset form is exact: A·D - bias = A·(D - o) with o = A⁻¹·bias. The matrix is not: a
// lower-triangular A is symmetric only when diagonal. The polar decomposition W = R·S (R a
// rotation, S symmetric positive-definite) gives the symmetric S nearest to W; applying S
// instead of W rotates every corrected vector by Rᵀ, a fixed rotation of the sensor frame that
// the symmetric form cannot express, reported in degrees so the user knows what it costs.
//
// Scale: the exported matrix W = A/det(A)^(1/3) has determinant 1, so the autopilot's corrected
// field has the magnitude of the sensor's mean radius in physical units (diagonal near 1,
// what ArduPilot's and PX4's own calibrators produce), not the project's unit sphere.
#pragma once
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "ahrs/error.hpp"

#include "ahrs/hostcal/types.hpp"

namespace ahrs::exportcal {

using hostcal::Mat3d;
using hostcal::Vec3d;

enum class Format { json, ardupilot, px4, c };

// "json", "ardupilot", "px4", "c"; nullopt for any other name.
std::optional<Format> parse_format(std::string_view name);
const char* format_name(Format f);
// "json, ardupilot, px4, c", for help texts and errors.
const char* format_names();

// A calibration in the project's convention and what the export needs besides it.
struct Calibration {
  Mat3d K{};                    // lower-triangular, input units of D
  Vec3d bias{};                 // input units of D
  double gauss_per_unit = 0.0;  // physical size of D's unit; 0: unknown (only json and c)
  std::string unit_name;        // "uT", "gauss", ... for comments
  std::string source;           // one line saying where it came from, for comments
};

// The offset-first symmetric form, in gauss:  s = S·(D_gauss - offset).
// Relation to the original:  s = scale · Rᵀ · c,  c = D - K·D - bias.
struct SymmetricForm {
  Mat3d S{};               // symmetric positive-definite, det 1
  Vec3d offset_gauss{};    // the hard-iron offset o = A⁻¹·bias, in gauss
  Vec3d offset_units{};    // the same in D's units
  Mat3d R{};               // the rotation the symmetric form drops (W = R·S)
  double rotation_deg = 0; // its angle
  Vec3d axis{};            // its unit axis (zero when the angle is 0)
  double scale = 0;        // gauss per unit of c (or D's units per unit when gauss is unknown)
};

// Throws ahrs::Error (input) when I - K is singular or flips the frame (det <= 0).
SymmetricForm symmetric_form(const Calibration& cal);

// The text of the file in that format (not json: that is the caller's own result JSON).
// ardupilot and px4 throw ahrs::Error (input) when cal.gauss_per_unit is not > 0.
std::string render(Format f, const Calibration& cal);

// One line for standard error: the rotation the symmetric forms drop, in degrees.
std::string rotation_note(const SymmetricForm& s);

// K and bias from a result object ({"K": [[3],[3],[3]], "bias": [3]}, as magcal fit prints and
// ahrsd's input_units). Throws ahrs::Error (input) naming what is missing; null entries (the
// reduced yaw-only model leaves the vertical axis uncalibrated) are refused, since an autopilot
// would take them for calibrated values.
Calibration calibration_from_json(const nlohmann::json& j);

// Physical size of a unit name as the CLIs take it: uT, nT, gauss (G), mgauss (mG); nullopt else.
std::optional<double> gauss_per_unit(std::string_view unit);

}  // namespace ahrs::exportcal
