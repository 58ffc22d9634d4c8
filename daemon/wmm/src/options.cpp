// The command-line forms of a location and a date, shared by magcal, ahrsctl and ahrs-emu.
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <vector>

#include "ahrs/wmm/wmm.hpp"

namespace ahrs::wmm {
namespace {

bool leap(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

int days_in_month(int y, int m) {
  static constexpr int kDays[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return m == 2 && leap(y) ? 29 : kDays[m - 1];
}

// A whole decimal number, or nullopt-like failure through ok.
double number(const std::string& s, bool& ok) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  ok = !s.empty() && end == s.c_str() + s.size() && errno == 0 && std::isfinite(v);
  return v;
}

}  // namespace

double decimal_year(int year, int month, int day) {
  if (month < 1 || month > 12 || day < 1 || day > days_in_month(year, month))
    throw Error(Fault::input, "date " + std::to_string(year) + "-" + std::to_string(month) + "-" +
                                  std::to_string(day) + " is not a calendar date");
  int doy = day;
  for (int m = 1; m < month; ++m) doy += days_in_month(year, m);
  return year + (doy - 1) / (leap(year) ? 366.0 : 365.0);
}

Location parse_location(const std::string& text) {
  std::vector<std::string> parts(1);
  for (char c : text) {
    if (c == ',')
      parts.emplace_back();
    else
      parts.back() += c;
  }
  const std::string form = "location '" + text + "': expected LAT,LON[,HEIGHT] (degrees north, "
                           "degrees east, metres above the WGS-84 ellipsoid)";
  if (parts.size() < 2 || parts.size() > 3) throw Error(Fault::input, form);
  double v[3] = {0.0, 0.0, 0.0};
  for (std::size_t i = 0; i < parts.size(); ++i) {
    bool ok = false;
    v[i] = number(parts[i], ok);
    if (!ok) throw Error(Fault::input, form);
  }
  if (std::fabs(v[0]) > 90.0)
    throw Error(Fault::input, "location '" + text + "': latitude must be in [-90, 90] degrees");
  if (std::fabs(v[1]) > 360.0)
    throw Error(Fault::input, "location '" + text + "': longitude must be in [-360, 360] degrees");
  return Location{v[0], v[1], v[2] / 1000.0};
}

double parse_date(const std::string& text) {
  if (text.empty() || text == "today") {
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    gmtime_r(&now, &utc);
    return decimal_year(utc.tm_year + 1900, utc.tm_mon + 1, utc.tm_mday);
  }
  int y = 0, m = 0, d = 0;
  char tail = 0;
  if (text.size() == 10 && std::sscanf(text.c_str(), "%4d-%2d-%2d%c", &y, &m, &d, &tail) == 3)
    return decimal_year(y, m, d);
  bool ok = false;
  const double v = number(text, ok);
  if (!ok || v < 1000.0 || v > 9999.0)
    throw Error(Fault::input, "date '" + text +
                                  "': expected YYYY-MM-DD, a decimal year such as 2027.5, "
                                  "or today");
  return v;
}

}  // namespace ahrs::wmm
