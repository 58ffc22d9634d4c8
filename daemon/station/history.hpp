// `ahrs-station history SERIAL`: every run of one unit in the results store, from any station.
#pragma once
#include <string>

namespace ahrs::station {

struct HistoryOptions {
  std::string serial, data_dir, db;
  bool json = false;
};

int show_history(const HistoryOptions& o);

}  // namespace ahrs::station
