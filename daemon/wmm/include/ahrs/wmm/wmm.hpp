// The World Magnetic Model (WMM2025, NOAA NCEI and BGS, public domain): the Earth's main field
// at a place and date, for the declination that turns a magnetic heading into a true one and
// for the field strength and inclination a calibration should find there.
//
// Implemented from the equations of the model's technical report: the geodetic position is
// converted to geocentric spherical coordinates on the WGS-84 ellipsoid, the Gauss coefficients
// are carried from the epoch to the date with their secular variation, the field is the gradient
// of the spherical-harmonic potential to degree 12 with Schmidt semi-normalised associated
// Legendre functions, and it is rotated back to the geodetic north, east and down.
// The coefficients (data/WMM.COF) are compiled in; Model::parse reads another .COF text.
#pragma once
#include <array>
#include <string>
#include <string_view>

#include "ahrs/error.hpp"

namespace ahrs::wmm {

// Bad input (a date outside the model's validity, a position it does not cover, a malformed
// coefficient file or option) throws ahrs::Error with Fault::input: one sentence naming what
// and why.

// A geodetic position on WGS-84: latitude north +, longitude east + (degrees), height above the
// ellipsoid in km.
struct Location {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double height_km = 0.0;
};

// The field in the geodetic frame: X north, Y east, Z down, H horizontal, F total (nT);
// inclination positive down, declination positive east of true north (degrees).
struct Field {
  double x_nt = 0.0, y_nt = 0.0, z_nt = 0.0;
  double h_nt = 0.0, f_nt = 0.0;
  double inclination_deg = 0.0, declination_deg = 0.0;
};

constexpr int kDegree = 12;
constexpr int kTerms = (kDegree + 1) * (kDegree + 2) / 2;  // (n, m) with 0 <= m <= n <= 12

class Model {
 public:
  // WMM2025 as compiled in from data/WMM.COF.
  static const Model& wmm2025();
  // A .COF text (header "epoch name date", rows "n m g h gdot hdot" for n = 1..12, closing
  // lines of 9s). Throws Error naming source and line.
  static Model parse(std::string_view text, const std::string& source);

  // The field at a place and decimal-year date. Throws Error when the date is outside
  // [valid_from, valid_to], the height outside the model's -1..850 km, the latitude not in
  // [-90, 90] (or within 1e-5° of a pole, where north is undefined) or the longitude not in
  // [-360, 360].
  Field at(const Location& where, double decimal_year) const;

  const std::string& name() const { return name_; }
  double epoch() const { return epoch_; }
  double valid_from() const { return epoch_; }
  double valid_to() const { return epoch_ + 5.0; }

 private:
  Model() = default;
  static int index(int n, int m) { return n * (n + 1) / 2 + m; }
  std::string name_;
  double epoch_ = 0.0;
  std::array<double, kTerms> g_{}, h_{}, gdot_{}, hdot_{};
};

// Command-line helpers shared by magcal, ahrsctl and ahrs-emu.
// "LAT,LON[,HEIGHT]": degrees, and metres above the WGS-84 ellipsoid (default 0). Throws Error.
Location parse_location(const std::string& text);
// "YYYY-MM-DD" or a decimal year ("2027.5"); empty or "today": the current UTC date. Throws
// Error (the validity is checked by Model::at, which names the model's range).
double parse_date(const std::string& text);
// The decimal year of a calendar date: year + (day of year - 1) / days in that year.
double decimal_year(int year, int month, int day);

}  // namespace ahrs::wmm
