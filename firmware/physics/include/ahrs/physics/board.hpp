// The simulated board: the sensors and the turntable of hal.hpp, computed from the physics.
// Host emulator and Cortex-M4F image use this same class; it owns no heap and no globals.
//
// Per reading at device time t (units µT, g, °/s; body axes x forward, y right, z down):
//   B_n  = F·(cos I, 0, sin I)                    earth field in magnetic NED (I inclination)
//   C_bn = R_z(mount_yaw)·C(mount attitude at t)  board axes from NED
//   mag  = (I + K)·C_bn·B_n + bias + σ_m·n        soft iron K, hard iron bias (config.hpp)
//   acc  = C_bn·(0, 0, 1) + σ_a·n                 the direction of gravity: a level, still board
//                                                 reads (0, 0, +1) g. The board turns about its
//                                                 own sensor, so there is no other acceleration.
//   gyro = R_z(mount_yaw)·ω_mount + σ_g·n         body rate from the attitude's derivatives
//                                                 (the earth's rotation, 0.004 °/s, is ignored)
// each then rounded to counts at the sensor's scale and clipped at its full scale.
#pragma once
#include <cstdint>

#include "ahrs/hal/hal.hpp"
#include "ahrs/physics/attitude.hpp"
#include "ahrs/physics/config.hpp"
#include "ahrs/physics/motion.hpp"
#include "ahrs/physics/noise.hpp"

namespace ahrs::physics {

// The noise-free state of the board at one instant, for tests and the truth of a compass swing.
struct BoardTruth {
  uint64_t t_us;
  Euler mount;             // attitude of the mount / turntable (radians)
  Euler board;             // attitude of the board's axes (mount turned by the mount yaw)
  float heading_deg;       // magnetic heading of the board's x axis, [0, 360)
  float true_heading_deg;  // heading_deg + declination, [0, 360)
  Vec3 field_ut;           // undistorted earth field, board axes
  Vec3 mag_ut;             // distorted field without noise
  Vec3 gravity_g;          // accelerometer without noise
  Vec3 rate_dps;           // gyro without noise
  MotionMode mode;
};

// value / scale rounded to the nearest count, clipped at ±full_scale (and at the int16 range).
int16_t to_counts(float value, const AxisModel& axis);

class SimulatedBoard final : public ahrs::app::Sensors, public ahrs::app::Turntable {
 public:
  // cfg must have passed validate(). seed selects the noise sequences (one stream per sensor).
  SimulatedBoard(const PhysicsConfig& cfg, uint64_t seed);

  ahrs::app::SensorInfo info() const override;
  // Always available: the physics has a reading for any time.
  bool read(uint64_t now_us, ahrs::app::SensorReading& out) override;

  // Mount attitude in degrees: magnetic heading, pitch (clipped to ±90) and roll.
  void hold(float heading_deg, float pitch_deg, float roll_deg) override;
  void resume_manoeuvre() override;

  // Advances the motion to now_us exactly as read() does, without drawing noise.
  BoardTruth truth(uint64_t now_us);
  // The truth at the last read() (all zero before the first): what other simulated instruments
  // (the emulator's reference compass) report without moving the motion's clock.
  const BoardTruth& last_truth() const { return last_; }

  const PhysicsConfig& config() const { return cfg_; }
  // B_n, µT, magnetic NED.
  Vec3 field_ned() const { return field_ned_; }
  // Distortion as a matrix I + K.
  const Mat3& soft_iron() const { return soft_; }

 private:
  PhysicsConfig cfg_;
  Vec3 field_ned_;
  Mat3 soft_;
  Mat3 mount_;
  Motion motion_;
  Gaussian mag_noise_;
  Gaussian acc_noise_;
  Gaussian gyro_noise_;
  BoardTruth last_{};
};

}  // namespace ahrs::physics
