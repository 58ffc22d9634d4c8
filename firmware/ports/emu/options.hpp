// ahrs-emu's command line (CLI11). Every option is documented in README.md.
#pragma once
#include <cstdint>
#include <string>

#include "ahrs/physics/config.hpp"
#include "faults.hpp"

namespace ahrs::emu {

struct EmuOptions {
  std::string link;           // symlink to the pty slave, removed at exit
  std::string serial = "EMU0001";
  uint64_t seed = 1;          // sensor noise and link faults
  std::string preset = "rouv";
  float envelope_deg = 180.0f;
  float mount_yaw_deg = 0.0f;
  double speed = 1.0;
  std::string nv;             // NV file; empty: in memory
  std::string truth;          // truth JSON; empty: none
  std::string distortion;     // distortion JSON (distortion_file.hpp); empty: the preset's
  std::string fault;          // fault spec; empty: none
  uint32_t rate_hz = 100;
  float field_ut = 50.0f;
  float inclination_deg = 70.0f;
  float declination_deg = 0.0f;
  // --location LAT,LON[,HEIGHT] and --date: the field is WMM2025's there (daemon/wmm).
  std::string location;
  std::string date;
  std::string nmea_link;        // reference compass pty; empty: none
  std::string nmea_sentence = "HDM";
  double nmea_rate_hz = 10.0;

  // Filled by parse_options from the above.
  ahrs::physics::PhysicsConfig physics{};
  FaultSpec faults{};
};

// Returns -1 when the emulator should run, else the exit code (0 after --help, 2 after a usage
// error, with the one-line reason already printed on stderr).
int parse_options(int argc, char** argv, EmuOptions& out);

}  // namespace ahrs::emu
