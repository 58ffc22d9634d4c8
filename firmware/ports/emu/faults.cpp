#include "faults.hpp"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace ahrs::emu {
namespace {

[[noreturn]] void bad(const std::string& item, const std::string& why) {
  throw std::invalid_argument("fault item '" + item + "': " + why);
}

double number(const std::string& item, const std::string& text) {
  if (text.empty()) bad(item, "missing value");
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v)) bad(item, "not a number: " + text);
  return v;
}

double probability(const std::string& item, const std::string& text) {
  const double p = number(item, text);
  if (p < 0.0 || p > 1.0) bad(item, "rate must be a probability in [0, 1]");
  return p;
}

double duration(const std::string& item, const std::string& text) {
  try {
    return parse_duration(text);
  } catch (const std::invalid_argument& e) {
    bad(item, e.what());
  }
}

}  // namespace

double parse_duration(const std::string& text) {
  size_t unit = text.size();
  while (unit > 0 && std::isalpha(static_cast<unsigned char>(text[unit - 1]))) --unit;
  const std::string num = text.substr(0, unit), suffix = text.substr(unit);
  double scale = 0.0;
  if (suffix == "s") scale = 1.0;
  else if (suffix == "ms") scale = 1e-3;
  else if (suffix == "us") scale = 1e-6;
  else throw std::invalid_argument("duration '" + text + "' needs a unit: us, ms or s");
  char* end = nullptr;
  const double v = std::strtod(num.c_str(), &end);
  if (num.empty() || end != num.c_str() + num.size() || !std::isfinite(v) || v < 0.0)
    throw std::invalid_argument("duration '" + text + "' is not a non-negative number");
  return v * scale;
}

FaultSpec parse_fault_spec(const std::string& spec) {
  FaultSpec f;
  size_t start = 0;
  while (start <= spec.size()) {
    const size_t comma = spec.find(',', start);
    const std::string item =
        spec.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    start = comma == std::string::npos ? spec.size() + 1 : comma + 1;
    if (item.empty()) {
      if (spec.empty()) break;
      bad(item, "empty item");
    }
    const size_t eq = item.find('=');
    const std::string key = item.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : item.substr(eq + 1);
    if (key == "wrong-result") {
      if (eq != std::string::npos) bad(item, "takes no value");
      f.wrong_result = true;
      continue;
    }
    if (eq == std::string::npos) bad(item, "expected key=value");
    if (key == "flip") {
      f.flip = probability(item, value);
    } else if (key == "drop") {
      f.drop = probability(item, value);
    } else if (key == "garbage") {
      f.garbage = probability(item, value);
    } else if (key == "delay") {
      const size_t colon = value.find(':');
      if (colon == std::string::npos) bad(item, "expected delay=RATE:DURATION");
      f.delay = probability(item, value.substr(0, colon));
      f.delay_s = duration(item, value.substr(colon + 1));
    } else if (key == "hangup") {
      const size_t colon = value.find(':');
      f.hangup_after_s = duration(item, value.substr(0, colon));
      if (colon != std::string::npos) f.hangup_down_s = duration(item, value.substr(colon + 1));
    } else if (key == "dir") {
      if (value == "both") f.rx = f.tx = true;
      else if (value == "rx") f.rx = true, f.tx = false;
      else if (value == "tx") f.rx = false, f.tx = true;
      else bad(item, "expected dir=both, rx or tx");
    } else if (key == "power-loss-store") {
      const double n = number(item, value);
      if (n < 1.0 || n > 1e6 || n != std::floor(n)) bad(item, "expected a store number >= 1");
      f.power_loss_store = static_cast<uint32_t>(n);
    } else if (key == "power-loss-cal-start") {
      const double n = number(item, value);
      if (n < 1.0 || n > 1e6 || n != std::floor(n)) bad(item, "expected a run number >= 1");
      f.power_loss_cal_start = static_cast<uint32_t>(n);
    } else {
      bad(item, "unknown fault (flip, drop, garbage, delay, hangup, dir, power-loss-store, "
                "power-loss-cal-start, wrong-result)");
    }
  }
  return f;
}

FaultChannel::FaultChannel(const FaultSpec& spec, bool enabled, uint64_t seed, uint64_t stream)
    : spec_(spec), enabled_(enabled && spec.any_byte_fault()), rng_(seed, stream) {}

bool FaultChannel::chance(double p) {
  // 32 random bits against p: exact enough for rates down to 1e-9.
  return p > 0.0 && static_cast<double>(rng_.next()) < p * 4294967296.0;
}

double FaultChannel::pass(uint8_t b, std::vector<uint8_t>& out) {
  ++counters_.bytes;
  if (!enabled_) {
    out.push_back(b);
    return 0.0;
  }
  double stall = 0.0;
  if (chance(spec_.delay)) {
    stall = spec_.delay_s;
    ++counters_.delays;
  }
  if (chance(spec_.garbage)) {
    const uint32_t n = 1 + rng_.below(8);
    for (uint32_t i = 0; i < n; ++i) out.push_back(static_cast<uint8_t>(rng_.next()));
    counters_.garbage += n;
  }
  if (chance(spec_.drop)) {
    ++counters_.dropped;
    return stall;
  }
  if (chance(spec_.flip)) {
    b = static_cast<uint8_t>(b ^ (1u << rng_.below(8)));
    ++counters_.flipped;
  }
  out.push_back(b);
  return stall;
}

}  // namespace ahrs::emu
