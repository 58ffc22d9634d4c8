#include "ahrs/swing/nmea.hpp"

#include <cmath>
#include <cstdlib>
#include <vector>

namespace ahrs::swing {
namespace {

constexpr std::size_t kMaxSentence = 82;  // NMEA 0183: '$' to the checksum, with CR LF

std::optional<NmeaHeading> fail(std::string* why, std::string text) {
  if (why) *why = std::move(text);
  return std::nullopt;
}

int hex(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

// An NMEA decimal field: digits with at most one point ("123.4", "5", ".5"); no sign, exponent,
// hex, "inf" or spaces, which strtod would take. At most 15 characters (NMEA's fields are short;
// the sentence is 82 at most anyway).
std::optional<double> number(const std::string& s) {
  if (s.empty() || s.size() > 15) return std::nullopt;
  int points = 0, digits = 0;
  for (char c : s) {
    if (c == '.')
      ++points;
    else if (c >= '0' && c <= '9')
      ++digits;
    else
      return std::nullopt;
  }
  if (points > 1 || digits == 0) return std::nullopt;
  return std::strtod(s.c_str(), nullptr);
}

// An angle field with its E/W hemisphere (HDG's deviation and variation): empty together, or a
// number in [0, 180] and E or W. Returns the signed value (east positive), 0 when empty.
bool signed_angle(const std::string& value, const std::string& hemi, double* out) {
  if (value.empty() && hemi.empty()) {
    *out = 0;
    return true;
  }
  const auto v = number(value);
  if (!v || *v > 180.0 || (hemi != "E" && hemi != "W")) return false;
  *out = hemi == "E" ? *v : -*v;
  return true;
}

// Into [0, 360): fmod keeps the sign of its argument, and -1e-15 + 360 rounds to 360.
double wrap_degrees(double d) {
  double m = std::fmod(d, 360.0);
  if (m < 0) m += 360.0;
  return m >= 360.0 ? 0.0 : m;
}

bool is_upper_alpha(const std::string& s) {
  for (char c : s)
    if (c < 'A' || c > 'Z') return false;
  return true;
}

// The number of fields of each sentence, the address included.
std::size_t field_count(const std::string& type) { return type == "HDG" ? 6 : 3; }

}  // namespace

std::optional<NmeaHeading> parse_nmea(std::string_view s, std::string* why) {
  if (s.size() + 2 > kMaxSentence)
    return fail(why, "sentence longer than NMEA's 82 characters");
  if (s.empty() || s[0] != '$') return fail(why, "sentence does not start with '$'");
  const auto star = s.find('*');
  if (star == std::string_view::npos || star + 3 != s.size())
    return fail(why, "missing or truncated checksum");
  unsigned sum = 0;
  for (std::size_t i = 1; i < star; ++i) sum ^= static_cast<unsigned char>(s[i]);
  const int hi = hex(s[star + 1]), lo = hex(s[star + 2]);
  if (hi < 0 || lo < 0) return fail(why, "checksum is not two hex digits");
  if (static_cast<unsigned>(hi * 16 + lo) != sum) return fail(why, "checksum mismatch");
  std::vector<std::string> fields;
  std::string cur;
  for (std::size_t i = 1; i < star; ++i) {
    if (s[i] == ',') {
      fields.push_back(cur);
      cur.clear();
    } else {
      cur += s[i];
    }
  }
  fields.push_back(cur);
  if (fields[0].size() != 5 || !is_upper_alpha(fields[0]))
    return fail(why, "address field is not a talker and a type");
  NmeaHeading h;
  h.talker = fields[0].substr(0, 2);
  h.type = fields[0].substr(2);
  if (h.type != "HDG" && h.type != "HDM" && h.type != "HDT")
    return fail(why, "not a heading sentence (HDG, HDM or HDT): " + h.type);
  if (fields.size() < 2) return fail(why, h.type + " without a heading field");
  const auto heading = number(fields[1]);
  if (!heading || *heading >= 360.0)
    return fail(why, h.type + " heading '" + fields[1] + "' is not a number in [0, 360)");
  if (fields.size() != field_count(h.type))
    return fail(why, h.type + " has " + std::to_string(fields.size() - 1) + " fields, not " +
                         std::to_string(field_count(h.type) - 1));
  h.degrees = *heading;
  h.is_true = h.type == "HDT";
  if (h.type == "HDM" && fields[2] != "M") return fail(why, "HDM without the M indicator");
  if (h.type == "HDT" && fields[2] != "T") return fail(why, "HDT without the T indicator");
  if (h.type == "HDG") {
    // $--HDG,heading,deviation,E/W,variation,E/W: magnetic = sensor heading + deviation (E +).
    // Variation (magnetic to true) is not used, but a malformed one makes the sentence suspect.
    double dev = 0, var = 0;
    if (!signed_angle(fields[2], fields[3], &dev))
      return fail(why, "HDG deviation '" + fields[2] + "," + fields[3] +
                           "' is not an angle in [0, 180] with E or W");
    if (!signed_angle(fields[4], fields[5], &var))
      return fail(why, "HDG variation '" + fields[4] + "," + fields[5] +
                           "' is not an angle in [0, 180] with E or W");
    h.degrees = wrap_degrees(h.degrees + dev);
  }
  return h;
}

std::optional<double> magnetic_heading(const NmeaHeading& h, std::optional<double> declination_deg,
                                       std::string* why) {
  if (!h.is_true) return h.degrees;
  if (!declination_deg) {
    if (why)
      *why = "the reference compass sends true heading (" + h.talker + h.type +
             "): give --declination to convert it to magnetic";
    return std::nullopt;
  }
  if (!std::isfinite(*declination_deg) || std::fabs(*declination_deg) > 180.0) {
    if (why) *why = "declination must be within [-180, 180] degrees";
    return std::nullopt;
  }
  return wrap_degrees(h.degrees - *declination_deg);
}

std::optional<std::string> NmeaLineReader::feed(char c) {
  if (c == '\r' || c == '\n') {
    const bool was_discarding = discarding_;
    discarding_ = false;
    if (was_discarding || line_.empty()) {
      line_.clear();
      return std::nullopt;
    }
    std::string out;
    out.swap(line_);
    return out;
  }
  if (discarding_) return std::nullopt;
  if (c == '$') line_.clear();  // a new sentence starts: a truncated one before it is dropped
  line_ += c;
  if (line_.size() + 2 > kMaxSentence) {
    line_.clear();
    discarding_ = true;
    ++overlong_;
  }
  return std::nullopt;
}

}  // namespace ahrs::swing
