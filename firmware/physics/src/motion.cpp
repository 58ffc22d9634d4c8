#include "ahrs/physics/motion.hpp"

#include <math.h>

namespace ahrs::physics {
namespace {

constexpr float kTwoPi = 2.0f * kPi;

uint64_t period_us(float seconds) { return static_cast<uint64_t>(seconds * 1e6f + 0.5f); }

// Phase of tau in a period, in [0, 2π). The remainder is taken in integers so the phase stays
// exact however long the board runs (a float time in seconds would lose resolution in hours).
float phase(uint64_t tau_us, uint64_t period) {
  return kTwoPi * static_cast<float>(tau_us % period) / static_cast<float>(period);
}

// Pitch never exceeds 80° in the manoeuvre: at ±90° heading and roll become one axis, and the
// yaw turns add the field's 20° cone on top, which still reaches body ±x.
constexpr float kMaxPitch = 80.0f * kRadPerDeg;
// Smoothed triangle s = asin(k·sin a)/asin(k): k → 1 is the triangle itself.
constexpr float kSmooth = 0.95f;
constexpr float kSmoothNorm = 1.2532358975f;  // asin(0.95)

float sign(float v) { return v > 0.0f ? 1.0f : (v < 0.0f ? -1.0f : 0.0f); }

}  // namespace

Pose manoeuvre_pose(const ManoeuvreConfig& m, uint64_t tau_us) {
  const float env = m.envelope_deg * kRadPerDeg;
  const float pitch_max = env < kMaxPitch ? env : kMaxPitch;
  const float amp = sinf(pitch_max);
  const uint64_t ty = period_us(m.yaw_period_s), tp = period_us(m.pitch_period_s),
                 tr = period_us(m.roll_period_s);
  const float wy = kTwoPi / m.yaw_period_s, wp = kTwoPi / m.pitch_period_s,
              wr = kTwoPi / m.roll_period_s;
  Pose p{};
  // Heading: full turns at a constant rate.
  p.angle.heading = wrap_pi(phase(tau_us, ty));
  p.rate.heading = wy;
  // Pitch: sin θ follows a smoothed triangle wave s, so the tilt dwells evenly at every height
  // (a plain sine would crowd the samples near the extremes).
  const float ap = phase(tau_us, tp);
  const float q = kSmooth * sinf(ap);
  const float s = asinf(q) / kSmoothNorm;
  const float ds = kSmooth * wp * cosf(ap) / (sqrtf(1.0f - q * q) * kSmoothNorm);
  p.angle.pitch = asinf(amp * s);
  p.rate.pitch = amp * ds / sqrtf(1.0f - amp * amp * s * s);
  // Roll: full turns for the full sphere, else a swing within the envelope.
  const float ar = phase(tau_us, tr);
  if (m.envelope_deg >= 180.0f) {
    p.angle.roll = wrap_pi(ar);
    p.rate.roll = wr;
  } else {
    p.angle.roll = env * sinf(ar + kPi / 3.0f);
    p.rate.roll = env * wr * cosf(ar + kPi / 3.0f);
  }
  return p;
}

void Motion::hold(Euler target) {
  pending_target_ = target;
  pending_hold_ = true;
  pending_resume_ = false;
}

void Motion::resume() {
  pending_resume_ = true;
  pending_hold_ = false;
}

void Motion::start_slew(uint64_t t, Euler from, Euler to) {
  from_ = from;
  target_ = to;
  delta_ = Euler{wrap_pi(to.heading - from.heading), to.pitch - from.pitch,
                 wrap_pi(to.roll - from.roll)};
  float largest = fabsf(delta_.heading);
  if (fabsf(delta_.pitch) > largest) largest = fabsf(delta_.pitch);
  if (fabsf(delta_.roll) > largest) largest = fabsf(delta_.roll);
  // Cosine profile: peak rate = largest·π/(2T) ≤ max rate.
  float seconds = largest * kPi / (2.0f * table_.max_rate_dps * kRadPerDeg);
  if (seconds < 0.2f) seconds = 0.2f;
  slew_start_ = t;
  slew_us_ = period_us(seconds);
}

Pose Motion::pose(uint64_t t) {
  if (t < last_t_) t = last_t_;
  if (pending_hold_ || pending_resume_) {
    // The command was given after the latest time seen: it starts there.
    const uint64_t c = last_t_;
    const Pose now = evaluate(c);
    if (pending_hold_) {
      if (mode_ == MotionMode::manoeuvre) frozen_tau_ = c - paused_us_;
      start_slew(c, now.angle, pending_target_);
      mode_ = MotionMode::slewing;
    } else if (mode_ != MotionMode::manoeuvre) {
      start_slew(c, now.angle, manoeuvre_pose(man_, frozen_tau_).angle);
      mode_ = MotionMode::returning;
    }
    pending_hold_ = pending_resume_ = false;
  }
  last_t_ = t;
  return evaluate(t);
}

Pose Motion::evaluate(uint64_t t) {
  if ((mode_ == MotionMode::slewing || mode_ == MotionMode::returning) &&
      t >= slew_start_ + slew_us_) {
    const uint64_t end = slew_start_ + slew_us_;
    if (mode_ == MotionMode::slewing) {
      mode_ = MotionMode::holding;
      settle_start_ = end;
    } else {
      mode_ = MotionMode::manoeuvre;
      paused_us_ = end - frozen_tau_;
    }
  }
  switch (mode_) {
    case MotionMode::manoeuvre:
      return manoeuvre_pose(man_, t - paused_us_);
    case MotionMode::slewing:
    case MotionMode::returning: {
      const float T = static_cast<float>(slew_us_) * 1e-6f;
      const float a = kPi * static_cast<float>(t - slew_start_) * 1e-6f / T;
      const float s = 0.5f * (1.0f - cosf(a));
      const float ds = 0.5f * kPi / T * sinf(a);
      Pose p{};
      p.angle = Euler{wrap_pi(from_.heading + delta_.heading * s), from_.pitch + delta_.pitch * s,
                      wrap_pi(from_.roll + delta_.roll * s)};
      p.rate = Euler{delta_.heading * ds, delta_.pitch * ds, delta_.roll * ds};
      return p;
    }
    case MotionMode::holding: {
      const float s = static_cast<float>(t - settle_start_) * 1e-6f;
      const float w = kTwoPi * table_.settle_frequency_hz;
      const float e = expf(-s / table_.settle_tau_s);
      const float x = e * sinf(w * s);                                   // overshoot shape
      const float dx = e * (w * cosf(w * s) - sinf(w * s) / table_.settle_tau_s);
      const float cap = table_.settle_amplitude_deg * kRadPerDeg;
      auto amp = [cap](float d) {
        const float a = 0.05f * fabsf(d);
        return sign(d) * (a < cap ? a : cap);
      };
      const Euler A{amp(delta_.heading), amp(delta_.pitch), amp(delta_.roll)};
      Pose p{};
      p.angle = Euler{wrap_pi(target_.heading + A.heading * x), target_.pitch + A.pitch * x,
                      wrap_pi(target_.roll + A.roll * x)};
      p.rate = Euler{A.heading * dx, A.pitch * dx, A.roll * dx};
      return p;
    }
  }
  return manoeuvre_pose(man_, t - paused_us_);
}

}  // namespace ahrs::physics
