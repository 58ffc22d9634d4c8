#include "fields.hpp"

namespace ahrs::station {

const std::vector<TextField>& text_fields() {
  using R = StationResult;
  static const std::vector<TextField> t = {
      {"run_id", &R::run_id},
      {"batch_id", &R::batch_id},
      {"station", &R::station},
      {"serial", &R::serial},
      {"operator_scan", &R::operator_scan},
      {"firmware", &R::firmware},
      {"sensor_model", &R::sensor_model},
      {"profile_name", &R::profile_name},
      {"profile_version", &R::profile_version},
      {"profile_sha256", &R::profile_sha256},
      {"profile_text", &R::profile_text},
      {"verdict", &R::verdict},
      {"failed_step", &R::failed_step},
      {"reason", &R::reason},
      {"started_utc", &R::started_utc},
      {"finished_utc", &R::finished_utc},
      {"cal_run_id", &R::cal_run_id},
      {"step_times_json", &R::step_times_json},
  };
  return t;
}

const std::vector<RealField>& real_fields() {
  using R = StationResult;
  static const std::vector<RealField> t = {
      {"field_ut", &R::field_ut},
      {"residual_rms_ut", &R::residual_rms_ut},
      {"residual_rms_percent", &R::residual_rms_percent},
      {"coverage", &R::coverage},
      {"swing_rms_deg", &R::swing_rms_deg},
      {"swing_max_deg", &R::swing_max_deg},
  };
  return t;
}

const std::vector<std::string>& hard_iron_columns() {
  static const std::vector<std::string> c = {"hard_iron_x_ut", "hard_iron_y_ut", "hard_iron_z_ut"};
  return c;
}

const std::vector<std::string>& soft_iron_columns() {
  static const std::vector<std::string> c = [] {
    std::vector<std::string> out;
    for (int i = 1; i <= 3; ++i)
      for (int j = 1; j <= 3; ++j) out.push_back("soft_iron_" + std::to_string(i * 10 + j));
    return out;
  }();
  return c;
}

const std::vector<Column>& result_columns() {
  static const std::vector<Column> c = [] {
    std::vector<Column> out;
    for (const TextField& f : text_fields()) out.push_back({f.name, ColumnType::text});
    for (const std::string& n : hard_iron_columns()) out.push_back({n, ColumnType::real});
    for (const std::string& n : soft_iron_columns()) out.push_back({n, ColumnType::real});
    for (const RealField& f : real_fields()) out.push_back({f.name, ColumnType::real});
    return out;
  }();
  return c;
}

std::string column_list() {
  std::string out;
  for (const Column& c : result_columns()) out += (out.empty() ? "" : ", ") + c.name;
  return out;
}

namespace {

template <size_t N>
void put_array(std::vector<Cell>& out, const std::optional<std::array<double, N>>& a) {
  for (size_t i = 0; i < N; ++i) {
    if (a) out.emplace_back(std::in_place_type<double>, (*a)[i]);
    else out.emplace_back();
  }
}

template <size_t N>
std::optional<std::array<double, N>> take_array(const std::vector<Cell>& cells, size_t& at) {
  std::array<double, N> a{};
  bool all = true;
  for (size_t i = 0; i < N; ++i, ++at) {
    if (const double* v = std::get_if<double>(&cells.at(at)))
      a[i] = *v;
    else
      all = false;
  }
  return all ? std::optional(a) : std::nullopt;
}

}  // namespace

std::vector<Cell> to_cells(const StationResult& r) {
  std::vector<Cell> out;
  out.reserve(result_columns().size());
  for (const TextField& f : text_fields()) out.emplace_back(r.*f.member);
  put_array(out, r.hard_iron_ut);
  put_array(out, r.soft_iron);
  for (const RealField& f : real_fields()) {
    if (r.*f.member) out.emplace_back(std::in_place_type<double>, *(r.*f.member));
    else out.emplace_back();
  }
  return out;
}

StationResult from_cells(const std::vector<Cell>& cells) {
  StationResult r;
  size_t at = 0;
  for (const TextField& f : text_fields()) {
    if (const std::string* s = std::get_if<std::string>(&cells.at(at))) r.*f.member = *s;
    ++at;
  }
  r.hard_iron_ut = take_array<3>(cells, at);
  r.soft_iron = take_array<9>(cells, at);
  for (const RealField& f : real_fields()) {
    if (const double* v = std::get_if<double>(&cells.at(at))) r.*f.member = *v;
    ++at;
  }
  return r;
}

}  // namespace ahrs::station
