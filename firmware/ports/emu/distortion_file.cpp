#include "distortion_file.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace ahrs::emu {
namespace {

using nlohmann::json;

[[noreturn]] void refuse(const std::string& path, const std::string& what) {
  throw std::invalid_argument("--distortion " + path + ": " + what);
}

// A finite number representable as a float, or the file is refused naming the field.
float number(const std::string& path, const json& v, const std::string& name) {
  if (!v.is_number()) refuse(path, name + ": not a number");
  const double d = v.get<double>();
  if (!std::isfinite(d) || std::fabs(d) > 1e6) refuse(path, name + ": not a finite number within +-1e6");
  return static_cast<float>(d);
}

void read_k(const std::string& path, const json& k, ahrs::physics::Distortion& out) {
  if (!k.is_array() || k.size() != 3) refuse(path, "distortion.K: not a 3x3 array");
  for (int i = 0; i < 3; ++i) {
    if (!k[i].is_array() || k[i].size() != 3) refuse(path, "distortion.K: not a 3x3 array");
    for (int j = 0; j < 3; ++j) {
      const std::string name = "distortion.K[" + std::to_string(i) + "][" + std::to_string(j) + "]";
      out.k[i][j] = number(path, k[i][j], name);
      // The physics' soft iron is lower-triangular (config.hpp): a rotation of the sensor
      // frame is not a distortion the calibration can or should undo.
      if (j > i && out.k[i][j] != 0.0f)
        refuse(path, name + ": must be 0 (K is lower-triangular)");
    }
    if (!(1.0f + out.k[i][i] > 0.0f))
      refuse(path, "distortion.K[" + std::to_string(i) + "][" + std::to_string(i) +
                       "]: 1 + k_ii must be positive");
  }
}

}  // namespace

DistortionFile read_distortion_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) refuse(path, "cannot open the file");
  std::stringstream text;
  text << in.rdbuf();
  json doc;
  try {
    doc = json::parse(text.str());
  } catch (const json::parse_error& e) {
    refuse(path, std::string("not JSON (") + e.what() + ")");
  }
  if (!doc.is_object()) refuse(path, "not a JSON object");
  const json& d = doc.contains("distortion") ? doc["distortion"] : doc;
  if (!d.is_object()) refuse(path, "distortion: not an object");
  for (const char* key : {"K", "bias", "scale"})
    if (!d.contains(key)) refuse(path, std::string("distortion.") + key + ": missing");
  DistortionFile r;
  read_k(path, d["K"], r.distortion);
  const json& b = d["bias"];
  if (!b.is_array() || b.size() != 3) refuse(path, "distortion.bias: not an array of 3 numbers (uT)");
  for (int i = 0; i < 3; ++i)
    r.distortion.bias_ut[i] = number(path, b[i], "distortion.bias[" + std::to_string(i) + "]");
  r.scale_ut = number(path, d["scale"], "distortion.scale");
  if (!(r.scale_ut > 0.0f && r.scale_ut <= 1000.0f))
    refuse(path, "distortion.scale: the field strength must be in (0, 1000] uT");
  return r;
}

}  // namespace ahrs::emu
