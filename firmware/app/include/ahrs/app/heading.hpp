// Tilt-compensated magnetic heading with the conventions of PROTOCOL.md: body axes x forward,
// y right, z down; the accelerometer reads specific force with +1 g on z when level, i.e. the
// direction of gravity in body axes, a = (−sin θ, sin φ cos θ, cos φ cos θ).
//
//   roll  φ = atan2(a_y, a_z)                          (−180°, 180°], right wing down positive
//   pitch θ = atan2(−a_x, sqrt(a_y² + a_z²))           [−90°, 90°], nose up positive
//   levelled field (body field b rotated back by roll, then pitch):
//     X_h = b_x cos θ + b_y sin θ sin φ + b_z sin θ cos φ
//     Y_h = b_y cos φ − b_z sin φ
//   heading ψ = atan2(−Y_h, X_h), in degrees wrapped to [0°, 360°)
// Only directions matter: a and b may be in any unit (counts, g, µT, normalised).
#pragma once
#include <cstdint>

#include "ahrs/core/model.hpp"

namespace ahrs::app {

struct Attitude {
  float heading_deg;  // [0, 360)
  float pitch_deg;    // [−90, 90]
  float roll_deg;     // (−180, 180]
};

Attitude tilt_compensated(ahrs::core::Vec3f acc, ahrs::core::Vec3f field);

// Wraps any finite angle in degrees to [0, 360).
float wrap_360(float deg);

// |ω| in the gyro's unit, for "is the board still".
float rate_magnitude(const int16_t gyro[3], float scale);

}  // namespace ahrs::app
