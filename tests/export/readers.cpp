#include "readers.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace export_test {
namespace {

double at(const std::map<std::string, double>& p, const std::string& name) {
  const auto it = p.find(name);
  if (it == p.end()) throw std::runtime_error("parameter " + name + " missing");
  return it->second;
}

Mat3d symmetric(double xx, double yy, double zz, double xy, double xz, double yz) {
  return {{{xx, xy, xz}, {xy, yy, yz}, {xz, yz, zz}}};
}

Vec3d mul(const Mat3d& m, const Vec3d& v) {
  Vec3d r{};
  for (int i = 0; i < 3; ++i) r[i] = m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2];
  return r;
}

}  // namespace

std::map<std::string, double> read_parm(const std::string& text) {
  std::map<std::string, double> p;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto comma = line.find(',');
    if (comma == std::string::npos) throw std::runtime_error("not NAME,VALUE: " + line);
    p[line.substr(0, comma)] = std::stod(line.substr(comma + 1));
  }
  return p;
}

std::map<std::string, double> read_qgc(const std::string& text) {
  std::map<std::string, double> p;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream f(line);
    int vehicle = 0, component = 0, type = 0;
    std::string name;
    double value = 0;
    if (!(f >> vehicle >> component >> name >> value >> type) || type != 9)
      throw std::runtime_error("not a QGroundControl REAL32 parameter line: " + line);
    p[name] = value;
  }
  return p;
}

std::vector<double> read_c_floats(const std::string& text) {
  std::vector<double> out;
  const std::regex literal(R"([-+]?[0-9]+\.[0-9]*(?:e[-+]?[0-9]+)?f)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), literal);
       it != std::sregex_iterator(); ++it)
    out.push_back(std::stod(it->str()));
  return out;
}

double printed_rotation_deg(const std::string& text) {
  std::smatch m;
  if (std::regex_search(text, m, std::regex(R"(drops a rotation of ([0-9.]+) deg)")))
    return std::stod(m[1].str());
  if (text.find("exact here (no rotation dropped)") != std::string::npos) return 0.0;
  return -1.0;
}

Vec3d apply_ardupilot(const std::map<std::string, double>& p, const Vec3d& raw_gauss) {
  const Mat3d m = symmetric(at(p, "COMPASS_DIA_X"), at(p, "COMPASS_DIA_Y"), at(p, "COMPASS_DIA_Z"),
                            at(p, "COMPASS_ODI_X"), at(p, "COMPASS_ODI_Y"), at(p, "COMPASS_ODI_Z"));
  const double scale = at(p, "COMPASS_SCALE");
  const Vec3d v{scale * (raw_gauss[0] * 1000.0 + at(p, "COMPASS_OFS_X")),
                scale * (raw_gauss[1] * 1000.0 + at(p, "COMPASS_OFS_Y")),
                scale * (raw_gauss[2] * 1000.0 + at(p, "COMPASS_OFS_Z"))};
  Vec3d r = mul(m, v);
  for (double& x : r) x /= 1000.0;
  return r;
}

Vec3d apply_px4(const std::map<std::string, double>& p, const Vec3d& raw_gauss) {
  const Mat3d s = symmetric(at(p, "CAL_MAG0_XSCALE"), at(p, "CAL_MAG0_YSCALE"),
                            at(p, "CAL_MAG0_ZSCALE"), at(p, "CAL_MAG0_XODIAG"),
                            at(p, "CAL_MAG0_YODIAG"), at(p, "CAL_MAG0_ZODIAG"));
  return mul(s, {raw_gauss[0] - at(p, "CAL_MAG0_XOFF"), raw_gauss[1] - at(p, "CAL_MAG0_YOFF"),
                 raw_gauss[2] - at(p, "CAL_MAG0_ZOFF")});
}

Vec3d apply_c(const std::vector<double>& f, const Vec3d& raw) {
  if (f.size() != 12) throw std::runtime_error("the header has " + std::to_string(f.size()) +
                                               " float constants, not 12");
  const Mat3d m{{{f[3], f[4], f[5]}, {f[6], f[7], f[8]}, {f[9], f[10], f[11]}}};
  return mul(m, {raw[0] - f[0], raw[1] - f[1], raw[2] - f[2]});
}

Mat3d best_rotation(const std::vector<Vec3d>& a, const std::vector<Vec3d>& b) {
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i)
    h += Eigen::Vector3d(b[i][0], b[i][1], b[i][2]) *
         Eigen::Vector3d(a[i][0], a[i][1], a[i][2]).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d r = svd.matrixU() * d * svd.matrixV().transpose();
  Mat3d out{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out[i][j] = r(i, j);
  return out;
}

double rotation_angle_deg(const Mat3d& r) {
  const double c = std::clamp((r[0][0] + r[1][1] + r[2][2] - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * 180.0 / std::numbers::pi;
}

}  // namespace export_test
