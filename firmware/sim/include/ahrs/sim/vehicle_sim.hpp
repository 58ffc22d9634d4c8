// A vehicle that yaws freely but pitches and rolls only within an envelope (the paper's
// remotely operated underwater vehicle, section 1), with the paper's magnetometer distortion and
// noise (section 5) and an accelerometer.
//
// Per sample: heading ψ uniform in [0, 2π); pitch θ and roll φ uniform in ±envelope; with
// envelope >= 90° every attitude is equally likely instead (a uniformly random rotation: ψ and φ
// uniform, sin θ uniform in [-1, 1]), the paper's full sphere. The Earth's field is the unit
// vector of the inclination (north and down, NED), expressed in body axes (x forward, y right,
// z down, rotation order z, y, x as in protocol/PROTOCOL.md section 10):
//   X̂ = Rᵀ·(cos I, 0, sin I),  R = Rz(ψ)·Ry(θ)·Rx(φ),
//   D = scale·(I + K)·X̂ + bias + δ_m,    δ_m Gaussian, σ = noise_sigma per axis,
//   a = Rᵀ·(0, 0, 1) + δ_a                 in g, pointing along gravity (PROTOCOL.md: +1 g on z
//                                          when level), δ_a Gaussian, σ = accel_sigma per axis.
// Random numbers from the core's Pcg32 with an own Box-Muller transform (as mag_sim), so a seed
// gives the same samples everywhere. No heap; samples are produced one at a time.
#pragma once
#include <cstdint>

#include "ahrs/core/pcg32.hpp"
#include "ahrs/core/status.hpp"
#include "ahrs/sim/mag_sim.hpp"

namespace ahrs::sim {

struct Attitude {
  double heading, pitch, roll;  // radians
};

struct VehicleSettings {
  double envelope_deg;     // pitch and roll within ±envelope; >= 90: every attitude
  double inclination_deg;  // of the Earth's field, positive down
  Distortion distortion;   // as in mag_sim.hpp: D = scale·(I + K)·X̂ + bias
  double noise_sigma;      // magnetometer, output units
  double accel_sigma;      // accelerometer, g
  uint32_t samples;
  uint64_t seed;
};

// Inclination 70°, the paper's distortion at a 50 µT field (K = 0.2·I, bias 25 µT per axis,
// σ = 1.2 µT: the paper's 0.024 of the field), accelerometer σ = 0.003 g, 4096 samples.
VehicleSettings vehicle_preset(double envelope_deg, uint64_t seed);

// invalid_settings for a value that is not finite, an envelope outside [0, 180], an inclination
// outside [-90, 90], a distortion mag_sim's validate() refuses, negative noise, or samples
// outside 1..kMaxSimSamples.
[[nodiscard]] core::Status validate(const VehicleSettings& s);

struct VehicleSample {
  double mag[3];  // output units
  double acc[3];  // g
  Attitude attitude;
};

class VehicleSim {
 public:
  [[nodiscard]] core::Status start(const VehicleSettings& s);
  // The next sample, or false once all are produced (or when start() did not succeed).
  bool next(VehicleSample& out);

 private:
  double uniform();   // [0, 1), 52 bits
  double gaussian();  // N(0, 1)

  VehicleSettings settings_{};
  core::Pcg32 rng_{0, 0};
  uint32_t produced_ = 0;
  bool running_ = false;
};

// The noise-free magnetometer reading (output units) and gravity direction (unit, body axes) of
// an attitude.
void reading(const VehicleSettings& s, const Attitude& a, double mag[3], double gravity[3]);

// Tilt-compensated magnetic heading of a field b in body axes with the given pitch and roll
// (PROTOCOL.md section 10), radians in (-π, π].
double heading_of(const double b[3], double pitch, double roll);

// reference - measured, wrapped to (-π, π].
double heading_error(double reference, double measured);

}  // namespace ahrs::sim
