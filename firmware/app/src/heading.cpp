#include "ahrs/app/heading.hpp"

#include <math.h>

namespace ahrs::app {
namespace {

constexpr float kDegPerRad = 57.295779513f;

}  // namespace

float wrap_360(float deg) {
  float h = fmodf(deg, 360.0f);
  if (h < 0.0f) h += 360.0f;
  // -1e-6 + 360 rounds to 360 in float: that is north.
  if (h >= 360.0f) h = 0.0f;
  return h;
}

Attitude tilt_compensated(ahrs::core::Vec3f a, ahrs::core::Vec3f b) {
  const float roll = atan2f(a.y, a.z);
  const float pitch = atan2f(-a.x, sqrtf(a.y * a.y + a.z * a.z));
  const float sr = sinf(roll), cr = cosf(roll);
  const float sp = sinf(pitch), cp = cosf(pitch);
  const float xh = b.x * cp + b.y * sp * sr + b.z * sp * cr;
  const float yh = b.y * cr - b.z * sr;
  Attitude out{};
  out.heading_deg = wrap_360(atan2f(-yh, xh) * kDegPerRad);
  out.pitch_deg = pitch * kDegPerRad;
  out.roll_deg = roll * kDegPerRad;
  if (out.roll_deg <= -180.0f) out.roll_deg = 180.0f;
  return out;
}

float rate_magnitude(const int16_t g[3], float scale) {
  const float x = static_cast<float>(g[0]) * scale;
  const float y = static_cast<float>(g[1]) * scale;
  const float z = static_cast<float>(g[2]) * scale;
  return sqrtf(x * x + y * y + z * z);
}

}  // namespace ahrs::app
