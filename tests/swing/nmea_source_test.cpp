// swing::NmeaSource, the live reference compass, fed bytes as its port delivers them: headings
// arrive with their time, split anywhere; a corrupt sentence is counted and named; HDT without a
// declination ends the source with an error naming the port and the sentence; only the newest
// kMaxReadings are kept; a port that cannot be opened is refused with its path.
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <cstdio>
#include <string>

#include "ahrs/swing/nmea_source.hpp"
#include "sentences.hpp"

using ahrs::swing::NmeaSource;
using ahrs::swing::test::sentence;

namespace {

struct NmeaSourceTest : ::testing::Test {
  boost::asio::io_context io;
  NmeaSource::Clock::time_point t0 = NmeaSource::Clock::now();
  void feed(NmeaSource& s, const std::string& bytes, int ms) {
    s.feed(bytes.data(), bytes.size(), t0 + std::chrono::milliseconds(ms));
  }
};

TEST_F(NmeaSourceTest, HeadingsArriveWithTheirTimeWhereverTheBytesSplit) {
  NmeaSource s(io.get_executor(), "/dev/ttyNMEA", std::nullopt);
  const std::string a = sentence("HCHDM,123.4,M");
  feed(s, a.substr(0, 7), 0);
  EXPECT_TRUE(s.readings().empty());
  feed(s, a.substr(7) + sentence("HCHDG,100.0,2.5,W,,"), 500);
  ASSERT_EQ(s.readings().size(), 2u);
  EXPECT_DOUBLE_EQ(s.readings()[0].magnetic_deg, 123.4);
  EXPECT_EQ(s.readings()[0].at, t0 + std::chrono::milliseconds(500));
  EXPECT_DOUBLE_EQ(s.readings()[1].magnetic_deg, 97.5);
  EXPECT_EQ(s.good(), 2u);
  EXPECT_EQ(s.sentence(), "HCHDG");
  EXPECT_EQ(s.error(), "");
  EXPECT_EQ(s.rejected_text(), "");
}

TEST_F(NmeaSourceTest, ACorruptSentenceIsCountedAndNamedNotFatal) {
  NmeaSource s(io.get_executor(), "/dev/ttyNMEA", std::nullopt);
  std::string bad = sentence("HCHDM,123.4,M");
  bad[8] = '9';  // the checksum no longer matches
  feed(s, bad + sentence("HCHDM,10.0,M"), 0);
  EXPECT_EQ(s.bad(), 1u);
  EXPECT_EQ(s.good(), 1u);
  EXPECT_FALSE(s.ended());
  EXPECT_NE(s.rejected_text().find("1 rejected: "), std::string::npos) << s.rejected_text();
  EXPECT_NE(s.rejected_text().find("checksum"), std::string::npos) << s.rejected_text();
}

TEST_F(NmeaSourceTest, TrueHeadingWithoutADeclinationEndsTheSource) {
  NmeaSource s(io.get_executor(), "/dev/ttyNMEA", std::nullopt);
  feed(s, sentence("HEHDT,10.0,T") + sentence("HCHDM,10.0,M"), 0);
  EXPECT_TRUE(s.ended());
  EXPECT_EQ(s.good(), 0u);  // nothing after the fatal sentence is taken
  EXPECT_EQ(s.error().rfind("nmea /dev/ttyNMEA: HEHDT: ", 0), 0u) << s.error();
  NmeaSource with(io.get_executor(), "/dev/ttyNMEA", 4.0);  // declination 4° E
  feed(with, sentence("HEHDT,10.0,T"), 0);
  ASSERT_EQ(with.readings().size(), 1u);
  EXPECT_DOUBLE_EQ(with.readings()[0].magnetic_deg, 6.0);
}

TEST_F(NmeaSourceTest, OnlyTheNewestReadingsAreKept) {
  NmeaSource s(io.get_executor(), "/dev/ttyNMEA", std::nullopt);
  const std::string one = sentence("HCHDM,1.0,M"), two = sentence("HCHDM,2.0,M");
  for (std::size_t i = 0; i < NmeaSource::kMaxReadings; ++i) feed(s, one, 0);
  feed(s, two, 1);
  EXPECT_EQ(s.readings().size(), NmeaSource::kMaxReadings);
  EXPECT_DOUBLE_EQ(s.readings().front().magnetic_deg, 1.0);
  EXPECT_DOUBLE_EQ(s.readings().back().magnetic_deg, 2.0);
  EXPECT_EQ(s.good(), NmeaSource::kMaxReadings + 1);
}

TEST_F(NmeaSourceTest, APortThatCannotBeOpenedIsRefusedWithItsPath) {
  std::string error;
  EXPECT_EQ(NmeaSource::start(io.get_executor(), "/nonexistent/ttyNMEA", std::nullopt, error),
            nullptr);
  EXPECT_EQ(error.rfind("nmea /nonexistent/ttyNMEA: cannot open: ", 0), 0u) << error;
}

}  // namespace
