// The batch folder, the station's records on disk next to the results store, which the batch
// report is drawn from (daemon/station/README.md, "The batch folder"):
//   BATCH-DIR/batch.json                   the batch: id, station, profile, times, counts
//   BATCH-DIR/boards/SERIAL/result.json    the board's StationResult (result_json.hpp)
//   BATCH-DIR/boards/SERIAL/calibration.json, dataset.csv, verification.json, swing.csv
//   BATCH-DIR/boards/SERIAL/earlier/RUN_ID/  the files of an earlier attempt at the same board
// Every file is written whole or not at all (a temporary file renamed over its name).
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ahrs/station/result.hpp"
#include "profile.hpp"

namespace ahrs::station {

std::filesystem::path board_dir(const std::string& batch_dir, const std::string& serial);
void write_atomic(const std::filesystem::path& path, const std::string& text);
// Copies src to dst whole; false (and nothing written) when src cannot be read.
bool copy_atomic(const std::filesystem::path& src, const std::filesystem::path& dst);

// Before run_id's files go into a board's folder: the files an earlier attempt at the same board
// left there (its result.json names another run; none: "unfinished") move to
// earlier/THAT_RUN_ID/, so the folder
// never mixes two attempts (a failed retest beside the first attempt's dataset and swing) and
// the first attempt's records are kept. Returns the folder they went to, or empty.
std::filesystem::path set_aside_earlier_attempt(const std::filesystem::path& dir,
                                                const std::string& run_id);

// Runs `sh -c CMD station SERIAL` (SERIAL as $1) with stdout and stderr into log; the exit code
// (or 128 + the signal).
int run_command(const std::string& cmd, const std::string& serial, const std::string& log);

struct BatchInfo {
  std::string batch_id, station, started_utc, finished_utc;
  const Profile* profile = nullptr;
  std::string store;        // where the results went (the store's where())
  bool reset = false;       // boards were power-cycled before their read-back
};
// BATCH-DIR/batch.json with counts {boards, pass, fail, yield} over results.
void write_batch_json(const std::string& batch_dir, const BatchInfo& b,
                      const std::vector<StationResult>& results);

}  // namespace ahrs::station
