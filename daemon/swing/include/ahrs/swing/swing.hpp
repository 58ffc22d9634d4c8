// The compass swing (paper, section 7 and Table 4): the board's heading compared with a reference
// compass at a set of headings. Conventions (protocol/PROTOCOL.md): headings in degrees [0, 360),
// error = reference - AHRS wrapped to (-180, 180], deviation model
//   δ(h) = A + B·sin h + C·cos h + D·sin 2h + E·cos 2h,   h the reference magnetic heading,
// the classical compass deviation coefficients: A the index (mounting) error, B and C the
// hard-iron (semicircular) terms, D and E the soft-iron (quadrantal) terms.
#pragma once
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "ahrs/error.hpp"

namespace ahrs::swing {

// Wraps an angle in degrees to [0, 360).
double wrap360(double deg);
// Wraps an angle in degrees to (-180, 180].
double wrap180(double deg);
// reference - ahrs, wrapped to (-180, 180].
double heading_error(double reference_deg, double ahrs_deg);

// Mean of angles on the circle (so 359° and 1° average to 0°, not 180°), in [0, 360), and the
// circular spread (degrees, the angular standard deviation sqrt(-2 ln R)). Throws
// ahrs::Error (input) for an empty set or angles whose mean direction is undefined (R ~ 0).
struct CircularStats {
  double mean_deg;
  double spread_deg;
};
CircularStats circular_mean(std::span<const double> angles_deg);

struct Coefficients {
  double A, B, C, D, E;  // degrees
};

// Least-squares fit of the deviation model to (reference heading, error) pairs. Exact for eight
// equally spaced headings. Throws ahrs::Error (input), with the reason, for fewer than five
// headings or headings too poorly spread to determine the five coefficients.
Coefficients fit_deviation(std::span<const double> reference_deg, std::span<const double> error_deg);

// δ(h) from the coefficients.
double deviation(const Coefficients& c, double heading_deg);

struct Row {
  double reference_deg;
  double heading_deg;  // AHRS, circular mean of the readings
  double error_deg;    // reference - AHRS, wrapped
  double spread_deg;   // circular spread of the readings averaged
  std::string label;
};

// Headings averaged per entry unless the request says otherwise: 1000, 10 s at 100 Hz. One
// heading reading of the emulator's rouv board scatters by about 2.3° (its magnetometer noise
// across a horizontal field of 17 µT), so the mean of 100 still scatters by 0.23°, more than
// the 0.2° RMS a swing is to show; the mean of 1000 scatters by 0.07° (bench/README, compass
// swing).
inline constexpr unsigned kDefaultAverage = 1000;

struct Limits {
  double rms = 1.0;  // degrees
  double max = 3.0;  // degrees, on |error|
};

// Parses "rms=1,max=3" (either key may be left out). Throws ahrs::Error (input) naming the bad
// field.
Limits parse_limits(const std::string& text);

struct Summary {
  double rms, max_abs, mean;
  Coefficients coefficients;
  bool pass;
};

Summary summarise(std::span<const Row> rows, const Limits& limits);

struct Reference {
  double heading_deg;
  std::string label;
};

// The paper's eight headings (Table 4): 350, 35, 80, 125, 170, 215, 260, 305.
std::vector<Reference> default_reference();

// Reads a reference table: CSV with a header naming `reference_deg` and optionally `label`.
// Errors (ahrs::Error, input) name the file, the line and the problem.
std::vector<Reference> read_reference(const std::string& path);

}  // namespace ahrs::swing
