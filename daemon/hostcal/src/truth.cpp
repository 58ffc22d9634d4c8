#include "ahrs/hostcal/truth.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "ahrs/error.hpp"
#include "ahrs/hostcal/atomic_file.hpp"

namespace ahrs::hostcal {
namespace {

using nlohmann::json;
using ojson = nlohmann::ordered_json;

ojson vec_json(const Vec3d& v) { return ojson::array({v[0], v[1], v[2]}); }

ojson mat_json(const Mat3d& m) {
  return ojson::array({vec_json(m[0]), vec_json(m[1]), vec_json(m[2])});
}

ojson correction_json(const Correction& c) {
  return ojson{{"K", mat_json(c.K)}, {"bias", vec_json(c.bias)}};
}

// Reads the JSON with a path for messages ("correction.K").
class Reader {
 public:
  explicit Reader(const std::string& source) : source_(source) {}

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw Error(Fault::input, source_ + ": field " + field + ": " + what);
  }

  const json& member(const json& j, const std::string& path, const char* key) const {
    const std::string field = path.empty() ? key : path + "." + key;
    if (!j.is_object()) fail(path.empty() ? "(top level)" : path, "expected an object");
    const auto it = j.find(key);
    if (it == j.end()) fail(field, "missing");
    return *it;
  }

  double number(const json& j, const std::string& field) const {
    if (!j.is_number()) fail(field, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(field, "expected a finite number");
    return v;
  }

  uint64_t count(const json& j, const std::string& field) const {
    if (!j.is_number_unsigned() && !(j.is_number_integer() && j.get<int64_t>() >= 0))
      fail(field, "expected a non-negative integer");
    return j.get<uint64_t>();
  }

  std::string text(const json& j, const std::string& field) const {
    if (!j.is_string()) fail(field, "expected a string");
    return j.get<std::string>();
  }

  Vec3d vec(const json& j, const std::string& field) const {
    if (!j.is_array() || j.size() != 3) fail(field, "expected an array of 3 numbers");
    Vec3d v;
    for (std::size_t i = 0; i < 3; ++i) v[i] = number(j[i], field + "[" + std::to_string(i) + "]");
    return v;
  }

  Mat3d mat(const json& j, const std::string& field) const {
    if (!j.is_array() || j.size() != 3) fail(field, "expected 3 rows of 3 numbers");
    Mat3d m;
    for (std::size_t i = 0; i < 3; ++i) m[i] = vec(j[i], field + "[" + std::to_string(i) + "]");
    return m;
  }

  Correction correction(const json& j, const std::string& path) const {
    Correction c;
    c.K = mat(member(j, path, "K"), path + ".K");
    c.bias = vec(member(j, path, "bias"), path + ".bias");
    return c;
  }

 private:
  const std::string& source_;
};

}  // namespace

Truth truth_from_distortion(const Mat3d& K, const Vec3d& bias, double scale) {
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j)
      if (K[i][j] != 0.0) throw Error(Fault::input, "distortion K is not lower-triangular");
    if (!(1.0 + K[i][i] > 0.0)) throw Error(Fault::input, "distortion 1 + K_ii is not positive");
  }
  if (!(scale > 0.0)) throw Error(Fault::input, "distortion scale is not positive");
  Truth t;
  t.distortion_K = K;
  t.distortion_bias = bias;
  t.distortion_scale = scale;
  t.field_strength = scale;
  const Mat3d inv = inverse_i_plus(K);  // (I + K)⁻¹, lower-triangular
  for (int i = 0; i < 3; ++i) {
    double b = 0.0;
    for (int j = 0; j <= i; ++j) b += inv[i][j] * bias[j];
    t.correction.bias[i] = b / scale;
    t.correction_normalised.bias[i] = b / scale;
    for (int j = 0; j < 3; ++j) {
      const double identity = i == j ? 1.0 : 0.0;
      t.correction.K[i][j] = identity - inv[i][j] / scale;
      t.correction_normalised.K[i][j] = identity - inv[i][j];
    }
  }
  return t;
}

ojson truth_to_json(const Truth& t) {
  return ojson{
      {"preset", t.preset},
      {"seed", t.seed},
      {"samples", t.samples},
      {"noise_sigma", t.noise_sigma},
      {"field", {{"strength", t.field_strength}, {"unit", t.unit}}},
      {"distortion",
       {{"K", mat_json(t.distortion_K)},
        {"bias", vec_json(t.distortion_bias)},
        {"scale", t.distortion_scale}}},
      {"correction", correction_json(t.correction)},
      {"correction_normalised", correction_json(t.correction_normalised)},
  };
}

Truth truth_from_json(const json& j, const std::string& source) {
  const Reader r(source);
  Truth t;
  t.preset = r.text(r.member(j, "", "preset"), "preset");
  t.seed = r.count(r.member(j, "", "seed"), "seed");
  t.samples = r.count(r.member(j, "", "samples"), "samples");
  t.noise_sigma = r.number(r.member(j, "", "noise_sigma"), "noise_sigma");
  const json& field = r.member(j, "", "field");
  t.field_strength = r.number(r.member(field, "field", "strength"), "field.strength");
  t.unit = r.text(r.member(field, "field", "unit"), "field.unit");
  const json& d = r.member(j, "", "distortion");
  t.distortion_K = r.mat(r.member(d, "distortion", "K"), "distortion.K");
  t.distortion_bias = r.vec(r.member(d, "distortion", "bias"), "distortion.bias");
  t.distortion_scale = r.number(r.member(d, "distortion", "scale"), "distortion.scale");
  t.correction = r.correction(r.member(j, "", "correction"), "correction");
  t.correction_normalised =
      r.correction(r.member(j, "", "correction_normalised"), "correction_normalised");
  if (!(t.field_strength > 0.0)) r.fail("field.strength", "expected a positive number");
  return t;
}

void write_truth(const std::string& path, const Truth& t) {
  write_file_atomic(path, truth_to_json(t).dump(2) + "\n");
}

Truth read_truth(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(Fault::input, path + ": cannot open truth file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  json j;
  try {
    j = json::parse(buffer.str());
  } catch (const json::parse_error& e) {
    // what() is "[json.exception.parse_error.101] parse error at line L, column C: ...".
    std::string what = e.what();
    if (const auto end = what.find("] "); end != std::string::npos) what.erase(0, end + 2);
    throw Error(Fault::input, path + ": not valid JSON: " + what);
  }
  return truth_from_json(j, path);
}

}  // namespace ahrs::hostcal
