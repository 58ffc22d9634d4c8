// --truth FILE: what the emulated board really is, in the project-wide truth schema (the same
// keys as `magcal simulate --truth`, see daemon/hostcal/truth.hpp), plus the emulator's own:
//
//   preset, seed, samples (0: a continuous stream), noise_sigma (magnetometer, µT)
//   field        {strength, unit "uT", inclination, declination}      degrees
//   distortion   {K, bias, scale}      D = scale·(I + K)·X̂ + bias, µT, X̂ the unit field
//   correction   {K, bias}             I - K = (I + K_d)⁻¹/scale, bias = (I + K_d)⁻¹·bias_d/scale:
//                                      |D - K·D - bias| = 1 for noise-free D in µT
//   correction_normalised {K, bias}    I - K = (I + K_d)⁻¹, same bias: for D/scale
//   noise        {mag_uT, acc_g, gyro_dps}                            per-axis σ
//   sensor       {mag, acc, gyro: {scale, full_scale, unit}}          units per count, ±range
//   attitude     {frame, heading, accelerometer, envelope_deg, mount_yaw_deg, manoeuvre{...},
//                 turntable{...}}
//   board        {serial, sample_rate_hz, speed}
//
// Written atomically (temporary file, fsync, rename): a reader never sees half a file.
#pragma once
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "ahrs/physics/config.hpp"

namespace ahrs::emu {

struct BoardIdentity {
  std::string serial;
  uint32_t sample_rate_hz = 100;
  double speed = 1.0;
};

nlohmann::ordered_json truth_json(const ahrs::physics::PhysicsConfig& c, uint64_t seed,
                                  const BoardIdentity& board);

// Throws std::runtime_error "truth file PATH: reason"; leaves no temporary file on failure.
void write_atomic(const std::string& path, const std::string& content);

}  // namespace ahrs::emu
