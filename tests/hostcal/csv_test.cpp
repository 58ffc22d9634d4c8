// CSV reading: the header rule, recognised and ignored columns, and every bad-input message.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "ahrs/error.hpp"
#include "ahrs/hostcal/csv.hpp"

namespace {

using ahrs::hostcal::parse_csv;
using ahrs::hostcal::Recording;

// Twelve integer points well spread over a sphere of radius 500 around (100, -50, 200).
const char* kRows[] = {"100,-50,700",  "600,-50,200", "100,450,200",  "-400,-50,200",
                       "100,-550,200", "100,-50,-300", "389,239,608", "-189,-339,608",
                       "389,-339,-208", "-189,239,-208", "454,304,200", "-254,-404,200"};

std::string rows(const std::string& sep = "\n") {
  std::string s;
  for (const char* r : kRows) s += std::string(r) + sep;
  return s;
}

Recording parse(const std::string& text, const std::string& name = "t.csv") {
  std::istringstream in(text);
  return parse_csv(in, name);
}

// The ahrs::Error message for text, or "" when it parses.
std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const ahrs::Error& e) {
    return e.what();
  }
  return "";
}

TEST(HostcalCsv, ReadsPlainHeaderAndRows) {
  const Recording r = parse("mx,my,mz\n" + rows());
  EXPECT_EQ(r.source, "t.csv");
  EXPECT_EQ(r.header_line, 1u);
  ASSERT_EQ(r.mag.size(), 12u);
  EXPECT_EQ(r.mag[0], (ahrs::hostcal::Vec3d{100, -50, 700}));
  EXPECT_EQ(r.mag[11], (ahrs::hostcal::Vec3d{-254, -404, 200}));
  EXPECT_EQ(r.line.front(), 2u);
  EXPECT_EQ(r.line.back(), 13u);
  EXPECT_FALSE(r.has_acc || r.has_gyro || r.has_time);
}

TEST(HostcalCsv, SkipsPreambleLikeTheQmcLogger) {
  const Recording r = parse("Fs,50.00\nInitialization time,60\nmx,my,mz\n" + rows());
  EXPECT_EQ(r.header_line, 3u);
  EXPECT_EQ(r.mag.size(), 12u);
  EXPECT_EQ(r.line.front(), 4u);
}

TEST(HostcalCsv, ColumnsInAnyOrderOthersIgnoredCaseAndSpacesTolerated) {
  // Columns mz, extra, MX, " my " with the values permuted accordingly.
  std::string text = "\"mz\", extra , MX, my \n";
  for (const char* row : kRows) {
    std::istringstream f(row);
    std::string x, y, z;
    std::getline(f, x, ',');
    std::getline(f, y, ',');
    std::getline(f, z, ',');
    text += z + ",hello, " + x + " ," + y + "\r\n";
  }
  const Recording r = parse(text);
  ASSERT_EQ(r.mag.size(), 12u);
  EXPECT_EQ(r.mag[6], (ahrs::hostcal::Vec3d{389, 239, 608}));
}

TEST(HostcalCsv, RecognisesAccelerometerGyroAndTime) {
  std::string text = "t_s,ax,ay,az,gx,gy,gz,mx,my,mz\n";
  int k = 0;
  for (const char* row : kRows) text += std::to_string(k++) + ".5,0,0,-1,0.1,0.2,0.3," + row + "\n";
  const Recording r = parse(text);
  ASSERT_TRUE(r.has_acc && r.has_gyro && r.has_time);
  ASSERT_EQ(r.acc.size(), 12u);
  EXPECT_EQ(r.acc[3], (ahrs::hostcal::Vec3d{0, 0, -1}));
  EXPECT_EQ(r.gyro[3], (ahrs::hostcal::Vec3d{0.1, 0.2, 0.3}));
  EXPECT_DOUBLE_EQ(r.t_s[3], 3.5);
  EXPECT_EQ(r.mag[3], (ahrs::hostcal::Vec3d{-400, -50, 200}));
}

TEST(HostcalCsv, BlankLinesSkippedAndNumberFormatsAccepted) {
  std::string text = "\xEF\xBB\xBFmx,my,mz\n\n";  // with a UTF-8 byte order mark
  text += "+1.5e2,-0.25, 3\n\n   \n" + rows();
  const Recording r = parse(text);
  ASSERT_EQ(r.mag.size(), 13u);
  EXPECT_EQ(r.mag[0], (ahrs::hostcal::Vec3d{150, -0.25, 3}));
  EXPECT_EQ(r.line[0], 3u);
  EXPECT_EQ(r.line[1], 6u);
}

TEST(HostcalCsv, EmptyFile) {
  EXPECT_EQ(error_of(""), "t.csv:1: file is empty");
  EXPECT_EQ(error_of("\n  \n"), "t.csv:1: file is empty");
}

TEST(HostcalCsv, NoHeader) {
  EXPECT_EQ(error_of(rows()), "t.csv:1: no header line naming mx, my and mz in 12 lines");
  EXPECT_EQ(error_of("x,y,z\n" + rows()),
            "t.csv:1: no header line naming mx, my and mz in 13 lines");
}

TEST(HostcalCsv, MissingColumn) {
  EXPECT_EQ(error_of("Fs,50\nmx,mz\n" + rows()),
            "t.csv:2: header lacks column 'my' (it needs mx, my and mz)");
  // A header naming only the accelerometer still is the header, and lacks mx.
  EXPECT_EQ(error_of("ax,ay,az\n" + rows()),
            "t.csv:1: header lacks column 'mx' (it needs mx, my and mz)");
  EXPECT_EQ(error_of("mx,my,mz,ax,az\n" + rows()),
            "t.csv:1: header lacks column 'ay' (its group needs all three axes)");
  EXPECT_EQ(error_of("mx,my,mz,MX\n" + rows()), "t.csv:1: column 'mx' appears twice in the header");
}

TEST(HostcalCsv, MissingField) {
  EXPECT_EQ(error_of("mx,my,mz\n1,2,3\n4,5\n" + rows()),
            "t.csv:3: missing field mz (the line has 2 fields)");
}

TEST(HostcalCsv, NonNumeric) {
  EXPECT_EQ(error_of("mx,my,mz\n" + rows() + "1,abc,3\n"),
            "t.csv:14: field my: 'abc' is not a number");
  EXPECT_EQ(error_of("mx,my,mz\n1.5x,2,3\n" + rows()), "t.csv:2: field mx: '1.5x' is not a number");
  EXPECT_EQ(error_of("mx,my,mz\n1,2,\n" + rows()), "t.csv:2: field mz: empty value");
  EXPECT_EQ(error_of("mx,my,mz\n1,2,0x10\n" + rows()), "t.csv:2: field mz: '0x10' is not a number");
}

TEST(HostcalCsv, NonFinite) {
  EXPECT_EQ(error_of("mx,my,mz\n1,2,nan\n" + rows()),
            "t.csv:2: field mz: 'nan' is not a finite number");
  EXPECT_EQ(error_of("mx,my,mz\n" + rows() + "-inf,2,3\n"),
            "t.csv:14: field mx: '-inf' is not a finite number");
  EXPECT_EQ(error_of("mx,my,mz\n1,1e999,3\n" + rows()),
            "t.csv:2: field my: '1e999' is beyond the range of a double (about 1.8e308)");
  // Recognised optional columns are checked too.
  EXPECT_EQ(error_of("mx,my,mz,t_s\n1,2,3,inf\n" + rows()),
            "t.csv:2: field t_s: 'inf' is not a finite number");
}

TEST(HostcalCsv, FewerThanNineSamples) {
  std::string eight;
  for (int i = 0; i < 8; ++i) eight += std::string(kRows[i]) + "\n";
  EXPECT_EQ(error_of("junk\nmx,my,mz\n" + eight),
            "t.csv:3-10: only 8 usable samples; at least 9 are needed");
  EXPECT_EQ(error_of("mx,my,mz\n"), "t.csv:1: only 0 usable samples; at least 9 are needed");
  std::string nine = eight + kRows[8] + "\n";
  EXPECT_EQ(parse("mx,my,mz\n" + nine).mag.size(), 9u);
}

TEST(HostcalCsv, IdenticalAndNearlyIdenticalSamples) {
  std::string same = "mx,my,mz\n";
  for (int i = 0; i < 20; ++i) same += "2000,-300,1200\n";
  EXPECT_EQ(error_of(same),
            "t.csv:2-21: all 20 samples are (nearly) identical; turn the sensor through many "
            "orientations while recording");
  // A sensor lying still: one count of noise around one reading.
  std::string still = "mx,my,mz\n";
  for (int i = 0; i < 20; ++i)
    still += std::to_string(2000 + i % 3 - 1) + ",-300," + std::to_string(1200 + i % 2) + "\n";
  EXPECT_NE(error_of(still).find("(nearly) identical"), std::string::npos);
  std::string zeros = "mx,my,mz\n";
  for (int i = 0; i < 20; ++i) zeros += "0,0,0\n";
  EXPECT_NE(error_of(zeros).find("(nearly) identical"), std::string::npos);
}

TEST(HostcalCsv, LargeHardIronIsNotMistakenForIdentical) {
  // The field's sphere (radius 500) far from the origin (offset 20000): a real rotation.
  std::string text = "mx,my,mz\n";
  for (const char* row : kRows) {
    std::istringstream f(row);
    std::string x;
    std::getline(f, x, ',');
    text += std::to_string(std::stoi(x) + 20000) + (std::string(row).substr(x.size())) + "\n";
  }
  EXPECT_EQ(parse(text).mag.size(), 12u);
}

TEST(HostcalCsv, ReadCsvNamesAMissingFileOrADirectory) {
  try {
    ahrs::hostcal::read_csv("/nonexistent/dir/run.csv");
    FAIL() << "no error";
  } catch (const ahrs::Error& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/dir/run.csv: cannot open: No such file or directory");
  }
  try {
    ahrs::hostcal::read_csv(AHRS_SOURCE_DIR);
    FAIL() << "no error";
  } catch (const ahrs::Error& e) {
    EXPECT_EQ(std::string(e.what()), std::string(AHRS_SOURCE_DIR) + ": cannot open: is a directory");
  }
}

}  // namespace
