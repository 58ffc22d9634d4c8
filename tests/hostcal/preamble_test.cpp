// The CSV preamble: the units and count scales every CSV ahrsbench writes declares in '#' lines
// before the header, and what reading and to_dataset make of them.
#include <gtest/gtest.h>

#include <memory>
#include <sstream>
#include <string>

#include "ahrs/error.hpp"
#include "ahrs/hostcal/csv.hpp"
#include "ahrs/hostcal/dataset.hpp"

namespace {

using ahrs::hostcal::parse_csv;
using ahrs::hostcal::Recording;

// Twelve integer magnetometer points well spread over a sphere, with an accelerometer of 1 g
// along z in counts of 1/4096 g.
std::string body() {
  const char* mag[] = {"100,-50,700",  "600,-50,200",   "100,450,200",   "-400,-50,200",
                       "100,-550,200", "100,-50,-300",  "389,239,608",   "-189,-339,608",
                       "389,-339,-208", "-189,239,-208", "454,304,200",  "-254,-404,200"};
  std::string s = "mx,my,mz,ax,ay,az\n";
  for (const char* m : mag) s += std::string(m) + ",0,0,4096\n";
  return s;
}

Recording parse(const std::string& text) {
  std::istringstream in(text);
  return parse_csv(in, "p.csv");
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const ahrs::Error& e) {
    return e.what();
  }
  return "";
}

TEST(CsvPreamble, CountsOfAScaleAreReadInTheUnitAndKeptAsTheSensorsCounts) {
  const Recording r = parse("# a comment, with mx,my,mz in it\n"
                            "# mag: counts of 0.15 uT\n# acc: counts of 0.000244140625 g\n" +
                            body());
  EXPECT_EQ(r.mag_unit, "uT");
  EXPECT_EQ(r.acc_unit, "g");
  EXPECT_EQ(r.header_line, 4u);  // the comment naming columns is not the header
  ASSERT_EQ(r.mag.size(), 12u);
  EXPECT_DOUBLE_EQ(r.mag[0][2], 700 * 0.15);
  EXPECT_DOUBLE_EQ(r.acc[0][2], 1.0);  // in g: what the accelerometer term needs
  // to_dataset takes the declared counts: the file's integers, with the file's scale as float.
  auto d = std::make_unique<ahrs::core::Dataset>();
  const ahrs::hostcal::DatasetInfo info = ahrs::hostcal::to_dataset(r, *d);
  EXPECT_EQ(d->mag_scale, 0.15f);
  EXPECT_EQ(d->acc_scale, 0.000244140625f);
  EXPECT_EQ(d->samples[0].mag[2], 700);
  EXPECT_EQ(d->samples[11].mag[1], -404);
  EXPECT_EQ(d->samples[0].acc[2], 4096);
  EXPECT_EQ(info.mag_unit, static_cast<double>(0.15f));
}

TEST(CsvPreamble, ValuesInTheUnitWithTheirCountAreRequantisedOnIt) {
  // As ahrsctl stream writes them: µT values that are counts of 0.15 µT.
  std::string text = "# mag: uT (counts of 0.15 uT)\n# acc: g (counts of 0.5 g)\nmx,my,mz,ax,ay,az\n";
  const int counts[12][3] = {{100, -50, 700},   {600, -50, 200},   {100, 450, 200},
                             {-400, -50, 200},  {100, -550, 200},  {100, -50, -300},
                             {389, 239, 608},   {-189, -339, 608}, {389, -339, -208},
                             {-189, 239, -208}, {454, 304, 200},   {-254, -404, 200}};
  char line[128];
  for (const auto& c : counts) {
    std::snprintf(line, sizeof line, "%.9g,%.9g,%.9g,0,0,1\n", c[0] * static_cast<double>(0.15f),
                  c[1] * static_cast<double>(0.15f), c[2] * static_cast<double>(0.15f));
    text += line;
  }
  const Recording r = parse(text);
  EXPECT_EQ(r.mag_unit, "uT");
  auto d = std::make_unique<ahrs::core::Dataset>();
  ahrs::hostcal::to_dataset(r, *d);
  EXPECT_EQ(d->mag_scale, 0.15f);
  for (int i = 0; i < 12; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(d->samples[i].mag[k], counts[i][k]) << i << "," << k;
  EXPECT_EQ(d->samples[0].acc[2], 2);  // 1 g in counts of 0.5 g
}

TEST(CsvPreamble, NoneDropsTheGroupAndPlainUnitsAreRecorded) {
  const Recording r = parse("# mag: gauss\n# acc: none\n" + body());
  EXPECT_FALSE(r.has_acc);
  EXPECT_TRUE(r.acc.empty());
  EXPECT_EQ(r.mag_unit, "gauss");
  EXPECT_DOUBLE_EQ(r.mag[0][2], 700.0);  // a unit without a count leaves the values as they are
}

TEST(CsvPreamble, BadDeclarationsNameFileLineAndWhatIsWrong) {
  EXPECT_EQ(error_of("# mag: counts of zero uT\n" + body()),
            "p.csv:1: preamble: mag: count scale 'zero' is not a positive number");
  EXPECT_EQ(error_of("#\n# acc: m/s2\n" + body()),
            "p.csv:2: preamble: acc: unit 'm/s2': the accelerometer must be in g");
  EXPECT_NE(error_of("# mag: uT (counts of 0.1 nT)\n" + body()).find("p.csv:1: preamble: mag: "),
            std::string::npos);
  EXPECT_NE(error_of("# mag: none\n" + body()).find("the magnetometer is needed"),
            std::string::npos);
  EXPECT_NE(error_of("# gyro: counts of\n" + body()).find("p.csv:1: preamble: gyro: expected"),
            std::string::npos);
}

}  // namespace
