#include "json_msg.hpp"

#include <charconv>

namespace ahrs::ahrsd {

const char* enum_name(proto::Kind v) {
  switch (v) {
    case proto::Kind::request: return "request";
    case proto::Kind::reply: return "reply";
    case proto::Kind::event: return "event";
  }
  return "unknown";
}

const char* enum_name(proto::LogLevel v) {
  switch (v) {
    case proto::LogLevel::debug: return "debug";
    case proto::LogLevel::info: return "info";
    case proto::LogLevel::warning: return "warning";
    case proto::LogLevel::error: return "error";
  }
  return "unknown";
}

const char* enum_name(proto::CalState v) {
  switch (v) {
    case proto::CalState::none: return "none";
    case proto::CalState::active: return "active";
    case proto::CalState::stored: return "stored";
  }
  return "unknown";
}

const char* enum_name(proto::SlotState v) {
  switch (v) {
    case proto::SlotState::empty: return "empty";
    case proto::SlotState::valid: return "valid";
    case proto::SlotState::corrupt: return "corrupt";
  }
  return "unknown";
}

const char* enum_name(proto::CalPhase v) {
  switch (v) {
    case proto::CalPhase::idle: return "idle";
    case proto::CalPhase::collecting: return "collecting";
    case proto::CalPhase::fitting: return "fitting";
    case proto::CalPhase::done: return "done";
    case proto::CalPhase::failed: return "failed";
    case proto::CalPhase::cancelled: return "cancelled";
  }
  return "unknown";
}

const char* enum_name(proto::CalMethod v) {
  switch (v) {
    case proto::CalMethod::on_device_ga: return "on_device_ga";
    case proto::CalMethod::on_device_ga_lm: return "on_device_ga_lm";
  }
  return "unknown";
}

const char* enum_name(proto::Preset v) {
  switch (v) {
    case proto::Preset::custom: return "custom";
    case proto::Preset::paper: return "paper";
  }
  return "unknown";
}

const char* enum_name(proto::Selection v) {
  return v == proto::Selection::tournament ? "tournament" : "roulette";
}

const char* enum_name(proto::CalSource v) {
  switch (v) {
    case proto::CalSource::none: return "none";
    case proto::CalSource::on_device_ga: return "on_device_ga";
    case proto::CalSource::host_upload: return "host_upload";
  }
  return "unknown";
}

const char* enum_name(proto::FitMethod v) {
  switch (v) {
    case proto::FitMethod::unknown: return "unknown";
    case proto::FitMethod::ga: return "ga";
    case proto::FitMethod::lm: return "lm";
    case proto::FitMethod::rls: return "rls";
  }
  return "unknown";
}

const char* enum_name(proto::HeadingReference v) {
  return v == proto::HeadingReference::true_north ? "true" : "magnetic";
}

const char* enum_name(proto::TurntableMode v) {
  return v == proto::TurntableMode::hold ? "hold" : "resume_manoeuvre";
}

const char* enum_name(proto::ErrorCode v) { return proto::error_code_name(v); }

ojson quality_reason_names(uint32_t reasons) {
  ojson out = ojson::array();
  for (uint32_t bit = 0; bit < 32; ++bit) {
    if ((reasons & (1u << bit)) == 0) continue;
    const auto code = static_cast<proto::ErrorCode>(proto::kFirstQualityCode + bit);
    out.push_back(proto::is_quality_gate(code) ? enum_name(code) : "unknown");
  }
  return out;
}

namespace {
template <class T>
void append_int(std::string& out, T v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}
void append_triple(std::string& out, const char* key, const int16_t (&v)[3]) {
  out += key;
  for (int i = 0; i < 3; ++i) {
    out += i == 0 ? '[' : ',';
    append_int(out, v[i]);
  }
  out += ']';
}
}  // namespace

std::string raw_sample_event_line(const std::string& id_json, const proto::RawSample& s) {
  std::string out;
  out.reserve(id_json.size() + 160);
  out += "{\"id\":";
  out += id_json;
  out += ",\"event\":\"sample\",\"t_us\":";
  append_int(out, s.device_time_us);
  out += ",\"seq\":";
  append_int(out, s.sequence);
  append_triple(out, ",\"mag\":", s.mag);
  append_triple(out, ",\"acc\":", s.acc);
  append_triple(out, ",\"gyro\":", s.gyro);
  out += ",\"temp_centi\":";
  append_int(out, s.temperature_centi);
  out += '}';
  return out;
}

}  // namespace ahrs::ahrsd
