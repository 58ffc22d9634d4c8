#include "ahrs/wmm/wmm.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace ahrs::wmm {
namespace detail {
extern const char kWmm2025Cof[];
}

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRad = kPi / 180.0;
// WGS-84 ellipsoid and the model's geomagnetic reference radius (technical report).
constexpr double kSemiMajorKm = 6378.137;
constexpr double kFlattening = 1.0 / 298.257223563;
constexpr double kEcc2 = kFlattening * (2.0 - kFlattening);
constexpr double kRefRadiusKm = 6371.2;
constexpr double kMinHeightKm = -1.0;
constexpr double kMaxHeightKm = 850.0;
constexpr double kPoleMarginDeg = 1e-5;

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.8g", v);
  return b;
}

// Geocentric spherical position of a geodetic one: radius (km), latitude φ' (rad).
struct Geocentric {
  double r_km, lat_rad;
};

Geocentric geocentric(const Location& w) {
  const double phi = w.lat_deg * kRad;
  const double s = std::sin(phi), c = std::cos(phi);
  const double rc = kSemiMajorKm / std::sqrt(1.0 - kEcc2 * s * s);  // prime vertical radius
  const double p = (rc + w.height_km) * c;
  const double z = (rc * (1.0 - kEcc2) + w.height_km) * s;
  const double r = std::hypot(p, z);
  return {r, std::asin(z / r)};
}

// Schmidt semi-normalised associated Legendre functions P(n, m) of μ = sin φ' and their
// derivatives with respect to the colatitude θ, by the standard three-term recursions; the
// derivative recursion has no 1/sin θ, so it stays exact near the poles.
struct Legendre {
  std::array<double, kTerms> p{}, dp{};
};

Legendre legendre(double mu, double s) {
  Legendre L;
  auto at = [](int n, int m) { return n * (n + 1) / 2 + m; };
  L.p[0] = 1.0;
  L.dp[0] = 0.0;
  for (int n = 1; n <= kDegree; ++n) {
    // The sectoral term from the previous one: P(1,1) = sin θ, then ×sqrt((2n-1)/2n)·sin θ.
    const double k = n == 1 ? 1.0 : std::sqrt((2.0 * n - 1.0) / (2.0 * n));
    const int nn = at(n, n), pp = at(n - 1, n - 1);
    L.p[nn] = k * s * L.p[pp];
    L.dp[nn] = k * (mu * L.p[pp] + s * L.dp[pp]);
    for (int m = 0; m < n; ++m) {
      const double d = std::sqrt(double(n * n - m * m));
      const double c = n - 2 >= m ? std::sqrt(double((n - 1) * (n - 1) - m * m)) : 0.0;
      const int i1 = at(n - 1, m);
      const double p2 = n - 2 >= m ? L.p[at(n - 2, m)] : 0.0;
      const double dp2 = n - 2 >= m ? L.dp[at(n - 2, m)] : 0.0;
      L.p[at(n, m)] = ((2.0 * n - 1.0) * mu * L.p[i1] - c * p2) / d;
      L.dp[at(n, m)] = ((2.0 * n - 1.0) * (mu * L.dp[i1] - s * L.p[i1]) - c * dp2) / d;
    }
  }
  return L;
}

void check(const Location& w, double year, const Model& m) {
  if (!std::isfinite(year) || year < m.valid_from() || year > m.valid_to())
    throw Error(Fault::input, "date " + num(year) + " is outside " + m.name() + "'s validity " +
                                  num(m.valid_from()) + " to " + num(m.valid_to()) +
                                  " (decimal years)");
  if (!std::isfinite(w.lat_deg) || std::fabs(w.lat_deg) > 90.0)
    throw Error(Fault::input, "latitude " + num(w.lat_deg) + " is not in [-90, 90] degrees");
  if (std::fabs(w.lat_deg) > 90.0 - kPoleMarginDeg)
    throw Error(Fault::input,
                "latitude " + num(w.lat_deg) +
                    ": at a geographic pole north, and so the declination, is undefined");
  if (!std::isfinite(w.lon_deg) || std::fabs(w.lon_deg) > 360.0)
    throw Error(Fault::input, "longitude " + num(w.lon_deg) + " is not in [-360, 360] degrees");
  if (!std::isfinite(w.height_km) || w.height_km < kMinHeightKm || w.height_km > kMaxHeightKm)
    throw Error(Fault::input, "height " + num(w.height_km * 1000.0) + " m is outside " + m.name() +
                                  "'s range -1 km to 850 km above the WGS-84 ellipsoid");
}

}  // namespace

Field Model::at(const Location& w, double year) const {
  check(w, year, *this);
  const Geocentric gc = geocentric(w);
  const double mu = std::sin(gc.lat_rad), s = std::cos(gc.lat_rad);  // cos θ, sin θ
  const Legendre L = legendre(mu, s);
  const double lon = w.lon_deg * kRad, dt = year - epoch_;
  const double ratio = kRefRadiusKm / gc.r_km;
  double xp = 0.0, yp = 0.0, zp = 0.0;  // geocentric north, east, down
  double rn = ratio * ratio;            // (a/r)^(n+2), from n = 1
  for (int n = 1; n <= kDegree; ++n) {
    rn *= ratio;
    double sx = 0.0, sy = 0.0, sz = 0.0;
    for (int m = 0; m <= n; ++m) {
      const int i = index(n, m);
      const double g = g_[i] + dt * gdot_[i], h = h_[i] + dt * hdot_[i];
      const double cm = std::cos(m * lon), sm = std::sin(m * lon);
      const double a = g * cm + h * sm;
      sx += a * L.dp[i];  // -∂/∂φ' = ∂/∂θ
      sy += m * (g * sm - h * cm) * L.p[i];
      sz += a * L.p[i];
    }
    xp += rn * sx;
    yp += rn * sy;
    zp -= (n + 1) * rn * sz;
  }
  yp /= s;  // s > 0: check() keeps the position off the poles
  // Back to the geodetic frame: a rotation about east by the latitude difference φ' - φ.
  const double psi = gc.lat_rad - w.lat_deg * kRad;
  Field f;
  f.x_nt = xp * std::cos(psi) - zp * std::sin(psi);
  f.y_nt = yp;
  f.z_nt = xp * std::sin(psi) + zp * std::cos(psi);
  f.h_nt = std::hypot(f.x_nt, f.y_nt);
  f.f_nt = std::hypot(f.h_nt, f.z_nt);
  f.inclination_deg = std::atan2(f.z_nt, f.h_nt) / kRad;
  f.declination_deg = std::atan2(f.y_nt, f.x_nt) / kRad;
  return f;
}

Model Model::parse(std::string_view text, const std::string& source) {
  std::istringstream in{std::string(text)};
  std::string line;
  int lineno = 0;
  auto bad = [&](const std::string& why) -> Error {
    return Error(Fault::input, source + ":" + std::to_string(lineno) + ": " + why);
  };
  Model model;
  ++lineno;
  if (!std::getline(in, line)) throw bad("empty, expected the header 'epoch name date'");
  {
    std::istringstream h(line);
    if (!(h >> model.epoch_ >> model.name_) || !std::isfinite(model.epoch_))
      throw bad("header: expected 'epoch name date'");
  }
  std::array<bool, kTerms> seen{};
  int rows = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (line.rfind("9999", line.find_first_not_of(' ')) == line.find_first_not_of(' ')) break;
    std::istringstream r(line);
    int n = 0, m = 0;
    double g, h, gd, hd;
    if (!(r >> n >> m >> g >> h >> gd >> hd)) throw bad("expected 'n m g h gdot hdot'");
    if (n < 1 || n > kDegree || m < 0 || m > n) throw bad("degree or order out of range");
    const int i = index(n, m);
    if (seen[i]) throw bad("coefficient (" + std::to_string(n) + ", " + std::to_string(m) +
                           ") given twice");
    seen[i] = true;
    model.g_[i] = g;
    model.h_[i] = h;
    model.gdot_[i] = gd;
    model.hdot_[i] = hd;
    ++rows;
  }
  if (rows != kTerms - 1)
    throw Error(Fault::input, source + ": " + std::to_string(rows) +
                                  " coefficient rows, expected " + std::to_string(kTerms - 1) +
                                  " (degrees 1 to 12)");
  return model;
}

const Model& Model::wmm2025() {
  static const Model m = parse(detail::kWmm2025Cof, "WMM.COF");
  return m;
}

}  // namespace ahrs::wmm
