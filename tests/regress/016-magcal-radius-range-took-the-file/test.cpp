// magcal fit --radius-range 1 data.csv (the comma and MAX forgotten) took the CSV file as MAX:
// "Could not convert: --radius-range = 1,data.csv", naming neither what was wrong nor the form
// expected. A MIN above MAX was refused only after the whole file had been read.
#include <gtest/gtest.h>

#include <string>

#include "run_magcal.hpp"

namespace {

using magcal_test::run_magcal;
using magcal_test::scratch;

std::string simulated() {
  const std::string csv = (scratch() / "sim.csv").string();
  const magcal_test::Run r = run_magcal({"simulate", "--samples", "600", "--out", csv});
  EXPECT_EQ(r.code, 0) << r.err;
  return csv;
}

TEST(Regress016, AMissingMaxIsNamedAndTheFileIsNotTakenForIt) {
  const std::string csv = simulated();
  const magcal_test::Run r = run_magcal({"fit", "--method", "lm", "--radius-range", "1", csv});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--radius-range"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'1': expected MIN,MAX"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("sim.csv"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
}

TEST(Regress016, BadBoundsAreRefusedBeforeTheFileIsRead) {
  // The file does not exist: the option's error comes first.
  const std::string missing = (scratch() / "missing.csv").string();
  for (const auto& [range, why] :
       {std::pair<std::string, std::string>{"100,15", "MIN must be >= 0 and below MAX"},
        {"-1,5", "MIN must be >= 0 and below MAX"},
        {"1,x", "MAX 'x' is not a number"},
        {",5", "MIN '' is not a number"},
        {"1,2,3", "expected MIN,MAX"},
        {"1,1e39", "MAX '1e39' is out of range"}}) {
    const magcal_test::Run r = run_magcal({"fit", "--radius-range", range, missing});
    EXPECT_EQ(r.code, 2) << range << ": " << r.err;
    EXPECT_NE(r.err.find(why), std::string::npos) << range << ": " << r.err;
  }
}

TEST(Regress016, MinCommaMaxStillSetsTheGate) {
  const std::string csv = simulated();
  // The simulated field is 1 in its own units: a range that excludes it fails the gate (exit 4).
  magcal_test::Run r = run_magcal({"fit", "--method", "lm", "--radius-range", "0.5,2", csv});
  EXPECT_EQ(r.code, 0) << r.err;
  r = run_magcal({"fit", "--method", "lm", "--radius-range", "0.5, 2", csv});  // as typed
  EXPECT_EQ(r.code, 0) << r.err;
  r = run_magcal({"fit", "--method", "lm", "--radius-range", "2,3", csv});
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("field_radius"), std::string::npos) << r.err;
}

}  // namespace
