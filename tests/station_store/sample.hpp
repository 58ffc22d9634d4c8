// Station results for the store tests: every field set to a distinct value, or the optionals
// left absent, so a round trip shows each column.
#pragma once
#include <string>

#include "ahrs/station/result.hpp"

namespace ahrs::station::test {

inline StationResult full_result(const std::string& run_id, const std::string& serial = "SN-0001") {
  StationResult r;
  r.run_id = run_id;
  r.batch_id = "B-2026-12-17-01";
  r.station = "bench-3";
  r.serial = serial;
  r.operator_scan = "LBL 0001 é";  // a label with a non-ASCII character
  r.firmware = "1.4.2";
  r.sensor_model = "emu-mag3";
  r.profile_name = "default";
  r.profile_version = "3";
  r.profile_sha256 = std::string(64, 'a');
  r.profile_text = "name = \"default\"\nversion = 3\n# a line with 'quotes' and \"doubles\"\n";
  r.verdict = "PASS";
  r.failed_step = "";
  r.reason = "";
  r.started_utc = "2026-12-17T08:00:00.125Z";
  r.finished_utc = "2026-12-17T08:01:30.500Z";
  r.cal_run_id = "cal-" + run_id;
  r.hard_iron_ut = {{12.5, -3.25, 40.0625}};
  r.soft_iron = {{1.01, 0.02, -0.03, 0.04, 0.98, 0.06, -0.07, 0.08, 1.09}};
  r.field_ut = 48.123456789012345;
  r.residual_rms_ut = 0.3141592653589793;
  r.residual_rms_percent = 0.65;
  r.coverage = 0.875;
  r.swing_rms_deg = 0.21;
  r.swing_max_deg = 0.47;
  r.step_times_json = R"({"identify":0.5,"collect":42.25})";
  return r;
}

// A FAIL at collect: no calibration, so every figure is absent.
inline StationResult failed_result(const std::string& run_id,
                                   const std::string& serial = "SN-0002") {
  StationResult r = full_result(run_id, serial);
  r.verdict = "FAIL";
  r.failed_step = "collect";
  r.reason = "the board was not moved: coverage stayed at 0";
  r.cal_run_id.clear();
  r.operator_scan.clear();
  r.hard_iron_ut.reset();
  r.soft_iron.reset();
  r.field_ut.reset();
  r.residual_rms_ut.reset();
  r.residual_rms_percent.reset();
  r.coverage.reset();
  r.swing_rms_deg.reset();
  r.swing_max_deg.reset();
  return r;
}

// Field by field, so a failure names the field.
#define EXPECT_SAME_RESULT(a, b)                                 \
  do {                                                           \
    const ahrs::station::StationResult& a_ = (a);                \
    const ahrs::station::StationResult& b_ = (b);                \
    EXPECT_EQ(a_.run_id, b_.run_id);                             \
    EXPECT_EQ(a_.batch_id, b_.batch_id);                         \
    EXPECT_EQ(a_.station, b_.station);                           \
    EXPECT_EQ(a_.serial, b_.serial);                             \
    EXPECT_EQ(a_.operator_scan, b_.operator_scan);               \
    EXPECT_EQ(a_.firmware, b_.firmware);                         \
    EXPECT_EQ(a_.sensor_model, b_.sensor_model);                 \
    EXPECT_EQ(a_.profile_name, b_.profile_name);                 \
    EXPECT_EQ(a_.profile_version, b_.profile_version);           \
    EXPECT_EQ(a_.profile_sha256, b_.profile_sha256);             \
    EXPECT_EQ(a_.profile_text, b_.profile_text);                 \
    EXPECT_EQ(a_.verdict, b_.verdict);                           \
    EXPECT_EQ(a_.failed_step, b_.failed_step);                   \
    EXPECT_EQ(a_.reason, b_.reason);                             \
    EXPECT_EQ(a_.started_utc, b_.started_utc);                   \
    EXPECT_EQ(a_.finished_utc, b_.finished_utc);                 \
    EXPECT_EQ(a_.cal_run_id, b_.cal_run_id);                     \
    EXPECT_EQ(a_.hard_iron_ut, b_.hard_iron_ut);                 \
    EXPECT_EQ(a_.soft_iron, b_.soft_iron);                       \
    EXPECT_EQ(a_.field_ut, b_.field_ut);                         \
    EXPECT_EQ(a_.residual_rms_ut, b_.residual_rms_ut);           \
    EXPECT_EQ(a_.residual_rms_percent, b_.residual_rms_percent); \
    EXPECT_EQ(a_.coverage, b_.coverage);                         \
    EXPECT_EQ(a_.swing_rms_deg, b_.swing_rms_deg);               \
    EXPECT_EQ(a_.swing_max_deg, b_.swing_max_deg);               \
    EXPECT_EQ(a_.step_times_json, b_.step_times_json);           \
  } while (0)

}  // namespace ahrs::station::test
