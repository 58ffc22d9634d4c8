// WMM2025 reproduces every one of NOAA's published test points (daemon/wmm/data/test_values.csv)
// to half their last printed digit (0.05 nT, 0.005°), refuses dates outside 2025.0-2030.0 and
// positions it does not cover, and reads the command-line forms of a location and a date.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "ahrs/wmm/wmm.hpp"

namespace {

using ahrs::Error;
using ahrs::wmm::Location;
using ahrs::wmm::Model;

std::string data_file(const std::string& name) {
  return std::string(AHRS_SOURCE_DIR) + "/daemon/wmm/data/" + name;
}

std::vector<std::vector<double>> test_points() {
  std::ifstream in(data_file("test_values.csv"));
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) row.push_back(std::stod(cell));
    if (row.size() == 11) rows.push_back(row);
  }
  return rows;
}

TEST(Wmm, ReproducesEveryNoaaTestPointToHalfItsLastDigit) {
  const auto rows = test_points();
  ASSERT_EQ(rows.size(), 12u);
  const Model& m = Model::wmm2025();
  EXPECT_EQ(m.name(), "WMM-2025");
  for (const auto& r : rows) {
    const ahrs::wmm::Field f = m.at(Location{r[2], r[3], r[1]}, r[0]);
    const std::string at = "year " + std::to_string(r[0]) + " h " + std::to_string(r[1]) +
                           " lat " + std::to_string(r[2]) + " lon " + std::to_string(r[3]);
    EXPECT_NEAR(f.x_nt, r[4], 0.05) << at;
    EXPECT_NEAR(f.y_nt, r[5], 0.05) << at;
    EXPECT_NEAR(f.z_nt, r[6], 0.05) << at;
    EXPECT_NEAR(f.h_nt, r[7], 0.05) << at;
    EXPECT_NEAR(f.f_nt, r[8], 0.05) << at;
    EXPECT_NEAR(f.inclination_deg, r[9], 0.005) << at;
    EXPECT_NEAR(f.declination_deg, r[10], 0.005) << at;
  }
}

// The compiled-in coefficients are the data file's, and a file parses the same.
TEST(Wmm, ParsesTheCoefficientFileAsCompiledIn) {
  std::ifstream in(data_file("WMM.COF"));
  std::stringstream text;
  text << in.rdbuf();
  const Model m = Model::parse(text.str(), "WMM.COF");
  const Location where{48.0, 11.0, 0.5};
  const auto a = m.at(where, 2026.3), b = Model::wmm2025().at(where, 2026.3);
  EXPECT_EQ(a.x_nt, b.x_nt);
  EXPECT_EQ(a.z_nt, b.z_nt);
  EXPECT_EQ(m.epoch(), 2025.0);

  std::string cut = text.str();
  cut.erase(cut.find("\n 12 12"));
  try {
    Model::parse(cut, "short.cof");
    FAIL() << "a file without (12, 12) was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("short.cof: 89 coefficient rows, expected 90"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(Model::parse("", "empty.cof"), Error);
  EXPECT_THROW(Model::parse("2025.0 WMM-2025 x\n  1  0  abc\n", "bad.cof"), Error);
}

std::string error_of(const Location& w, double year) {
  try {
    Model::wmm2025().at(w, year);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Wmm, RefusesDatesOutsideTheValidityAndPositionsItDoesNotCover) {
  const Location ok{45.0, 7.0, 0.0};
  EXPECT_EQ(error_of(ok, 2025.0), "");
  EXPECT_EQ(error_of(ok, 2030.0), "");
  EXPECT_EQ(error_of(ok, 2024.999),
            "date 2024.999 is outside WMM-2025's validity 2025 to 2030 (decimal years)");
  EXPECT_NE(error_of(ok, 2030.01).find("outside WMM-2025's validity"), std::string::npos);
  EXPECT_NE(error_of(ok, NAN).find("outside"), std::string::npos);
  EXPECT_NE(error_of({91.0, 0.0, 0.0}, 2026.0).find("latitude 91"), std::string::npos);
  EXPECT_NE(error_of({90.0, 0.0, 0.0}, 2026.0).find("pole"), std::string::npos);
  EXPECT_NE(error_of({0.0, 400.0, 0.0}, 2026.0).find("longitude 400"), std::string::npos);
  EXPECT_NE(error_of({0.0, 0.0, 900.0}, 2026.0).find("height 900000 m"), std::string::npos);
  EXPECT_NE(error_of({0.0, 0.0, -2.0}, 2026.0).find("height"), std::string::npos);
  // Near (not at) a pole the field stays finite and continuous.
  const auto a = Model::wmm2025().at({89.9999, 0.0, 0.0}, 2026.0);
  const auto b = Model::wmm2025().at({89.999, 0.0, 0.0}, 2026.0);
  EXPECT_TRUE(std::isfinite(a.declination_deg));
  EXPECT_NEAR(a.f_nt, b.f_nt, 1.0);
  // Longitudes east and west name the same meridian.
  const auto e = Model::wmm2025().at({-80.0, 240.0, 0.0}, 2025.0);
  const auto w = Model::wmm2025().at({-80.0, -120.0, 0.0}, 2025.0);
  EXPECT_NEAR(e.declination_deg, w.declination_deg, 1e-9);
}

TEST(WmmOptions, LocationAndDateForms) {
  const Location l = ahrs::wmm::parse_location("52.5,-1.25,120");
  EXPECT_EQ(l.lat_deg, 52.5);
  EXPECT_EQ(l.lon_deg, -1.25);
  EXPECT_DOUBLE_EQ(l.height_km, 0.12);
  EXPECT_EQ(ahrs::wmm::parse_location("10,20").height_km, 0.0);
  for (const char* bad : {"", "52.5", "1,2,3,4", "a,b", "95,0", "0,400", "1,,2"})
    EXPECT_THROW(ahrs::wmm::parse_location(bad), Error) << bad;
  EXPECT_DOUBLE_EQ(ahrs::wmm::parse_date("2027-07-02"), 2027.0 + 182.0 / 365.0);
  EXPECT_DOUBLE_EQ(ahrs::wmm::parse_date("2028-12-31"), 2028.0 + 365.0 / 366.0);  // leap year
  EXPECT_DOUBLE_EQ(ahrs::wmm::parse_date("2027.5"), 2027.5);
  const double today = ahrs::wmm::parse_date("");
  EXPECT_GT(today, 2020.0);
  EXPECT_EQ(today, ahrs::wmm::parse_date("today"));
  for (const char* bad : {"2027-02-30", "2027-13-01", "yesterday", "27.5", "2027-7-2x"})
    EXPECT_THROW(ahrs::wmm::parse_date(bad), Error) << bad;
}

}  // namespace
