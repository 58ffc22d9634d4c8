// The station's verdict of each step on replies of the daemon's shape (daemon/CONTROL.md).
#include <gtest/gtest.h>

#include "verdict.hpp"

namespace ahrs::station {
namespace {

Profile profile() { return load_profile(AHRS_SOURCE_DIR "/daemon/station/profiles/emulator.json"); }

ojson cal_result(double resid, std::array<double, 3> hi, double field, double coverage = 0.95,
                 unsigned mask = 0x1ff) {
  return {{"coverage", coverage},
          {"gene_mask", mask},
          {"physical", {{"hard_iron_ut", hi},
                        {"soft_iron", {{1.1, 0.0, 0.0}, {0.05, 1.2, 0.0}, {-0.03, 0.04, 0.9}}},
                        {"field_ut", field},
                        {"measured_field_ut", 1.02 * field},  // the ellipsoid's radius
                        {"residual_rms_ut", resid * field / 100},
                        {"residual_rms_percent", resid},
                        {"dip_deg", 60.0}}}};
}

TEST(Verdict, IdentifyChecksFirmwareSensorAndScan) {
  Profile p = profile();
  EXPECT_FALSE(identify_problem(p, {{"firmware", "0.1.0"}, {"sensor_model", "emu-rouv"}}, ""));
  EXPECT_EQ(*identify_problem(p, {{"firmware", "0.0.9"}, {"sensor_model", "emu-rouv"}}, ""),
            "firmware 0.0.9 is not the profile's 0.1.0: flash the right firmware first");
  EXPECT_EQ(*identify_problem(p, {{"firmware", "0.1.0"}, {"sensor_model", "emu-clean"}}, ""),
            "sensor emu-clean is not the profile's emu-rouv: wrong product on the fixture");
  p.scan_required = true;
  EXPECT_TRUE(identify_problem(p, {{"firmware", "0.1.0"}, {"sensor_model", "emu-rouv"}}, ""));
  EXPECT_FALSE(identify_problem(p, {{"firmware", "0.1.0"}, {"sensor_model", "emu-rouv"}}, "LBL-1"));
}

TEST(Verdict, VerifyDifferentIsAFailNamingTheDifferences) {
  EXPECT_FALSE(verify_problem({{"identical", true}, {"differences", ojson::array()}}));
  EXPECT_EQ(*verify_problem({{"identical", false}, {"differences", {"dx0", "fitness.sse"}}}),
            "the host's replay of the calibration differs from the board's result (DIFFERENT: dx0, "
            "fitness.sse): it was not stored");
  EXPECT_TRUE(verify_problem(ojson::object()));  // no verdict at all is no IDENTICAL
}

TEST(Verdict, LimitsInTheirOrderWithTheFigures) {
  const Profile p = profile();
  EXPECT_FALSE(limits_problem(p, cal_result(1.0, {-125, 30, -40}, 50)));
  EXPECT_EQ(*limits_problem(p, cal_result(3.5, {-125, 30, -40}, 50)),
            "residual 3.50 % of the field is over the limit of 3.00 %");
  EXPECT_EQ(*limits_problem(p, cal_result(1.0, {-180, 100, 0}, 50)),
            "hard iron 205.9 uT is over the limit of 200.0 uT: a magnetised part near the sensor?");
  EXPECT_EQ(*limits_problem(p, cal_result(1.0, {0, 0, 0}, 75)),
            "field strength 75.0 uT is outside 30.0..70.0 uT: a magnet or steel near the fixture?");
  EXPECT_EQ(*limits_problem(p, cal_result(1.0, {0, 0, 0}, 50, 0.5)),
            "the samples cover 50 % of the field directions, under the profile's 80 %: turn the "
            "board through more directions");
  EXPECT_EQ(*limits_problem(p, cal_result(1.0, {0, 0, 0}, 50, 0.95, 0x3b)),
            "only a reduced model was fitted (not all nine parameters): the board was not tilted enough");
  // A figure missing is never a pass.
  ojson r = cal_result(1.0, {0, 0, 0}, 50);
  r["physical"].erase("residual_rms_percent");
  EXPECT_TRUE(limits_problem(p, r));
}

// With a place in the profile, the field the sensor measures (the fitted ellipsoid's radius, 2 %
// above field_ut in cal_result) is checked against the World Magnetic Model's there too, after
// the profile's plain range.
TEST(Verdict, FieldStrengthAgainstTheWorldMagneticModel) {
  Profile p = profile();
  p.wmm_location = "80,0";
  p.wmm_field_ut = 55.0;
  p.wmm_inclination_deg = 60.0;
  p.wmm_field_tolerance_percent = 5;
  EXPECT_FALSE(limits_problem(p, cal_result(1.0, {0, 0, 0}, 56.0)));  // measured 57.12
  EXPECT_FALSE(limits_problem(p, cal_result(1.0, {0, 0, 0}, 52.5)));  // measured 53.55
  // field_ut 57.0 is +3.6 %, but the measured 58.14 is +5.7 %: the measured one counts.
  EXPECT_TRUE(limits_problem(p, cal_result(1.0, {0, 0, 0}, 57.0)));
  EXPECT_EQ(*limits_problem(p, cal_result(1.0, {0, 0, 0}, 50.0)),
            "measured field 51.0 uT is -7.3 % off the World Magnetic Model's 55.0 uT at 80,0 "
            "(tolerance 5.0 %): a magnet or steel near the fixture, or the profile's place is wrong?");
  ojson none = cal_result(1.0, {0, 0, 0}, 55.0);
  none["physical"]["measured_field_ut"] = nullptr;
  EXPECT_EQ(*limits_problem(p, none),
            "the result has no measured field to check against the World Magnetic Model");
  EXPECT_EQ(limits_problem(p, cal_result(1.0, {0, 0, 0}, 75))->rfind("field strength 75.0 uT is outside", 0),
            0u);
  p.wmm_field_ut = 0;  // no place: the plain range only
  EXPECT_FALSE(limits_problem(p, cal_result(1.0, {0, 0, 0}, 50.0)));
}

// And the accelerometer's dip against the model's inclination: the vertical axis, which the
// field strength cannot check. A result without a dip is no pass, unless the profile says 0.
TEST(Verdict, DipAgainstTheWorldMagneticModelsInclination) {
  Profile p = profile();
  p.wmm_location = "80,0";
  p.wmm_field_ut = 50.0;
  p.wmm_inclination_deg = 62.5;
  p.wmm_dip_tolerance_deg = 3;
  EXPECT_FALSE(limits_problem(p, cal_result(1.0, {0, 0, 0}, 50.0)));  // dip 60: 2.5 deg off
  p.wmm_inclination_deg = 63.5;
  EXPECT_EQ(*limits_problem(p, cal_result(1.0, {0, 0, 0}, 50.0)),
            "dip 60.00 deg from the accelerometer is -3.50 deg off the World Magnetic Model's "
            "inclination 63.50 deg at 80,0 (tolerance 3.00 deg): the board tilted on the "
            "fixture, or the vertical axis is wrong?");
  ojson r = cal_result(1.0, {0, 0, 0}, 50.0);
  r["physical"]["dip_deg"] = nullptr;
  EXPECT_EQ(limits_problem(p, r)->rfind("the result has no accelerometer dip", 0), 0u);
  p.wmm_dip_tolerance_deg = 0;  // not checked
  EXPECT_FALSE(limits_problem(p, r));
  EXPECT_FALSE(limits_problem(p, cal_result(1.0, {0, 0, 0}, 50.0)));
}

TEST(Verdict, ReadbackMustBeStoredAndBitEqual) {
  const ojson params{{"genes", {0.1, -0.2, 0.3, 0.01, 0, 0, 0, 0, 0}}, {"centre", {1, 2, 3}},
                     {"scale", 50.5}, {"gene_mask", 511}, {"dataset_id", 7}, {"method", "ga"}, {"rms", 0.01}};
  const ojson before{{"state", "stored"}, {"params", params}};
  EXPECT_FALSE(readback_problem(before, before));
  ojson after = before;
  after["state"] = "none";
  EXPECT_EQ(*readback_problem(before, after),
            "after the reset the board applies no calibration: the store did not survive");
  after = before;
  after["state"] = "active";
  EXPECT_TRUE(readback_problem(before, after));
  after = before;
  after["params"]["genes"][0] = 0.10000000000000002;  // one bit off
  EXPECT_EQ(*readback_problem(before, after),
            "after the reset the calibration read back differs in genes from the one stored");
}

TEST(Verdict, SwingAgainstTheProfilesRmsAndMax) {
  const Profile p = profile();
  EXPECT_FALSE(swing_problem(p, {{"rms", 0.4}, {"max", 0.9}, {"calibrated", true}}));
  EXPECT_EQ(*swing_problem(p, {{"rms", 1.4}, {"max", 2.0}, {"calibrated", true}}),
            "compass swing RMS error 1.40 deg is over the limit of 1.00 deg");
  EXPECT_EQ(*swing_problem(p, {{"rms", 0.9}, {"max", 3.2}, {"calibrated", true}}),
            "compass swing max error 3.20 deg is over the limit of 3.00 deg");
  EXPECT_TRUE(swing_problem(p, {{"rms", 0.4}, {"max", 0.9}, {"calibrated", false}}));
}

TEST(Verdict, CalibrateErrorsBelongToTheirStep) {
  EXPECT_EQ(step_of_calibrate_error("gate_refused", "quality gate: the samples cover too little of the sphere"),
            Step::collect);
  EXPECT_EQ(step_of_calibrate_error("gate_refused", "quality gate: the residual is too large"), Step::limits);
  EXPECT_EQ(step_of_calibrate_error("calibration_failed", "fit failed"), Step::calibrate);
}

TEST(Verdict, FiguresAreTakenFromTheResult) {
  StationResult r;
  take_figures(r, cal_result(1.25, {-125, 30, -40}, 50.5));
  ASSERT_TRUE(r.hard_iron_ut && r.soft_iron && r.field_ut && r.residual_rms_percent && r.coverage);
  EXPECT_EQ((*r.hard_iron_ut)[0], -125);
  EXPECT_EQ((*r.soft_iron)[3], 0.05);  // row-major
  EXPECT_EQ(*r.field_ut, 50.5);
  EXPECT_EQ(*r.residual_rms_percent, 1.25);
  EXPECT_EQ(*r.coverage, 0.95);
}

TEST(Verdict, StepNamesAreTheRecordedOnes) {
  EXPECT_STREQ(step_name(Step::identify), "identify");
  EXPECT_STREQ(step_name(Step::readback), "readback");
  EXPECT_STREQ(step_name(Step::swing), "swing");
}

}  // namespace
}  // namespace ahrs::station
