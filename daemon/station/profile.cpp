#include "profile.hpp"

#include <openssl/evp.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "ahrs/wmm/wmm.hpp"

namespace ahrs::station {
namespace {

using json = nlohmann::json;

// Reads one object of the profile: every key must be known (a typo is an error, never a
// silently ignored rule), every value of the right type and range; errors name the field by
// its full path ("limits.residual_max_percent").
class Section {
 public:
  Section(const json& obj, std::string file, std::string prefix, std::set<std::string> known)
      : obj_(obj), file_(std::move(file)), prefix_(std::move(prefix)) {
    for (const auto& [k, v] : obj_.items())
      if (known.count(k) == 0) fail(k, "unknown field (a typo?)");
  }
  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throw Error(Fault::input, file_ + ": " + prefix_ + key + ": " + why);
  }
  bool has(const std::string& key) const { return obj_.contains(key); }
  const json& at(const std::string& key) const { return obj_.at(key); }
  std::string string(const std::string& key, std::optional<std::string> fallback = {}) const {
    if (!has(key)) {
      if (fallback) return *fallback;
      fail(key, "required (a string)");
    }
    if (!at(key).is_string() || at(key).get<std::string>().empty()) fail(key, "must be a non-empty string");
    return at(key).get<std::string>();
  }
  double number(const std::string& key, double fallback, double lo, double hi) const {
    if (!has(key)) return fallback;
    if (!at(key).is_number()) fail(key, "must be a number");
    const double v = at(key).get<double>();
    if (!(v >= lo && v <= hi)) fail(key, "must be between " + num(lo) + " and " + num(hi) + " (is " + num(v) + ")");
    return v;
  }
  bool boolean(const std::string& key, bool fallback) const {
    if (!has(key)) return fallback;
    if (!at(key).is_boolean()) fail(key, "must be true or false");
    return at(key).get<bool>();
  }
  Section child(const std::string& key, std::set<std::string> known) const {
    static const json empty = json::object();
    if (has(key) && !at(key).is_object()) fail(key, "must be an object");
    return Section(has(key) ? at(key) : empty, file_, prefix_ + key + ".", std::move(known));
  }
  static std::string num(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }

 private:
  const json& obj_;
  std::string file_, prefix_;
};

void read_calibration(const Section& s, Profile& p) {
  p.preset = s.string("preset", std::string("refined"));
  if (p.preset != "refined" && p.preset != "paper") s.fail("preset", "must be refined or paper");
  p.seed_policy = s.string("seed", std::string("random"));
  if (p.seed_policy == "fixed") {
    if (!s.has("seed_value") || !s.at("seed_value").is_number_unsigned())
      s.fail("seed_value", "required with seed \"fixed\" (an unsigned integer)");
    p.seed = s.at("seed_value").get<uint64_t>();
  } else if (p.seed_policy != "random" && p.seed_policy != "serial") {
    s.fail("seed", "must be random, fixed or serial");
  } else if (s.has("seed_value")) {
    s.fail("seed_value", "only with seed \"fixed\"");
  }
  p.samples = static_cast<uint32_t>(s.number("samples", 4096, 9, 4096));
  p.coverage_target = s.number("coverage_target", 0, 0, 1);
  p.collect_timeout_s = static_cast<uint32_t>(s.number("collect_timeout_s", 300, 0, 86400));
}

void read_limits(const Section& s, Profile& p) {
  p.residual_max_percent = s.number("residual_max_percent", 5, 0, 100);
  p.hard_iron_max_ut = s.number("hard_iron_max_ut", 1000, 0, 10000);
  if (s.has("field_ut")) {
    const json& f = s.at("field_ut");
    if (!f.is_array() || f.size() != 2 || !f[0].is_number() || !f[1].is_number())
      s.fail("field_ut", "must be [min, max] in uT");
    p.field_min_ut = f[0].get<double>();
    p.field_max_ut = f[1].get<double>();
    if (!(p.field_min_ut >= 0 && p.field_min_ut < p.field_max_ut))
      s.fail("field_ut", "must be [min, max] with 0 <= min < max");
  }
}

// limits.wmm: the place of the station ("LAT,LON[,HEIGHT_M]"), the date the model is taken at
// (default: the day the profile is read; the field changes by some 0.1 % a year), how far the
// fitted field strength may be from the model's, in percent, and how far the accelerometer's dip
// from the model's inclination, in degrees (0: not checked, for a product without one).
void read_wmm(const Section& s, Profile& p) {
  if (!s.has("location")) {
    for (const char* key : {"date", "field_tolerance_percent", "dip_tolerance_deg"})
      if (s.has(key)) s.fail("location", std::string("required with ") + key);
    return;
  }
  p.wmm_location = s.string("location");
  p.wmm_field_tolerance_percent = s.number("field_tolerance_percent", 10, 0, 100);
  p.wmm_dip_tolerance_deg = s.number("dip_tolerance_deg", 3, 0, 90);
  try {
    const wmm::Location where = wmm::parse_location(p.wmm_location);
    const double year = wmm::parse_date(s.string("date", std::string("today")));
    const wmm::Field f = wmm::Model::wmm2025().at(where, year);
    p.wmm_field_ut = f.f_nt / 1000.0;
    p.wmm_inclination_deg = f.inclination_deg;
  } catch (const Error& e) {
    s.fail(s.has("date") ? "location or date" : "location", e.what());
  }
}

void read_swing(const Section& s, Profile& p) {
  if (s.has("headings")) {
    const json& h = s.at("headings");
    if (!h.is_array()) s.fail("headings", "must be a list of headings in degrees");
    for (const auto& v : h) {
      if (!v.is_number() || v.get<double>() < 0 || v.get<double>() >= 360)
        s.fail("headings", "every heading must be a number in [0, 360)");
      p.swing_headings.push_back(v.get<double>());
    }
    if (!p.swing_headings.empty() && p.swing_headings.size() < 5)
      s.fail("headings", "at least 5 headings (the five deviation coefficients), or [] for no swing");
  }
  p.swing_rms_max_deg = s.number("rms_max_deg", 1, 0, 180);
  p.swing_max_deg = s.number("max_deg", 3, 0, 180);
  p.swing_settle_s = s.number("settle_s", 2, 0, 60);
  if (s.has("average") && !s.at("average").is_number_integer()) s.fail("average", "must be a whole number");
  p.swing_average = static_cast<uint32_t>(s.number("average", 0, 1, 100000));
}

}  // namespace

Profile parse_profile(const std::string& text, const std::string& path) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw Error(Fault::input, path + ": not JSON (" + std::string(e.what()) + ")");
  }
  if (!doc.is_object()) throw Error(Fault::input, path + ": not a JSON object");
  Profile p;
  p.path = path;
  p.text = text;
  p.sha256 = sha256_hex(text);
  const Section top(doc, path, "", {"format", "name", "version", "firmware", "sensor_model",
                                    "calibration", "gates", "limits", "swing", "scan", "comment"});
  if (!top.has("format") || !top.at("format").is_number_integer())
    top.fail("format", "required: " + std::to_string(kProfileFormat) + " (the profile format)");
  if (top.at("format").get<int>() != kProfileFormat)
    top.fail("format", "this station reads format " + std::to_string(kProfileFormat) + " only");
  p.name = top.string("name");
  p.version = top.string("version");
  p.firmware = top.string("firmware");
  p.sensor_model = top.string("sensor_model", std::string());
  read_calibration(top.child("calibration", {"preset", "seed", "seed_value", "samples",
                                             "coverage_target", "collect_timeout_s"}), p);
  const Section gates = top.child("gates", {"min_coverage", "all_genes"});
  p.min_coverage = gates.number("min_coverage", 0, 0, 1);
  p.require_all_genes = gates.boolean("all_genes", true);
  const Section limits = top.child("limits", {"residual_max_percent", "hard_iron_max_ut", "field_ut", "wmm"});
  read_limits(limits, p);
  read_wmm(limits.child("wmm", {"location", "date", "field_tolerance_percent", "dip_tolerance_deg"}), p);
  read_swing(top.child("swing", {"headings", "rms_max_deg", "max_deg", "settle_s", "average"}), p);
  p.scan_required = top.child("scan", {"required"}).boolean("required", false);
  return p;
}

Profile load_profile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(Fault::input, path + ": cannot be read (missing or not readable)");
  std::stringstream s;
  s << in.rdbuf();
  return parse_profile(s.str(), path);
}

std::optional<uint64_t> seed_for(const Profile& p, const std::string& serial) {
  if (p.seed_policy == "fixed") return p.seed;
  if (p.seed_policy != "serial") return std::nullopt;
  // FNV-1a of the serial: the same unit always gets the same seed, on any station.
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : serial) h = (h ^ c) * 1099511628211ull;
  return h & 0xffffffffull;  // the protocol's seed is 32 bits
}

std::string sha256_hex(const std::string& bytes) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), md, &len, EVP_sha256(), nullptr) != 1)
    throw Error(Fault::internal, "sha256 failed");
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < len; ++i) {
    out += hex[md[i] >> 4];
    out += hex[md[i] & 15];
  }
  return out;
}

}  // namespace ahrs::station
