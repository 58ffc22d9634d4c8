// The station profile: what a product line requires of every board of one product (expected
// firmware, how it is calibrated, the gates and limits, the compass swing). A JSON file,
// versioned; its exact text and sha256 are recorded with every result, so a record always says
// which rules judged it.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ahrs/error.hpp"

namespace ahrs::station {

// The only format this station reads (the profile's "format"); a newer one is refused.
inline constexpr int kProfileFormat = 1;

struct Profile {
  std::string path;     // the file as given
  std::string text;     // its exact content
  std::string sha256;   // of text, lower-case hex
  std::string name, version;
  std::string firmware;                 // the expected firmware version ("0.1.0")
  std::string sensor_model;             // empty: any
  // How the board calibrates (the daemon's calibrate, on the device).
  std::string preset = "refined";       // refined or paper
  std::string seed_policy = "random";   // random, fixed (seed), or serial (derived from it)
  uint64_t seed = 0;                    // with "fixed"
  uint32_t samples = 4096;
  double coverage_target = 0;           // stop collecting at this share of the sphere (0: off)
  uint32_t collect_timeout_s = 300;     // device seconds of collection at most (0: none)
  // Gates over the result.
  double min_coverage = 0;              // the result's coverage at least this (0..1)
  bool require_all_genes = true;        // a reduced (yaw-only) model is a FAIL
  // Limits in physical terms.
  double residual_max_percent = 5;
  double hard_iron_max_ut = 1000;       // |hard iron| at most
  double field_min_ut = 1, field_max_ut = 1000;
  // The field strength and the dip against the World Magnetic Model at the station's place
  // (limits.wmm): wmm_field_ut 0 when the profile names no place.
  std::string wmm_location;             // "LAT,LON[,HEIGHT_M]" as written
  double wmm_field_ut = 0;              // WMM2025's total field there, on limits.wmm.date
  double wmm_inclination_deg = 0;       // and its inclination
  double wmm_field_tolerance_percent = 10;
  double wmm_dip_tolerance_deg = 3;     // 0: the dip is not checked
  // The compass swing on the fixture (empty headings: no swing).
  std::vector<double> swing_headings;
  double swing_rms_max_deg = 1, swing_max_deg = 3;
  double swing_settle_s = 2;
  uint32_t swing_average = 0;           // headings averaged per entry (0: the daemon's default)
  bool scan_required = false;           // the operator must scan the unit's label
};

// Reads and checks the profile file. A profile that cannot be used throws ahrs::Error
// (Fault::input) naming the file and the field ("FILE: field: why").
Profile load_profile(const std::string& path);
// The same from text (path only names it in messages).
Profile parse_profile(const std::string& text, const std::string& path);

// The seed a calibration of this serial uses under the profile (nullopt: the daemon's random
// seed, which it records).
std::optional<uint64_t> seed_for(const Profile& p, const std::string& serial);

// SHA-256 of bytes, lower-case hex.
std::string sha256_hex(const std::string& bytes);

}  // namespace ahrs::station
