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

std::optional<double> number(const std::string& s) {
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (*end != '\0' || !std::isfinite(v)) return std::nullopt;
  return v;
}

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
  if (fields[0].size() != 5) return fail(why, "address field is not a talker and a type");
  NmeaHeading h;
  h.talker = fields[0].substr(0, 2);
  h.type = fields[0].substr(2);
  if (h.type != "HDG" && h.type != "HDM" && h.type != "HDT")
    return fail(why, "not a heading sentence (HDG, HDM or HDT): " + h.type);
  if (fields.size() < 2) return fail(why, h.type + " without a heading field");
  const auto heading = number(fields[1]);
  if (!heading || *heading < 0 || *heading >= 360.0)
    return fail(why, h.type + " heading '" + fields[1] + "' is not a number in [0, 360)");
  h.degrees = *heading;
  h.is_true = h.type == "HDT";
  if (h.type == "HDM" && (fields.size() < 3 || fields[2] != "M"))
    return fail(why, "HDM without the M indicator");
  if (h.type == "HDT" && (fields.size() < 3 || fields[2] != "T"))
    return fail(why, "HDT without the T indicator");
  if (h.type == "HDG") {
    // $--HDG,heading,deviation,E/W,variation,E/W: magnetic = sensor heading + deviation (E +).
    if (fields.size() >= 4 && !fields[2].empty()) {
      const auto dev = number(fields[2]);
      if (!dev || (fields[3] != "E" && fields[3] != "W"))
        return fail(why, "HDG deviation field is malformed");
      h.degrees += fields[3] == "E" ? *dev : -*dev;
      h.degrees = std::fmod(h.degrees + 360.0, 360.0);
    }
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
  double m = std::fmod(h.degrees - *declination_deg, 360.0);
  if (m < 0) m += 360.0;
  return m;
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
