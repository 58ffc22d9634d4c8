// magcal's CSV errors: a 10 MB field was echoed whole (a 10,000,061-byte stderr line); a NUL
// byte cut the message short; one 1e300 among normal values, and a whole file scaled by
// 1e-300, were "all samples are (nearly) identical" (the variance overflowed, or underflowed
// to 0); 1e-400, which reads as 0, was "not a finite number".
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "ahrs/error.hpp"
#include "ahrs/hostcal/csv.hpp"

namespace {

using ahrs::hostcal::read_csv;

std::string error_of(const std::string& path) {
  try {
    read_csv(path);
  } catch (const ahrs::Error& e) {
    return e.what();
  }
  return "";
}

std::string error_of_text(const std::string& text) {
  std::istringstream in(text);
  try {
    ahrs::hostcal::parse_csv(in, "mem.csv");
  } catch (const ahrs::Error& e) {
    return e.what();
  }
  return "";
}

TEST(Regress006, HugeFieldIsCutWithANote) {
  const std::string field(10'000'000, '7');
  const std::string msg = error_of_text("mx,my,mz\n1,2," + field + "x\n");
  ASSERT_FALSE(msg.empty());
  EXPECT_LT(msg.size(), 200u) << msg.substr(0, 300);
  EXPECT_NE(msg.find("10000001 bytes"), std::string::npos) << msg;
  EXPECT_NE(msg.find("mem.csv:2"), std::string::npos) << msg;
}

TEST(Regress006, NulByteIsShownNotTruncating) {
  const std::string msg = error_of(REGRESS_DIR "/nul_byte.csv");
  ASSERT_FALSE(msg.empty());
  EXPECT_EQ(msg.find('\0'), std::string::npos);
  EXPECT_NE(msg.find("5\\x00 tail"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a number"), std::string::npos) << msg;
}

TEST(Regress006, OneHugeValueIsNamedAsAnOutlier) {
  const std::string msg = error_of(REGRESS_DIR "/outlier_1e300.csv");
  EXPECT_EQ(msg.find("identical"), std::string::npos) << msg;
  EXPECT_NE(msg.find("outlier_1e300.csv:59"), std::string::npos) << msg;  // row 57 + header
  EXPECT_NE(msg.find("median"), std::string::npos) << msg;
}

TEST(Regress006, TinyScaleIsNotIdentical) {
  EXPECT_EQ(error_of(REGRESS_DIR "/scaled_1e-300.csv"), "");
}

TEST(Regress006, UnderflowReadsAsZero) {
  const auto r = read_csv(REGRESS_DIR "/underflow_1e-400.csv");
  ASSERT_GT(r.mag.size(), 3u);
  EXPECT_EQ(r.mag[3][0], 0.0);
  const std::string msg = error_of_text("mx,my,mz\n1e999,2,3\n");
  EXPECT_NE(msg.find("beyond the range"), std::string::npos) << msg;
}

}  // namespace
