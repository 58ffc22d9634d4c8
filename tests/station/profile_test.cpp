// The station profile: the example profile reads, every bad field is refused with the file and
// the field named, and the seed policies.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "profile.hpp"

namespace ahrs::station {
namespace {

const std::string kExample = AHRS_SOURCE_DIR "/daemon/station/profiles/emulator.json";

nlohmann::json example() {
  std::ifstream in(kExample);
  return nlohmann::json::parse(in);
}

// The message of the refusal of a profile edited by `edit`.
std::string refusal(const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json j = example();
  edit(j);
  try {
    parse_profile(j.dump(2), "p.json");
  } catch (const ahrs::Error& e) {
    EXPECT_EQ(e.fault(), ahrs::Fault::input);
    return e.what();
  }
  return "accepted";
}

TEST(Profile, TheExampleReadsWithItsFiguresAndItsExactTextAndHash) {
  const Profile p = load_profile(kExample);
  EXPECT_EQ(p.name, "emulator-rouv");
  EXPECT_EQ(p.version, "1.0.0");
  EXPECT_EQ(p.firmware, "0.1.0");
  EXPECT_EQ(p.sensor_model, "emu-rouv");
  EXPECT_EQ(p.seed_policy, "serial");
  EXPECT_EQ(p.swing_headings.size(), 8u);
  EXPECT_DOUBLE_EQ(p.residual_max_percent, 3.0);
  EXPECT_DOUBLE_EQ(p.field_min_ut, 30);
  EXPECT_DOUBLE_EQ(p.field_max_ut, 70);
  EXPECT_EQ(p.swing_average, 100u);
  std::ifstream in(kExample, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(p.text, text);
  EXPECT_EQ(p.sha256, sha256_hex(text));
  EXPECT_EQ(p.sha256.size(), 64u);
}

TEST(Profile, Sha256IsTheStandardOne) {
  // FIPS 180-2's test vector.
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Profile, EveryBadFieldIsNamedWithTheFile) {
  EXPECT_EQ(refusal([](auto& j) { j["limits"]["residual_max_percent"] = "3"; }),
            "p.json: limits.residual_max_percent: must be a number");
  EXPECT_EQ(refusal([](auto& j) { j["limits"]["residual_max_percent"] = -1; }),
            "p.json: limits.residual_max_percent: must be between 0 and 100 (is -1)");
  EXPECT_EQ(refusal([](auto& j) { j["limits"]["residual_max"] = 3; }),
            "p.json: limits.residual_max: unknown field (a typo?)");
  EXPECT_EQ(refusal([](auto& j) { j.erase("firmware"); }), "p.json: firmware: required (a string)");
  EXPECT_EQ(refusal([](auto& j) { j["format"] = 2; }), "p.json: format: this station reads format 1 only");
  EXPECT_EQ(refusal([](auto& j) { j["calibration"]["seed"] = "fixed"; }),
            "p.json: calibration.seed_value: required with seed \"fixed\" (an unsigned integer)");
  EXPECT_EQ(refusal([](auto& j) { j["swing"]["headings"] = {0, 90, 180}; }),
            "p.json: swing.headings: at least 5 headings (the five deviation coefficients), or [] for no swing");
  EXPECT_EQ(refusal([](auto& j) { j["swing"]["headings"] = {0, 90, 180, 270, 360}; }),
            "p.json: swing.headings: every heading must be a number in [0, 360)");
  EXPECT_EQ(refusal([](auto& j) { j["limits"]["field_ut"] = {70, 30}; }),
            "p.json: limits.field_ut: must be [min, max] with 0 <= min < max");
  EXPECT_EQ(refusal([](auto& j) { j["swing"]["average"] = 0; }),
            "p.json: swing.average: must be between 1 and 100000 (is 0)");
  EXPECT_EQ(refusal([](auto& j) { j["swing"]["average"] = 10.5; }), "p.json: swing.average: must be a whole number");
  EXPECT_EQ(refusal([](auto& j) { j["gates"] = 1; }), "p.json: gates: must be an object");
  EXPECT_EQ(refusal([](auto& j) { j["scan"]["required"] = "yes"; }), "p.json: scan.required: must be true or false");
}

// limits.wmm: the model's field at the place and date (NOAA's test point 2025.0, 80 N 0 E, sea
// level: F 55178.5 nT, I 83.21 deg), the tolerance, and every bad entry named.
TEST(Profile, TheWmmLimitTakesTheModelsFieldAtThePlace) {
  nlohmann::json j = example();
  j["limits"]["wmm"] = {{"location", "80,0"}, {"date", "2025.0"}, {"field_tolerance_percent", 5},
                        {"dip_tolerance_deg", 1.5}};
  const Profile p = parse_profile(j.dump(2), "p.json");
  EXPECT_EQ(p.wmm_location, "80,0");
  EXPECT_NEAR(p.wmm_field_ut, 55.1785, 0.00005);
  EXPECT_NEAR(p.wmm_inclination_deg, 83.21, 0.005);
  EXPECT_DOUBLE_EQ(p.wmm_field_tolerance_percent, 5);
  EXPECT_DOUBLE_EQ(p.wmm_dip_tolerance_deg, 1.5);
  EXPECT_EQ(load_profile(kExample).wmm_field_ut, 0.0);  // no place: no such limit
  const auto wmm = [](nlohmann::json w) { return refusal([&](auto& j) { j["limits"]["wmm"] = w; }); };
  EXPECT_EQ(wmm({{"location", "80,0"}, {"date", "2031-01-01"}}).rfind("p.json: limits.wmm.location or date: ", 0), 0u);
  EXPECT_EQ(wmm({{"location", "95,0"}}).rfind("p.json: limits.wmm.location: ", 0), 0u);
  EXPECT_EQ(wmm({{"field_tolerance_percent", 5}}),
            "p.json: limits.wmm.location: required with field_tolerance_percent");
  EXPECT_EQ(wmm({{"dip_tolerance_deg", 2}}),
            "p.json: limits.wmm.location: required with dip_tolerance_deg");
  EXPECT_EQ(wmm({{"location", "80,0"}, {"dip_tolerance_deg", -1}}),
            "p.json: limits.wmm.dip_tolerance_deg: must be between 0 and 90 (is -1)");
  EXPECT_EQ(wmm({{"location", "80,0"}, {"field_tolerance_percent", 101}}),
            "p.json: limits.wmm.field_tolerance_percent: must be between 0 and 100 (is 101)");
  EXPECT_EQ(wmm({{"place", "80,0"}}), "p.json: limits.wmm.place: unknown field (a typo?)");
}

TEST(Profile, NotJsonOrMissingFileIsNamed) {
  EXPECT_THROW(parse_profile("{\"format\": 1,", "bad.json"), ahrs::Error);
  try {
    parse_profile("{\"format\": 1,", "bad.json");
  } catch (const ahrs::Error& e) {
    EXPECT_EQ(e.fault(), ahrs::Fault::input);
    EXPECT_EQ(std::string(e.what()).rfind("bad.json: not JSON", 0), 0u) << e.what();
  }
  try {
    load_profile("/nonexistent/p.json");
    FAIL() << "accepted a missing file";
  } catch (const ahrs::Error& e) {
    EXPECT_EQ(e.fault(), ahrs::Fault::input);
    EXPECT_STREQ(e.what(), "/nonexistent/p.json: cannot be read (missing or not readable)");
  }
}

TEST(Profile, SeedPolicies) {
  Profile p = load_profile(kExample);
  const auto a = seed_for(p, "EMU0001"), b = seed_for(p, "EMU0002");
  ASSERT_TRUE(a && b);
  EXPECT_EQ(*a, *seed_for(p, "EMU0001"));  // the same unit, the same seed
  EXPECT_NE(*a, *b);
  EXPECT_LE(*a, 0xffffffffull);
  p.seed_policy = "random";
  EXPECT_FALSE(seed_for(p, "EMU0001"));
  p.seed_policy = "fixed";
  p.seed = 42;
  EXPECT_EQ(*seed_for(p, "EMU0001"), 42u);
}

}  // namespace
}  // namespace ahrs::station
