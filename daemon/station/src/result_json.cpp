#include "ahrs/station/result_json.hpp"

#include "ahrs/error.hpp"

#include "fields.hpp"

namespace ahrs::station {

using nlohmann::json;

namespace {

template <size_t N>
json array_json(const std::optional<std::array<double, N>>& a) {
  return a ? json(*a) : json(nullptr);
}

[[noreturn]] void bad(const std::string& where, const char* key, const char* what) {
  throw Error(Fault::input, where + ": " + key + ": " + what);
}

double real_of(const json& v, const std::string& where, const char* key) {
  if (!v.is_number()) bad(where, key, "is not a number");
  return v.get<double>();
}

template <size_t N>
std::optional<std::array<double, N>> array_of(const json& j, const std::string& where,
                                              const char* key) {
  if (!j.contains(key) || j[key].is_null()) return std::nullopt;
  const json& v = j[key];
  if (!v.is_array() || v.size() != N)
    bad(where, key, N == 3 ? "is not an array of 3 numbers" : "is not an array of 9 numbers");
  std::array<double, N> a{};
  for (size_t i = 0; i < N; ++i) a[i] = real_of(v[i], where, key);
  return a;
}

}  // namespace

json result_to_json(const StationResult& r) {
  json j = json::object();
  for (const TextField& f : text_fields()) j[f.name] = r.*f.member;
  j["hard_iron_ut"] = array_json(r.hard_iron_ut);
  j["soft_iron"] = array_json(r.soft_iron);
  for (const RealField& f : real_fields())
    j[f.name] = (r.*f.member) ? json(*(r.*f.member)) : json(nullptr);
  return j;
}

StationResult result_from_json(const json& j, const std::string& where) {
  if (!j.is_object()) throw Error(Fault::input, where + ": not a JSON object");
  StationResult r;
  for (const TextField& f : text_fields()) {
    if (!j.contains(f.name) || j[f.name].is_null()) continue;
    const json& v = j[f.name];
    if (v.is_string())
      r.*f.member = v.get<std::string>();
    else if (std::string(f.name) == "step_times_json" && v.is_object())
      r.*f.member = v.dump();
    else
      bad(where, f.name, "is not a string");
  }
  r.hard_iron_ut = array_of<3>(j, where, "hard_iron_ut");
  r.soft_iron = array_of<9>(j, where, "soft_iron");
  for (const RealField& f : real_fields())
    if (j.contains(f.name) && !j[f.name].is_null()) r.*f.member = real_of(j[f.name], where, f.name);
  return r;
}

}  // namespace ahrs::station
