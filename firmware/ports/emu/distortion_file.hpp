// --distortion FILE: the simulated board's distortion from a JSON file, so any distortion (not
// only the presets') can be calibrated on-device. The file is the emulator's own truth file
// (truth_file.hpp), whose `distortion` object is read, or that object alone:
//
//   {"K": [[k00,0,0],[k10,k11,0],[k20,k21,k22]], "bias": [bx,by,bz], "scale": F}
//
// D = scale·(I + K)·X̂ + bias in µT: K is the soft iron (lower-triangular, 1 + k_ii > 0), bias the
// hard iron in µT and scale the field strength in µT the file was written for. K and bias are
// the vehicle's and are kept whatever field is simulated; the field strength is taken from
// scale unless --field or --location sets it, so a truth file fed back simulates the same board.
#pragma once
#include <string>

#include "ahrs/physics/config.hpp"

namespace ahrs::emu {

struct DistortionFile {
  ahrs::physics::Distortion distortion{};
  float scale_ut = 0.0f;
};

// Throws std::invalid_argument "--distortion PATH: FIELD: reason" (one line) when the file
// cannot be read, is not JSON, or a field is missing, not a number or out of range.
DistortionFile read_distortion_file(const std::string& path);

}  // namespace ahrs::emu
