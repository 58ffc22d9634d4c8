// One board's result at a production station: what the station records for every board it
// tested, PASS or FAIL, in every results store (SQLite or PostgreSQL, the same schema:
// migrations/*.sql) and in the batch folder the report is drawn from.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace ahrs::station {

// The steps of the station's flow, in order; a FAIL names the first that failed.
enum class Step { identify, collect, calibrate, verify, limits, store, readback, swing, done };

struct StationResult {
  std::string run_id;    // unique per board test (station, batch, serial, attempt): the store's key
  std::string batch_id;
  std::string station;   // the station's name (host name by default)
  std::string serial;
  std::string operator_scan;  // the unit's label as scanned, empty when not asked
  std::string firmware;
  std::string sensor_model;
  std::string profile_name;
  std::string profile_version;
  std::string profile_sha256;   // of profile_text, hex
  std::string profile_text;     // the profile file's exact content
  std::string verdict;          // PASS or FAIL
  std::string failed_step;      // empty on PASS, else a Step's name
  std::string reason;           // in plain words, empty on PASS
  std::string started_utc;      // ISO 8601 with milliseconds, UTC
  std::string finished_utc;
  std::string cal_run_id;       // the daemon's calibration run (its record), empty if none
  std::optional<std::array<double, 3>> hard_iron_ut;
  std::optional<std::array<double, 9>> soft_iron;  // row-major W, B = W·(D − hard iron)
  std::optional<double> field_ut;
  std::optional<double> residual_rms_ut;
  std::optional<double> residual_rms_percent;
  std::optional<double> coverage;
  std::optional<double> swing_rms_deg;
  std::optional<double> swing_max_deg;
  std::string step_times_json;  // {"identify": seconds, ...} of the steps that ran
};

}  // namespace ahrs::station
