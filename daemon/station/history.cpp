#include "history.hpp"

#include <cmath>
#include <cstdio>

#include "ahrs/station/result_json.hpp"
#include "ahrs/station/store.hpp"
#include "batch.hpp"
#include "client.hpp"

namespace ahrs::station {
namespace {

std::string fig(const std::optional<double>& v, int digits) {
  if (!v) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, *v);
  return buf;
}

std::optional<double> norm(const std::optional<std::array<double, 3>>& v) {
  if (!v) return std::nullopt;
  return std::sqrt((*v)[0] * (*v)[0] + (*v)[1] * (*v)[1] + (*v)[2] * (*v)[2]);
}

}  // namespace

int show_history(const HistoryOptions& o) {
  std::vector<StationResult> runs;
  std::string where;
  {
    auto store = open_station_store(o.db, o.data_dir.empty() ? default_data_dir() : o.data_dir);
    runs = store->history(o.serial);
    where = store->where();
  }
  if (o.json) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& r : runs) a.push_back(result_to_json(r));
    std::printf("%s\n", nlohmann::json{{"serial", o.serial}, {"store", where}, {"runs", a}}.dump(2).c_str());
    return 0;
  }
  if (runs.empty()) {
    std::printf("no run of %s in %s\n", o.serial.c_str(), where.c_str());
    return 0;
  }
  std::printf("%-24s %-12s %-4s %-9s %8s %8s %7s %7s %-8s %s\n", "started (UTC)", "station", "", "step",
              "resid %", "HI uT", "sw rms", "sw max", "profile", "reason");
  for (const auto& r : runs)
    std::printf("%-24s %-12s %-4s %-9s %8s %8s %7s %7s %-8s %s\n", r.started_utc.c_str(),
                r.station.c_str(), r.verdict.c_str(), r.failed_step.empty() ? "-" : r.failed_step.c_str(),
                fig(r.residual_rms_percent, 2).c_str(), fig(norm(r.hard_iron_ut), 1).c_str(),
                fig(r.swing_rms_deg, 2).c_str(), fig(r.swing_max_deg, 2).c_str(),
                r.profile_version.c_str(), r.reason.c_str());
  std::printf("%zu runs of %s in %s\n", runs.size(), o.serial.c_str(), where.c_str());
  return 0;
}

}  // namespace ahrs::station
