// How the board moves: the calibration manoeuvre and the emulator's turntable. Everything is a
// function of device time (64-bit microseconds), evaluated lazily when a sensor is read, so the
// motion is the same whatever the sample rate or the host's scheduling.
//
// Manoeuvre (attitude of the mount, radians, angles as in attitude.hpp), at manoeuvre time τ:
//   heading ψ = 2π·τ/T_yaw                      full clockwise turns at a constant rate
//   pitch   sin θ = sin(P)·s(2π·τ/T_pitch)      P = min(envelope, 80°), s a smoothed triangle
//                                               wave (asin(0.95·sin a)/asin(0.95)), so the
//                                               tilt spends equal time at every height
//   roll    φ = 2π·τ/T_roll                     full turns when envelope = 180° (hand-held:
//                                               every attitude, the full sphere of field
//                                               directions)
//           φ = envelope·sin(2π·τ/T_roll + π/3) otherwise (a vehicle that cannot tumble)
// The default periods (13 s, 9.1 s, 3.7 s) are incommensurate and short enough that any 41 s
// window (4096 samples at 100 Hz) sees the whole pattern: with the full sphere every field
// direction is within about 23° of a sample (mean 5°), at body rates up to about 135 °/s.
// Turntable: hold(target) stops the manoeuvre (its time τ freezes), slews every axis from the
// present attitude to the target with a cosine velocity profile (zero rate at both ends, peak
// rate at most max_rate_dps, at least 0.2 s), then overshoots and settles: each axis that moved
// oscillates about the target with amplitude min(settle amplitude, 5% of its move), frequency
// settle_frequency_hz, decaying with settle_tau_s. resume() slews back to the attitude where the
// manoeuvre stopped and continues it from there, so attitude never jumps.
#pragma once
#include <cstdint>

#include "ahrs/physics/attitude.hpp"
#include "ahrs/physics/config.hpp"

namespace ahrs::physics {

struct Pose {
  Euler angle;  // radians
  Euler rate;   // time derivatives of the angles, rad/s
};

Pose manoeuvre_pose(const ManoeuvreConfig& m, uint64_t tau_us);

enum class MotionMode : uint8_t {
  manoeuvre = 0,  // the calibration manoeuvre is running
  slewing = 1,    // the turntable moves to a commanded attitude
  holding = 2,    // at the commanded attitude (settling, then still)
  returning = 3,  // slewing back to resume the manoeuvre
};

class Motion {
 public:
  Motion(const ManoeuvreConfig& m, const TurntableConfig& t) : man_(m), table_(t) {}

  // Commands take effect from the latest time pose() has seen (device time 0 before the first),
  // which on the board is at most one sample period ago.
  void hold(Euler target);
  void resume();

  // The mount's attitude at device time t_us. Times must not decrease; an earlier time is taken
  // as the latest one seen.
  Pose pose(uint64_t t_us);

  MotionMode mode() const { return mode_; }

 private:
  Pose evaluate(uint64_t t);
  void start_slew(uint64_t t, Euler from, Euler to);

  ManoeuvreConfig man_;
  TurntableConfig table_;
  MotionMode mode_ = MotionMode::manoeuvre;
  uint64_t last_t_ = 0;
  uint64_t paused_us_ = 0;   // manoeuvre time τ = t - paused_us_ while it runs
  uint64_t frozen_tau_ = 0;  // τ at which the manoeuvre stopped
  Euler from_{};             // slew start
  Euler delta_{};            // slew displacement (heading and roll wrapped to the short way)
  Euler target_{};
  uint64_t slew_start_ = 0;
  uint64_t slew_us_ = 0;
  uint64_t settle_start_ = 0;
  Euler pending_target_{};
  bool pending_hold_ = false;
  bool pending_resume_ = false;
};

}  // namespace ahrs::physics
