// `$HCHDG,10.0,1000,W,,*25` gave a heading of -270: the deviation was not range-checked and
// the wrap used fmod, which keeps the sign. Every field of every sentence is checked now: the
// sentences of rejected.txt (valid checksums, one bad field each) are refused with a reason,
// those of accepted.txt give the heading written beside them, always in [0, 360).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "ahrs/swing/nmea.hpp"

namespace {

using ahrs::swing::parse_nmea;

TEST(Regress005, TheReportedSentenceIsRefused) {
  std::string why;
  EXPECT_FALSE(parse_nmea("$HCHDG,10.0,1000,W,,*25", &why));
  EXPECT_NE(why.find("deviation"), std::string::npos) << why;
}

TEST(Regress005, EveryMalformedFieldIsRefused) {
  std::ifstream in(REGRESS_DIR "/rejected.txt");
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    std::string why;
    const auto h = parse_nmea(line, &why);
    EXPECT_FALSE(h) << line << " gave " << h->degrees;
    EXPECT_FALSE(why.empty()) << line;
    ++n;
  }
  EXPECT_EQ(n, 20);
}

TEST(Regress005, GoodSentencesGiveHeadingsInRange) {
  std::ifstream in(REGRESS_DIR "/accepted.txt");
  std::string sentence;
  double expected = 0;
  int n = 0;
  while (in >> sentence >> expected) {
    std::string why;
    const auto h = parse_nmea(sentence, &why);
    ASSERT_TRUE(h) << sentence << ": " << why;
    EXPECT_NEAR(h->degrees, expected, 1e-9) << sentence;
    EXPECT_GE(h->degrees, 0.0);
    EXPECT_LT(h->degrees, 360.0);
    const auto m = ahrs::swing::magnetic_heading(*h, -0.1, &why);
    ASSERT_TRUE(m) << why;
    EXPECT_GE(*m, 0.0);
    EXPECT_LT(*m, 360.0);
    ++n;
  }
  EXPECT_EQ(n, 6);
}

}  // namespace
