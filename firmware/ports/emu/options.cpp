#include "options.hpp"

#include "ahrs/wmm/wmm.hpp"
#include "distortion_file.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <stdexcept>

#include "ahrs/version.hpp"

namespace ahrs::emu {
namespace {

int usage_error(const std::string& what) {
  std::fprintf(stderr, "ahrs-emu: %s (see ahrs-emu --help)\n", what.c_str());
  return 2;
}

// The board's own options: its identity, the sensor, the manoeuvre, time, storage, faults.
void add_board_options(CLI::App& cli, EmuOptions& o) {
  cli.add_option("--link", o.link, "make PATH a symlink to the pty (removed at exit)");
  cli.add_option("--serial", o.serial, "board serial number (up to 24 characters)")
      ->capture_default_str();
  cli.add_option("--seed", o.seed, "seed of the sensor noise and the link faults")
      ->capture_default_str();
  cli.add_option("--preset", o.preset, "sensor and distortion preset")
      ->check(CLI::IsMember({"clean", "paper", "rouv"}))
      ->capture_default_str();
  cli.add_option("--envelope", o.envelope_deg,
                 "pitch/roll envelope of the calibration manoeuvre in degrees; 180 = full "
                 "sphere (hand-held), 30 = a vehicle that cannot tumble")
      ->check(CLI::Range(1.0f, 180.0f))
      ->capture_default_str();
  cli.add_option("--mount-yaw", o.mount_yaw_deg,
                 "board turned clockwise on its mount by DEG (heading reads mount + DEG)")
      ->check(CLI::Range(-180.0f, 180.0f))
      ->capture_default_str();
  cli.add_option("--speed", o.speed, "device time runs X times faster than wall time")
      ->check(CLI::Range(0.01, 1000.0))
      ->capture_default_str();
  cli.add_option("--nv", o.nv, "non-volatile memory file (created erased if missing)");
  cli.add_option("--truth", o.truth, "write the truth JSON (distortion, correction, field, "
                                     "attitude model) to FILE");
  cli.add_option("--distortion", o.distortion,
                 "take the soft and hard iron from FILE: the distortion object (K, bias in uT, "
                 "scale) of a --truth file, or the whole truth file; scale sets the field "
                 "strength unless --field does");
  cli.add_option("--fault", o.fault,
                 "inject faults, e.g. flip=0.001,drop=0.001,garbage=0.001,delay=0.001:50ms,"
                 "hangup=30s,power-loss-store=1,power-loss-cal-start=1,wrong-result");
  cli.add_option("--rate", o.rate_hz, "sensor sample rate at boot in Hz")
      ->check(CLI::Range(1u, 1000u))
      ->capture_default_str();
}

// The earth field, given or from the World Magnetic Model at a place; returns --field's option,
// whose absence lets a distortion file set the strength.
const CLI::Option* add_field_options(CLI::App& cli, EmuOptions& o) {
  CLI::Option* field_opt = cli.add_option("--field", o.field_ut, "earth field strength in uT")
      ->check(CLI::Range(1.0f, 1000.0f))
      ->capture_default_str();
  CLI::Option* incl_opt = cli.add_option("--inclination", o.inclination_deg, "field inclination (dip) in degrees")
      ->check(CLI::Range(-90.0f, 90.0f))
      ->capture_default_str();
  CLI::Option* decl_opt = cli.add_option("--declination", o.declination_deg, "magnetic declination in degrees, east +")
      ->check(CLI::Range(-180.0f, 180.0f))
      ->capture_default_str();
  CLI::Option* loc_opt = cli.add_option(
      "--location", o.location,
      "LAT,LON[,HEIGHT]: simulate the World Magnetic Model's field there (strength, inclination, "
      "declination; degrees, metres above the WGS-84 ellipsoid)");
  loc_opt->excludes(field_opt)->excludes(incl_opt)->excludes(decl_opt);
  cli.add_option("--date", o.date, "date of the --location field: YYYY-MM-DD or a decimal year "
                                   "(default: today)")
      ->needs(loc_opt);
  return field_opt;
}

// The reference compass on a second pty.
void add_nmea_options(CLI::App& cli, EmuOptions& o) {
  cli.add_option("--nmea-link", o.nmea_link,
                 "also simulate a reference compass on the mount: NMEA 0183 on a second pty, "
                 "PATH a symlink to it");
  cli.add_option("--nmea-sentence", o.nmea_sentence, "the compass's sentence")
      ->check(CLI::IsMember({"HDM", "HDG", "HDT"}))
      ->capture_default_str();
  cli.add_option("--nmea-rate", o.nmea_rate_hz, "sentences per second of device time")
      ->check(CLI::Range(0.1, 100.0))
      ->capture_default_str();
}

// The field from --location and --date, when given; the reason it cannot be, or "".
std::string apply_location(EmuOptions& o) {
  if (o.location.empty()) return "";
  try {
    const ahrs::wmm::Field f = ahrs::wmm::Model::wmm2025().at(
        ahrs::wmm::parse_location(o.location), ahrs::wmm::parse_date(o.date));
    o.field_ut = static_cast<float>(f.f_nt / 1000.0);
    o.inclination_deg = static_cast<float>(f.inclination_deg);
    o.declination_deg = static_cast<float>(f.declination_deg);
  } catch (const ahrs::Error& ex) {
    return std::string("--location: ") + ex.what();
  }
  return "";
}

// o.physics from the preset, the field, the distortion file (when given) and the manoeuvre;
// the reason it is not a valid configuration, or "".
std::string apply_physics(EmuOptions& o, const DistortionFile& dist) {
  const ahrs::physics::EarthField field{o.field_ut, o.inclination_deg, o.declination_deg};
  ahrs::physics::ConfigError e = physics_preset(o.preset.c_str(), field, o.physics);
  if (e == ahrs::physics::ConfigError::ok) {
    if (!o.distortion.empty()) o.physics.distortion = dist.distortion;
    o.physics.manoeuvre.envelope_deg = o.envelope_deg;
    o.physics.mount_yaw_deg = o.mount_yaw_deg;
    e = validate(o.physics);
  }
  if (e != ahrs::physics::ConfigError::ok)
    return std::string("--preset ") + o.preset + ": " + config_error_text(e);
  return "";
}

// The settings that follow from the parsed options (the field, the physics, the faults); the
// first reason they cannot, or "".
std::string derive_settings(EmuOptions& o, bool field_given) {
  if (o.serial.empty() || o.serial.size() > 24) return "--serial: 1 to 24 characters";
  DistortionFile dist;
  if (!o.distortion.empty()) {
    try {
      dist = read_distortion_file(o.distortion);
    } catch (const std::invalid_argument& ex) {
      return ex.what();
    }
    if (!field_given) o.field_ut = dist.scale_ut;
  }
  if (auto why = apply_location(o); !why.empty()) return why;
  if (auto why = apply_physics(o, dist); !why.empty()) return why;
  try {
    o.faults = parse_fault_spec(o.fault);
  } catch (const std::invalid_argument& ex) {
    return std::string("--fault: ") + ex.what();
  }
  if (o.faults.hangup_after_s >= 0.0 && o.link.empty())
    return "--fault hangup needs --link: the host finds the new pty through it";
  return "";
}

}  // namespace

int parse_options(int argc, char** argv, EmuOptions& o) {
  CLI::App cli{
      "ahrs-emu: the AHRS board firmware on a simulated sensor, reached over a pseudo-terminal.\n"
      "Prints the pty's path as the first line on stdout, runs until SIGINT/SIGTERM, exits 0."};
  add_board_options(cli, o);
  const CLI::Option* field_opt = add_field_options(cli, o);
  add_nmea_options(cli, o);
  cli.set_version_flag("--version", "ahrs-emu " AHRS_VERSION, "print the version and exit");
  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    return usage_error(e.what());
  }
  if (auto why = derive_settings(o, field_opt->count() > 0); !why.empty())
    return usage_error(why);
  return -1;
}

}  // namespace ahrs::emu
