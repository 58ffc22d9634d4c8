#include "ahrs/physics/noise.hpp"

#include <math.h>

namespace ahrs::physics {

float Gaussian::next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // u1 in (0, 1] so that the logarithm is finite; u2 in [0, 1).
  const float u1 = 1.0f - rng_.unit();
  const float u2 = rng_.unit();
  const float r = sqrtf(-2.0f * logf(u1));
  const float a = 6.28318530718f * u2;
  spare_ = r * sinf(a);
  has_spare_ = true;
  return r * cosf(a);
}

}  // namespace ahrs::physics
