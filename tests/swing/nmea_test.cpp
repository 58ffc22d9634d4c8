#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "ahrs/swing/nmea.hpp"
#include "sentences.hpp"

using namespace ahrs::swing;

using ahrs::swing::test::with_checksum;

TEST(Nmea, ParsesHdmHdtHdgFromSeveralTalkers) {
  std::string why;
  auto m = parse_nmea(with_checksum("HCHDM,123.4,M"), &why);
  ASSERT_TRUE(m) << why;
  EXPECT_EQ(m->talker, "HC");
  EXPECT_DOUBLE_EQ(m->degrees, 123.4);
  EXPECT_FALSE(m->is_true);
  auto t = parse_nmea(with_checksum("HEHDT,10.0,T"), &why);
  ASSERT_TRUE(t) << why;
  EXPECT_TRUE(t->is_true);
  EXPECT_EQ(t->talker, "HE");
  // HDG: sensor heading 100.0, deviation 2.5 W -> magnetic 97.5.
  auto g = parse_nmea(with_checksum("HCHDG,100.0,2.5,W,4.0,E"), &why);
  ASSERT_TRUE(g) << why;
  EXPECT_DOUBLE_EQ(g->degrees, 97.5);
  auto g2 = parse_nmea(with_checksum("HCHDG,359.0,2.0,E,,"), &why);
  ASSERT_TRUE(g2) << why;
  EXPECT_DOUBLE_EQ(g2->degrees, 1.0);
  // Literal sentences whose checksums were computed outside this code (Python, XOR of the bytes
  // between '$' and '*'), lower-case hex accepted too.
  auto known = parse_nmea("$HCHDM,238.5,M*25", &why);
  ASSERT_TRUE(known) << why;
  EXPECT_DOUBLE_EQ(known->degrees, 238.5);
  EXPECT_TRUE(parse_nmea("$HEHDT,271.1,T*2a", &why)) << why;
  EXPECT_FALSE(parse_nmea("$HCHDM,238.5,M*2A", &why));
}

TEST(Nmea, RejectsBadChecksumTruncatedAndOverlong) {
  std::string why;
  std::string s = with_checksum("HCHDM,123.4,M");
  s[s.size() - 1] = s[s.size() - 1] == '0' ? '1' : '0';
  EXPECT_FALSE(parse_nmea(s, &why));
  EXPECT_NE(why.find("checksum"), std::string::npos);
  EXPECT_FALSE(parse_nmea("$HCHDM,123.4,M", &why));  // no checksum
  EXPECT_FALSE(parse_nmea("$HCHDM,12", &why));       // truncated
  EXPECT_FALSE(parse_nmea("HCHDM,123.4,M*00", &why));
  const std::string longbody = "HCHDM,123.4,M," + std::string(80, '0');
  EXPECT_FALSE(parse_nmea(with_checksum(longbody), &why));
  EXPECT_NE(why.find("82"), std::string::npos);
  EXPECT_FALSE(parse_nmea(with_checksum("GPGGA,1,2,3"), &why));  // not a heading
  EXPECT_FALSE(parse_nmea(with_checksum("HCHDM,361.0,M"), &why));
  EXPECT_FALSE(parse_nmea(with_checksum("HCHDM,abc,M"), &why));
  EXPECT_FALSE(parse_nmea(with_checksum("HCHDM,12.0,T"), &why));  // wrong indicator
}

TEST(Nmea, TrueHeadingNeedsDeclination) {
  std::string why;
  const auto t = parse_nmea(with_checksum("HEHDT,10.0,T"), &why);
  ASSERT_TRUE(t);
  EXPECT_FALSE(magnetic_heading(*t, std::nullopt, &why));
  EXPECT_NE(why.find("--declination"), std::string::npos);
  // Declination 12° E: magnetic = true - 12 = 358.
  EXPECT_DOUBLE_EQ(*magnetic_heading(*t, 12.0, &why), 358.0);
  const auto m = parse_nmea(with_checksum("HCHDM,5.0,M"), &why);
  EXPECT_DOUBLE_EQ(*magnetic_heading(*m, std::nullopt, &why), 5.0);
}

TEST(Nmea, LineReaderSplitsDropsOverlongAndResyncsOnDollar) {
  NmeaLineReader r;
  std::vector<std::string> lines;
  auto feed = [&](const std::string& bytes) {
    for (char c : bytes)
      if (auto l = r.feed(c)) lines.push_back(*l);
  };
  feed("$HCHDM,1.0,M*00\r\n$HCHD");        // one whole line, one cut short...
  feed("$HCHDM,2.0,M*00\n");               // ...and the next '$' starts afresh
  feed(std::string(100, 'x') + "\r\n");    // overlong: dropped
  feed("$HCHDM,3.0,M*00\r\n");
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "$HCHDM,1.0,M*00");
  EXPECT_EQ(lines[1], "$HCHDM,2.0,M*00");
  EXPECT_EQ(lines[2], "$HCHDM,3.0,M*00");
  EXPECT_EQ(r.overlong(), 1u);
}
