// The project's truth JSON: values for the paper preset, the schema, reading errors, atomic writes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "ahrs/error.hpp"
#include "ahrs/hostcal/truth.hpp"

namespace {

using namespace ahrs::hostcal;
namespace fs = std::filesystem;

const Mat3d kPaperK{Vec3d{0.2, 0, 0}, Vec3d{0, 0.2, 0}, Vec3d{0, 0, 0.2}};

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("truth_test_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir / name;
}

TEST(HostcalTruth, PaperPresetCorrectionIsASixthAndFiveTwelfths) {
  const Truth t = truth_from_distortion(kPaperK, {0.5, 0.5, 0.5}, 1.0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(t.correction.bias[i], 5.0 / 12.0, 1e-15);
    EXPECT_NEAR(t.correction_normalised.bias[i], 5.0 / 12.0, 1e-15);
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(t.correction.K[i][j], i == j ? 1.0 / 6.0 : 0.0, 1e-15);
      EXPECT_NEAR(t.correction_normalised.K[i][j], i == j ? 1.0 / 6.0 : 0.0, 1e-15);
    }
  }
  EXPECT_EQ(t.field_strength, 1.0);
}

TEST(HostcalTruth, ScaledFieldKeepsTheNormalisedCorrection) {
  // D = 48·(I + K)·X̂ + 24: in µT the gain of the correction shrinks by 48, the bias stays.
  const Truth t = truth_from_distortion(kPaperK, {24, 24, 24}, 48.0);
  EXPECT_EQ(t.field_strength, 48.0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(t.correction.bias[i], 5.0 / 12.0, 1e-14);
    EXPECT_NEAR(t.correction_normalised.K[i][i], 1.0 / 6.0, 1e-15);
    EXPECT_NEAR(1.0 - t.correction.K[i][i], (5.0 / 6.0) / 48.0, 1e-15);
  }
}

TEST(HostcalTruth, RejectsDistortionsWithoutACorrection) {
  EXPECT_THROW(truth_from_distortion(Mat3d{Vec3d{0, 0.1, 0}, Vec3d{}, Vec3d{}}, {}, 1.0),
               ahrs::Error);
  EXPECT_THROW(truth_from_distortion(Mat3d{Vec3d{-1.0, 0, 0}, Vec3d{}, Vec3d{}}, {}, 1.0),
               ahrs::Error);
  EXPECT_THROW(truth_from_distortion(kPaperK, {}, 0.0), ahrs::Error);
}

TEST(HostcalTruth, JsonSchemaAndRoundTrip) {
  Truth t = truth_from_distortion(Mat3d{Vec3d{0.1, 0, 0}, Vec3d{0.02, -0.05, 0}, Vec3d{0.03, 0.01, 0.2}},
                                  {100, -200, 300}, 2000.0);
  t.preset = "custom";
  t.seed = 42;
  t.samples = 1000;
  t.noise_sigma = 48.0;
  t.unit = "counts";
  const auto j = truth_to_json(t);
  // The field names every tool relies on.
  EXPECT_EQ(j["field"]["strength"], 2000.0);
  EXPECT_EQ(j["field"]["unit"], "counts");
  EXPECT_EQ(j["distortion"]["K"][1][0], 0.02);
  EXPECT_EQ(j["distortion"]["bias"][2], 300.0);
  EXPECT_EQ(j["distortion"]["scale"], 2000.0);
  EXPECT_EQ(j["correction"]["K"][0][1], 0.0);
  EXPECT_EQ(j["correction_normalised"]["bias"].size(), 3u);
  EXPECT_EQ(j["noise_sigma"], 48.0);
  EXPECT_EQ(j["samples"], 1000);
  EXPECT_EQ(j["seed"], 42);
  EXPECT_EQ(j["preset"], "custom");

  const fs::path p = scratch("t.json");
  write_truth(p.string(), t);
  const Truth back = read_truth(p.string());
  EXPECT_EQ(back.seed, 42u);
  EXPECT_EQ(back.unit, "counts");
  EXPECT_EQ(back.distortion_K, t.distortion_K);
  EXPECT_EQ(back.correction.K, t.correction.K);
  EXPECT_EQ(back.correction.bias, t.correction.bias);
  EXPECT_EQ(back.correction_normalised.K, t.correction_normalised.K);
  // Atomic write: nothing but the target is left in the directory.
  int files = 0;
  for (const auto& e : fs::directory_iterator(p.parent_path())) files += e.path() == p ? 1 : 100;
  EXPECT_EQ(files, 1);
  fs::remove_all(p.parent_path());
}

std::string read_error(const std::string& text) {
  const fs::path p = scratch("bad.json");
  std::ofstream(p) << text;
  std::string message;
  try {
    read_truth(p.string());
  } catch (const ahrs::Error& e) {
    message = e.what();
  }
  fs::remove_all(p.parent_path());
  const std::string prefix = p.string() + ": ";
  return message.rfind(prefix, 0) == 0 ? message.substr(prefix.size()) : "unexpected: " + message;
}

TEST(HostcalTruth, ReadErrorsNameTheField) {
  auto j = truth_to_json(truth_from_distortion(kPaperK, {0.5, 0.5, 0.5}, 1.0));
  j["preset"] = "paper";
  auto missing = j;
  missing["correction"].erase("bias");
  EXPECT_EQ(read_error(missing.dump()), "field correction.bias: missing");
  auto shape = j;
  shape["distortion"]["K"][2] = {1, 2};
  EXPECT_EQ(read_error(shape.dump()), "field distortion.K[2]: expected an array of 3 numbers");
  auto type = j;
  type["field"]["strength"] = "strong";
  EXPECT_EQ(read_error(type.dump()), "field field.strength: expected a number");
  auto zero = j;
  zero["field"]["strength"] = 0;
  EXPECT_EQ(read_error(zero.dump()), "field field.strength: expected a positive number");
  EXPECT_EQ(read_error("[1, 2]"), "field (top level): expected an object");
  const std::string syntax = read_error("{\n  \"preset\": \"paper\",\n  oops\n}");
  EXPECT_EQ(syntax.rfind("not valid JSON: parse error at line 3, column", 0), 0u) << syntax;
}

TEST(HostcalTruth, UnwritablePathIsAnErrorNamingIt) {
  try {
    write_truth("/nonexistent/dir/t.json", truth_from_distortion(kPaperK, {}, 1.0));
    FAIL() << "no error";
  } catch (const ahrs::Error& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/dir/t.json: cannot write: No such file or directory");
  }
}

}  // namespace
