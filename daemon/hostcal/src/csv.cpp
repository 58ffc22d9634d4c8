#include "ahrs/hostcal/csv.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string_view>
#include <vector>

#include "ahrs/error.hpp"

namespace ahrs::hostcal {
namespace {

// Recognised columns; the index is the column's slot in Columns::index.
constexpr std::string_view kNames[] = {"mx", "my", "mz", "ax", "ay", "az",
                                       "gx", "gy", "gz", "t_s"};
constexpr int kColumnCount = 10;
enum Slot { kMx = 0, kAx = 3, kGx = 6, kT = 9 };

struct Columns {
  int index[kColumnCount];  // field index in a row, -1 when absent
};

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  for (;;) {
    const auto comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

std::string lower_name(std::string_view field) {
  if (field.size() >= 2 && field.front() == '"' && field.back() == '"')
    field = trim(field.substr(1, field.size() - 2));
  std::string s(field);
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

int slot_of(const std::string& name) {
  for (int i = 0; i < kColumnCount; ++i)
    if (kNames[i] == name) return i;
  return -1;
}

std::string where(const std::string& source, uint32_t line) {
  return source + ":" + std::to_string(line) + ": ";
}

// Returns true and fills columns when the line is a header (names a recognised column).
bool parse_header(std::string_view line, const std::string& source, uint32_t number,
                  Columns& columns) {
  std::fill(std::begin(columns.index), std::end(columns.index), -1);
  const auto fields = split(line);
  bool any = false;
  for (std::size_t f = 0; f < fields.size(); ++f) {
    const int slot = slot_of(lower_name(fields[f]));
    if (slot < 0) continue;
    if (columns.index[slot] >= 0)
      throw Error(Fault::input, where(source, number) + "column '" + std::string(kNames[slot]) +
                                    "' appears twice in the header");
    columns.index[slot] = static_cast<int>(f);
    any = true;
  }
  if (!any) return false;
  for (int s = kMx; s < kMx + 3; ++s)
    if (columns.index[s] < 0)
      throw Error(Fault::input, where(source, number) + "header lacks column '" +
                                    std::string(kNames[s]) + "' (it needs mx, my and mz)");
  // A partial accelerometer or gyroscope group is a broken header, not an absent sensor.
  for (int group : {kAx, kGx}) {
    const int present = (columns.index[group] >= 0) + (columns.index[group + 1] >= 0) +
                        (columns.index[group + 2] >= 0);
    if (present != 0 && present != 3)
      for (int s = group; s < group + 3; ++s)
        if (columns.index[s] < 0)
          throw Error(Fault::input, where(source, number) + "header lacks column '" +
                                        std::string(kNames[s]) +
                                        "' (its group needs all three axes)");
  }
  return true;
}

// A field as an error message shows it: at most 40 characters, bytes outside printable ASCII
// as \xHH (a NUL would end the message, a control character garble the terminal), and a note of
// the full length when cut.
std::string quoted(std::string_view text) {
  constexpr std::size_t kShown = 40;
  std::string out = "'";
  for (std::size_t i = 0; i < text.size() && i < kShown; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    }
  }
  out += "'";
  if (text.size() > kShown) out += " (cut: " + std::to_string(text.size()) + " bytes in all)";
  return out;
}

double parse_number(std::string_view text, int slot, const std::string& source,
                    uint32_t number) {
  const std::string field = "field " + std::string(kNames[slot]) + ": ";
  if (text.empty()) throw Error(Fault::input, where(source, number) + field + "empty value");
  std::string_view digits = text;
  if (digits.front() == '+') digits.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (end != digits.data() + digits.size() || ec == std::errc::invalid_argument || digits.empty())
    throw Error(Fault::input, where(source, number) + field + quoted(text) + " is not a number");
  if (ec == std::errc::result_out_of_range) {
    // from_chars leaves the value alone: strtod says which way it is out of range. Too large
    // is an error; too small (1e-400) is a number that rounds to zero, as strtod gives it.
    const std::string copy(digits);
    value = std::strtod(copy.c_str(), nullptr);
    if (std::isinf(value))
      throw Error(Fault::input, where(source, number) + field + quoted(text) +
                                    " is beyond the range of a double (about 1.8e308)");
  }
  if (!std::isfinite(value))
    throw Error(Fault::input,
                where(source, number) + field + quoted(text) + " is not a finite number");
  return value;
}

double max_abs(const Recording& r) {
  double m = 0.0;
  for (const Vec3d& v : r.mag)
    for (int j = 0; j < 3; ++j) m = std::max(m, std::fabs(v[j]));
  return m;
}

// One sample far from all others (a corrupt value, 1e300 among values near 50) would dominate
// any fit: name it. "Far" is over 1000 times the median magnitude, which no sensor turned in a
// field produces (hard iron shifts the sphere, it does not blow it up by three decades).
void check_outliers(const Recording& r, double scale) {
  std::vector<double> norm(r.mag.size());
  for (std::size_t i = 0; i < r.mag.size(); ++i) {
    const Vec3d& m = r.mag[i];
    norm[i] = std::hypot(m[0] / scale, m[1] / scale, m[2] / scale);
  }
  std::vector<double> sorted = norm;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  for (std::size_t i = 0; i < norm.size(); ++i)
    if (norm[i] > 1000.0 * median) {
      char text[160];
      std::snprintf(text, sizeof text,
                    "sample (%.6g, %.6g, %.6g) is over 1000 times the median magnitude (%.6g) of "
                    "the samples: a corrupt value?",
                    r.mag[i][0], r.mag[i][1], r.mag[i][2], median * scale);
      throw Error(Fault::input, where(r.source, r.line[i]) + text);
    }
}

// Every sample at (almost) the same point: the spread about the mean is below 1% of the RMS
// magnitude. A calibration needs the sensor turned through many orientations, which spreads the
// samples over a large part of the field's sphere. The sums run on values divided by the
// largest magnitude, so neither 1e300 (whose square overflows) nor 1e-300 (whose square is 0)
// breaks them.
void check_spread(const Recording& r) {
  const double scale = max_abs(r);
  if (scale > 0.0) check_outliers(r, scale);
  const double n = static_cast<double>(r.mag.size());
  const double s = scale > 0.0 ? scale : 1.0;
  Vec3d mean{0, 0, 0};
  for (const Vec3d& m : r.mag)
    for (int j = 0; j < 3; ++j) mean[j] += m[j] / s / n;
  double var = 0.0, sq = 0.0;
  for (const Vec3d& m : r.mag)
    for (int j = 0; j < 3; ++j) {
      const double x = m[j] / s;
      var += (x - mean[j]) * (x - mean[j]) / n;
      sq += x * x / n;
    }
  if (std::sqrt(var) <= 0.01 * std::sqrt(sq))
    throw Error(Fault::input, sample_lines(r) + ": all " + std::to_string(r.mag.size()) +
                                  " samples are (nearly) identical; turn the sensor through many "
                                  "orientations while recording");
}

// The preamble (csv.hpp): one group's declaration, "# GROUP: UNIT", "# GROUP: counts of S UNIT",
// "# GROUP: UNIT (counts of S UNIT)" or "# GROUP: none". Other '#' lines are comments.
struct Declared {
  std::string unit;      // the values' unit after reading; "none": the group is not read
  double count = 0.0;    // one count in that unit; 0 when not declared
  bool in_counts = false;  // the values are counts (multiply by count when read)
};
struct Preamble {
  Declared group[3];  // mag, acc, gyro
};

std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '(' || s[i] == ')')) ++i;
    std::size_t j = i;
    while (j < s.size() && !(s[j] == ' ' || s[j] == '\t' || s[j] == '(' || s[j] == ')')) ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

void parse_declaration(std::string_view line, const std::string& source, uint32_t number,
                       Preamble& p) {
  constexpr std::string_view kGroups[3] = {"mag", "acc", "gyro"};
  line = trim(line.substr(1));
  const auto colon = line.find(':');
  if (colon == std::string_view::npos) return;
  int gi = -1;
  for (int i = 0; i < 3; ++i)
    if (trim(line.substr(0, colon)) == kGroups[i]) gi = i;
  if (gi < 0) return;  // a comment
  const std::string at = where(source, number) + "preamble: " + std::string(kGroups[gi]) + ": ";
  const auto w = words(line.substr(colon + 1));
  Declared d;
  auto scale = [&](std::size_t k) {  // "counts of S UNIT" from word k
    if (w.size() != k + 4 || w[k] != "counts" || w[k + 1] != "of")
      throw Error(Fault::input,
                  at + "expected 'UNIT', 'counts of SCALE UNIT', 'UNIT (counts of SCALE "
                       "UNIT)' or 'none'");
    double v = 0.0;
    const auto [end, ec] = std::from_chars(w[k + 2].data(), w[k + 2].data() + w[k + 2].size(), v);
    if (ec != std::errc() || end != w[k + 2].data() + w[k + 2].size() || !std::isfinite(v) ||
        !(v > 0.0))
      throw Error(Fault::input,
                  at + "count scale " + quoted(w[k + 2]) + " is not a positive number");
    d.count = v;
    return std::string(w[k + 3]);
  };
  if (w.size() == 1) {
    d.unit = std::string(w[0]);
  } else if (!w.empty() && w[0] == "counts") {
    d.unit = scale(0);
    d.in_counts = true;
  } else if (w.size() == 5 && scale(1) == w[0]) {
    d.unit = std::string(w[0]);
  } else {
    throw Error(Fault::input,
                at + "the unit " + quoted(w.empty() ? std::string_view() : w[0]) +
                    " and that of its counts differ, or the line is not 'UNIT', 'counts of "
                    "SCALE UNIT', 'UNIT (counts of SCALE UNIT)' or 'none'");
  }
  if (gi == 1 && d.unit != "g" && d.unit != "none")
    throw Error(Fault::input, at + "unit " + quoted(std::string_view(d.unit)) +
                                  ": the accelerometer must be in g");
  p.group[gi] = d;
}

// Applies the preamble to the recording: counts to units, undeclared groups dropped.
void apply_preamble(const Preamble& p, Recording& r) {
  std::vector<Vec3d>* values[3] = {&r.mag, &r.acc, &r.gyro};
  bool* present[3] = {nullptr, &r.has_acc, &r.has_gyro};
  std::string* unit[3] = {&r.mag_unit, &r.acc_unit, &r.gyro_unit};
  double* count[3] = {&r.mag_count, &r.acc_count, &r.gyro_count};
  for (int gi = 0; gi < 3; ++gi) {
    const Declared& d = p.group[gi];
    if (d.unit.empty()) continue;
    if (d.unit == "none") {
      if (present[gi] == nullptr)
        throw Error(Fault::input, where(r.source, r.header_line) +
                                      "preamble: mag: 'none': the "
                                      "magnetometer is needed");
      *present[gi] = false;
      values[gi]->clear();
      continue;
    }
    *unit[gi] = d.unit;
    *count[gi] = d.count;
    if (d.in_counts)
      for (Vec3d& v : *values[gi])
        for (double& x : v) x *= d.count;
  }
}

}  // namespace

std::string sample_lines(const Recording& r) {
  if (r.line.empty()) return r.source + ":" + std::to_string(r.header_line);
  return r.source + ":" + std::to_string(r.line.front()) + "-" + std::to_string(r.line.back());
}

Recording parse_csv(std::istream& in, const std::string& source) {
  Recording r;
  r.source = source;
  Columns columns{};
  std::string text;
  uint32_t number = 0;
  bool header = false, any_content = false;
  Preamble preamble;
  while (std::getline(in, text)) {
    ++number;
    std::string_view line = text;
    if (number == 1 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);  // UTF-8 BOM
    line = trim(line);
    if (line.empty()) continue;
    any_content = true;
    if (!header) {
      if (line.front() == '#') {
        parse_declaration(line, source, number, preamble);
        continue;
      }
      header = parse_header(line, source, number, columns);
      if (header) {
        r.header_line = number;
        r.has_acc = columns.index[kAx] >= 0;
        r.has_gyro = columns.index[kGx] >= 0;
        r.has_time = columns.index[kT] >= 0;
      }
      continue;
    }
    const auto fields = split(line);
    double v[kColumnCount] = {};
    for (int s = 0; s < kColumnCount; ++s) {
      const int f = columns.index[s];
      if (f < 0) continue;
      if (static_cast<std::size_t>(f) >= fields.size())
        throw Error(Fault::input, where(source, number) + "missing field " +
                                      std::string(kNames[s]) + " (the line has " +
                                      std::to_string(fields.size()) + " fields)");
      v[s] = parse_number(fields[f], s, source, number);
    }
    r.mag.push_back({v[kMx], v[kMx + 1], v[kMx + 2]});
    r.line.push_back(number);
    if (r.has_acc) r.acc.push_back({v[kAx], v[kAx + 1], v[kAx + 2]});
    if (r.has_gyro) r.gyro.push_back({v[kGx], v[kGx + 1], v[kGx + 2]});
    if (r.has_time) r.t_s.push_back(v[kT]);
  }
  if (in.bad()) throw Error(Fault::input, where(source, number + 1) + "read error");
  apply_preamble(preamble, r);
  if (!any_content) throw Error(Fault::input, where(source, 1) + "file is empty");
  if (!header)
    throw Error(Fault::input, where(source, 1) + "no header line naming mx, my and mz in " +
                                  std::to_string(number) + " lines");
  if (r.mag.size() < kMinSamples) {
    const std::string at = r.mag.empty() ? where(source, r.header_line) : sample_lines(r) + ": ";
    throw Error(Fault::input, at + "only " + std::to_string(r.mag.size()) +
                                  " usable samples; at least " + std::to_string(kMinSamples) +
                                  " are needed");
  }
  check_spread(r);
  return r;
}

Recording read_csv(const std::string& path) {
  if (path == "-") return parse_csv(std::cin, "<stdin>");
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw Error(Fault::input, path + ": cannot open: is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(Fault::input, path + ": cannot open: " + std::strerror(errno));
  return parse_csv(in, path);
}

}  // namespace ahrs::hostcal
