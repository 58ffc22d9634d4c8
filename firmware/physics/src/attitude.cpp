#include "ahrs/physics/attitude.hpp"

#include <math.h>

namespace ahrs::physics {

Mat3 dcm_from_euler(Euler e) {
  const float cps = cosf(e.heading), sps = sinf(e.heading);
  const float cth = cosf(e.pitch), sth = sinf(e.pitch);
  const float cph = cosf(e.roll), sph = sinf(e.roll);
  return Mat3{{{cth * cps, cth * sps, -sth},
               {sph * sth * cps - cph * sps, sph * sth * sps + cph * cps, sph * cth},
               {cph * sth * cps + sph * sps, cph * sth * sps - sph * cps, cph * cth}}};
}

Euler euler_from_dcm(const Mat3& c) {
  float s = -c.m[0][2];
  s = s > 1.0f ? 1.0f : (s < -1.0f ? -1.0f : s);
  return Euler{atan2f(c.m[0][1], c.m[0][0]), asinf(s), atan2f(c.m[1][2], c.m[2][2])};
}

Vec3 body_rate(Euler e, Euler r) {
  const float cth = cosf(e.pitch), sth = sinf(e.pitch);
  const float cph = cosf(e.roll), sph = sinf(e.roll);
  return Vec3{r.roll - r.heading * sth, r.pitch * cph + r.heading * sph * cth,
              -r.pitch * sph + r.heading * cph * cth};
}

Mat3 rot_z(float a) {
  const float c = cosf(a), s = sinf(a);
  return Mat3{{{c, s, 0}, {-s, c, 0}, {0, 0, 1}}};
}

float wrap_pi(float a) {
  const float two_pi = 2.0f * kPi;
  a = fmodf(a, two_pi);
  if (a <= -kPi) a += two_pi;
  if (a > kPi) a -= two_pi;
  return a;
}

float wrap_360(float deg) {
  deg = fmodf(deg, 360.0f);
  if (deg < 0.0f) deg += 360.0f;
  return deg >= 360.0f ? 0.0f : deg;
}

float tilt_compensated_heading(Vec3 b, Vec3 g) {
  const float roll = atan2f(g.y, g.z);
  const float pitch = atan2f(-g.x, sqrtf(g.y * g.y + g.z * g.z));
  const float cth = cosf(pitch), sth = sinf(pitch);
  const float cph = cosf(roll), sph = sinf(roll);
  const float xh = b.x * cth + b.y * sph * sth + b.z * cph * sth;
  const float yh = b.y * cph - b.z * sph;
  return atan2f(-yh, xh);
}

}  // namespace ahrs::physics
