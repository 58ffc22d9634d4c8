#include "ahrs/swing/swing.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <sstream>

namespace ahrs::swing {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kRad = kPi / 180.0;

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  const auto e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}
}  // namespace

double wrap360(double deg) {
  double r = std::fmod(deg, 360.0);
  if (r < 0) r += 360.0;
  return r >= 360.0 ? 0.0 : r;
}

double wrap180(double deg) {
  double r = std::fmod(deg, 360.0);
  if (r <= -180.0) r += 360.0;
  if (r > 180.0) r -= 360.0;
  return r;
}

double heading_error(double reference_deg, double ahrs_deg) {
  return wrap180(reference_deg - ahrs_deg);
}

CircularStats circular_mean(std::span<const double> angles_deg) {
  if (angles_deg.empty()) throw Error(Fault::input, "no headings to average");
  double s = 0, c = 0;
  for (double a : angles_deg) {
    s += std::sin(a * kRad);
    c += std::cos(a * kRad);
  }
  const double n = static_cast<double>(angles_deg.size());
  const double r = std::hypot(s, c) / n;
  if (r < 1e-6) throw Error(Fault::input, "headings spread round the whole circle: no mean");
  const double spread = std::sqrt(std::max(0.0, -2.0 * std::log(std::min(1.0, r)))) / kRad;
  return {wrap360(std::atan2(s, c) / kRad), spread};
}

Coefficients fit_deviation(std::span<const double> reference_deg,
                           std::span<const double> error_deg) {
  if (reference_deg.size() != error_deg.size())
    throw Error(Fault::input, "reference and error lists differ in length");
  const auto n = static_cast<Eigen::Index>(reference_deg.size());
  if (n < 5)
    throw Error(Fault::input,
                "the deviation fit needs at least five headings, got " + std::to_string(n));
  Eigen::MatrixXd m(n, 5);
  Eigen::VectorXd y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double h = reference_deg[static_cast<size_t>(i)] * kRad;
    m.row(i) << 1.0, std::sin(h), std::cos(h), std::sin(2 * h), std::cos(2 * h);
    y(i) = error_deg[static_cast<size_t>(i)];
  }
  // Well spread means the five columns are far from dependent: judge by the condition number
  // (eight equally spaced headings give sqrt(2); a cluster of headings gives a huge one).
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(m, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& sv = svd.singularValues();
  if (!(sv(4) > 0) || sv(0) / sv(4) > 10.0)
    throw Error(
        Fault::input,
        "the reference headings are too poorly spread round the circle to determine the five "
        "deviation coefficients (use at least five headings spread over 360 degrees)");
  const Eigen::VectorXd x = svd.solve(y);
  return {x(0), x(1), x(2), x(3), x(4)};
}

double deviation(const Coefficients& c, double heading_deg) {
  const double h = heading_deg * kRad;
  return c.A + c.B * std::sin(h) + c.C * std::cos(h) + c.D * std::sin(2 * h) +
         c.E * std::cos(2 * h);
}

Limits parse_limits(const std::string& text) {
  Limits out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    item = trim(item);
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      throw Error(Fault::input, "--limits: '" + item + "' is not key=value (rms=1,max=3)");
    const std::string key = trim(item.substr(0, eq));
    const std::string value = trim(item.substr(eq + 1));
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !(v > 0) || !std::isfinite(v))
      throw Error(Fault::input,
                  "--limits: " + key + " needs a positive number, got '" + value + "'");
    if (key == "rms")
      out.rms = v;
    else if (key == "max")
      out.max = v;
    else
      throw Error(Fault::input, "--limits: unknown key '" + key + "' (rms, max)");
  }
  return out;
}

Summary summarise(std::span<const Row> rows, const Limits& limits) {
  if (rows.empty()) throw Error(Fault::input, "no swing rows");
  double sum = 0, sum2 = 0, worst = 0;
  std::vector<double> ref, err;
  for (const Row& r : rows) {
    sum += r.error_deg;
    sum2 += r.error_deg * r.error_deg;
    worst = std::max(worst, std::abs(r.error_deg));
    ref.push_back(r.reference_deg);
    err.push_back(r.error_deg);
  }
  const double n = static_cast<double>(rows.size());
  Summary s{};
  s.rms = std::sqrt(sum2 / n);
  s.max_abs = worst;
  s.mean = sum / n;
  s.coefficients = fit_deviation(ref, err);
  s.pass = s.rms <= limits.rms && s.max_abs <= limits.max;
  return s;
}

std::vector<Reference> default_reference() {
  std::vector<Reference> out;
  for (double h : {350.0, 35.0, 80.0, 125.0, 170.0, 215.0, 260.0, 305.0})
    out.push_back({h, ""});
  return out;
}

std::vector<Reference> read_reference(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(Fault::input, path + ": cannot open the reference table");
  std::string line;
  int lineno = 0;
  int col_ref = -1, col_label = -1;
  std::vector<Reference> out;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const auto cells = split_csv(t);
    if (col_ref < 0) {
      for (size_t i = 0; i < cells.size(); ++i) {
        if (cells[i] == "reference_deg") col_ref = static_cast<int>(i);
        if (cells[i] == "label") col_label = static_cast<int>(i);
      }
      if (col_ref < 0)
        throw Error(Fault::input,
                    path + ":" + std::to_string(lineno) + ": header has no reference_deg column");
      continue;
    }
    if (static_cast<int>(cells.size()) <= col_ref)
      throw Error(Fault::input, path + ":" + std::to_string(lineno) + ": missing reference_deg");
    const std::string& v = cells[static_cast<size_t>(col_ref)];
    char* end = nullptr;
    const double h = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !std::isfinite(h) || h < 0 || h >= 360)
      throw Error(Fault::input, path + ":" + std::to_string(lineno) + ": reference_deg '" + v +
                                    "' is not a heading in [0, 360)");
    std::string label;
    if (col_label >= 0 && static_cast<int>(cells.size()) > col_label)
      label = cells[static_cast<size_t>(col_label)];
    out.push_back({h, label});
  }
  if (col_ref < 0) throw Error(Fault::input, path + ": empty reference table (no header)");
  if (out.empty()) throw Error(Fault::input, path + ": the reference table has no headings");
  return out;
}

}  // namespace ahrs::swing
