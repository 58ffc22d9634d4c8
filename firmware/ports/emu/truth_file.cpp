#include "truth_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace ahrs::emu {
namespace {

using nlohmann::ordered_json;

// A float configuration value as the decimal it was written as (0.22f -> 0.22, not
// 0.2199999988): the shortest decimal that reads back as the same float. The difference to the
// float the physics computes with is below 1e-7 relative.
double decimal(float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  *r.ptr = '\0';
  return std::strtod(buf, nullptr);
}

ordered_json vec(const Eigen::Vector3d& v) { return ordered_json::array({v(0), v(1), v(2)}); }

ordered_json mat(const Eigen::Matrix3d& m) {
  ordered_json rows = ordered_json::array();
  for (int i = 0; i < 3; ++i) rows.push_back(ordered_json::array({m(i, 0), m(i, 1), m(i, 2)}));
  return rows;
}

ordered_json axis(const ahrs::physics::AxisModel& a, const char* unit) {
  return ordered_json{
      {"scale", decimal(a.scale)}, {"full_scale", decimal(a.full_scale)}, {"unit", unit}};
}

}  // namespace

ordered_json truth_json(const ahrs::physics::PhysicsConfig& c, uint64_t seed,
                        const BoardIdentity& board) {
  // The algebra is done in double, from the decimal values of the configuration.
  Eigen::Matrix3d kd;
  Eigen::Vector3d bd;
  for (int i = 0; i < 3; ++i) {
    bd(i) = decimal(c.distortion.bias_ut[i]);
    for (int j = 0; j < 3; ++j) kd(i, j) = decimal(c.distortion.k[i][j]);
  }
  const double scale = decimal(c.field.strength_ut);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d inv = (I + kd).inverse();  // lower-triangular: K_d is
  const Eigen::Vector3d bias_c = inv * bd / scale;
  const Eigen::Matrix3d k_c = I - inv / scale;
  const Eigen::Matrix3d k_n = I - inv;
  const auto& m = c.manoeuvre;
  const auto& t = c.turntable;
  return ordered_json{
      {"preset", c.preset},
      {"seed", seed},
      {"samples", 0},
      {"noise_sigma", decimal(c.mag.sigma)},
      {"field",
       {{"strength", scale},
        {"unit", "uT"},
        {"inclination", decimal(c.field.inclination_deg)},
        {"declination", decimal(c.field.declination_deg)}}},
      {"distortion", {{"K", mat(kd)}, {"bias", vec(bd)}, {"scale", scale}}},
      {"correction", {{"K", mat(k_c)}, {"bias", vec(bias_c)}}},
      {"correction_normalised", {{"K", mat(k_n)}, {"bias", vec(bias_c)}}},
      {"noise", {{"mag_uT", decimal(c.mag.sigma)},
        {"acc_g", decimal(c.acc.sigma)},
        {"gyro_dps", decimal(c.gyro.sigma)}}},
      {"sensor",
       {{"mag", axis(c.mag, "uT")}, {"acc", axis(c.acc, "g")}, {"gyro", axis(c.gyro, "dps")}}},
      {"attitude",
       {{"frame", "magnetic NED (x magnetic north, y east, z down); body x forward, y right, "
                  "z down"},
        {"heading", "magnetic heading of the board's x axis, clockwise from magnetic north, "
                    "[0, 360); true = magnetic + declination"},
        {"accelerometer", "gravity direction in body axes: +1 g on z when level and still"},
        {"envelope_deg", decimal(m.envelope_deg)},
        {"mount_yaw_deg", decimal(c.mount_yaw_deg)},
        {"manoeuvre",
         {{"yaw_period_s", decimal(m.yaw_period_s)},
          {"pitch_period_s", decimal(m.pitch_period_s)},
          {"roll_period_s", decimal(m.roll_period_s)},
          {"max_pitch_deg", decimal(m.envelope_deg < 80.0f ? m.envelope_deg : 80.0f)},
          {"full_sphere", m.envelope_deg >= 180.0f}}},
        {"turntable",
         {{"max_rate_dps", decimal(t.max_rate_dps)},
          {"settle_amplitude_deg", decimal(t.settle_amplitude_deg)},
          {"settle_tau_s", decimal(t.settle_tau_s)},
          {"settle_frequency_hz", decimal(t.settle_frequency_hz)}}}}},
      {"board",
       {{"serial", board.serial},
        {"sample_rate_hz", board.sample_rate_hz},
        {"speed", board.speed},
        {"temperature_c", decimal(c.temperature_c)}}},
  };
}

void write_atomic(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp" + std::to_string(getpid());
  auto fail = [&](const std::string& what) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw std::runtime_error("truth file " + path + ": " + what + ": " + why);
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("cannot create " + tmp);
  size_t done = 0;
  while (done < content.size()) {
    const ssize_t w = ::write(fd, content.data() + done, content.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      ::close(fd);
      fail("cannot write");
    }
    done += static_cast<size_t>(w);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    fail("cannot sync");
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot rename");
}

}  // namespace ahrs::emu
