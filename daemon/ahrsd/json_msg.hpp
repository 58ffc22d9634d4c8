// Protocol messages as JSON for the control interface and the records: every field of a message
// under its wire name (PROTOCOL.md), through the same field list that drives the codec, so a
// field added to a message appears here by itself. Enumerations are written as their names
// ("stored", "collecting"), floats exactly (the float's value as a double).
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>

#include "ahrs/protocol/protocol.hpp"

namespace ahrs::ahrsd {

namespace proto = ahrs::protocol;
using ojson = nlohmann::ordered_json;

const char* enum_name(proto::Kind v);
const char* enum_name(proto::LogLevel v);
const char* enum_name(proto::CalState v);
const char* enum_name(proto::SlotState v);
const char* enum_name(proto::CalPhase v);
const char* enum_name(proto::CalMethod v);
const char* enum_name(proto::Preset v);
const char* enum_name(proto::Selection v);
const char* enum_name(proto::CalSource v);
const char* enum_name(proto::FitMethod v);
const char* enum_name(proto::HeadingReference v);
const char* enum_name(proto::TurntableMode v);
// Identifier of an error code, e.g. "mirror_solution" (proto::error_code_text gives the text).
const char* enum_name(proto::ErrorCode v);

// The names of the quality gates whose bits are set in a cal_result.quality_reasons.
ojson quality_reason_names(uint32_t reasons);

// The stream command's "sample" event for request `id_json` (the request's id, already dumped):
// the same bytes as dumping {"id", "event": "sample", "t_us", "seq", "mag", "acc", "gyro",
// "temp_centi"} as an ordered_json, written straight into a string because it runs for every
// sample of every streaming board (the JSON tree's allocations were most of the daemon's own
// CPU time then).
std::string raw_sample_event_line(const std::string& id_json, const proto::RawSample& s);

namespace detail {

class JsonFields {
 public:
  explicit JsonFields(ojson& out) : out_(out) {}

  template <class T>
  static ojson value(const T& v) {
    if constexpr (std::is_same_v<T, bool>) {
      return v;
    } else if constexpr (std::is_same_v<T, proto::MsgType>) {
      return static_cast<unsigned>(v);
    } else if constexpr (std::is_enum_v<T>) {
      return enum_name(v);
    } else if constexpr (std::is_floating_point_v<T>) {
      return static_cast<double>(v);
    } else if constexpr (proto::detail::Record<T>) {
      ojson o = ojson::object();
      JsonFields f(o);
      T::fields(f, v);
      return o;
    } else {
      return v;
    }
  }

  template <class T>
  void operator()(const T& v, const char* name) {
    out_[name] = value(v);
  }
  template <class T, size_t N>
  void operator()(const T (&a)[N], const char* name) {
    if constexpr (std::is_same_v<T, char>) {
      out_[name] = std::string(a, proto::detail::bounded_strlen(a, N));
    } else {
      ojson arr = ojson::array();
      for (size_t i = 0; i < N; ++i) arr.push_back(value(a[i]));
      out_[name] = arr;
    }
  }
  template <class T, size_t N, class C>
  void list(const T (&a)[N], const C& count, const char* name) {
    ojson arr = ojson::array();
    for (size_t i = 0; i < static_cast<size_t>(count) && i < N; ++i) arr.push_back(value(a[i]));
    out_[name] = arr;
  }

 private:
  ojson& out_;
};

}  // namespace detail

// Every field of m, in wire order.
template <class M>
ojson to_json(const M& m) {
  return detail::JsonFields::value(m);
}

}  // namespace ahrs::ahrsd
