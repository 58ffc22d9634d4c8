// The record of every calibration run, under the data directory:
//
//   DATA-DIR/index.sqlite                     one row per run (SQLite, for listing and lookup)
//   DATA-DIR/boards/SERIAL/RUN-ID/
//       run.json           kind, board, timestamps, status: written first, updated at the end
//       board.json         what the board said about itself (info) and its port
//       settings.json      the settings and the seed, as sent to the board or used on the host
//       dataset.csv        the exact samples in counts (mx,my,mz,ax,ay,az): magcal fit reads it
//       result.json        the result (hostcal's result schema plus the board's own fields)
//       verification.json  the host replay of an on-device run (ahrsctl verify)
//       store.json         when the calibration was stored on the board
//       swing-RUN-ID.json  a compass swing of this calibration (its own record is a swing run)
//   a swing run's folder: run.json, board.json, swing.json, swing.csv (index: linked_run is
//   the calibration run it measured)
//
// Every file is written whole or not at all (temporary file, fsync, rename, then fsync of the
// directory), so a crash or a SIGKILL never leaves a corrupt record, only a missing file.
#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "ahrs/core/dataset.hpp"
#include "ahrs/hostcal/utc_time.hpp"

struct sqlite3;

namespace ahrs::ahrsd {

using ojson = nlohmann::ordered_json;

struct RunRecord {
  int64_t number = 0;  // the index's row id: small, unique, used as a host upload's dataset_id
  std::string run_id;  // e.g. 20261214T051800Z-3fa2c1
  std::string serial;
  std::string kind;    // on_device, host, verify, swing
  std::string dir;     // absolute path of the run's folder
};

// Index columns a run can update (everything else is fixed at begin_run).
struct RunUpdate {
  std::optional<std::string> status;  // running, ok, failed, or a gate name
  std::optional<std::string> method;
  std::optional<int64_t> dataset_id;
  std::optional<int64_t> boot_id;
  std::optional<int64_t> seed;
  std::optional<std::string> verified;  // identical, different
  std::optional<std::string> stored_utc;
  std::optional<std::string> linked_run;  // a swing: the run_id of the calibration it measured
  std::optional<std::string> reason;  // why the run ended so (a failed or cancelled run)
  bool finished = false;  // sets finished_utc to now
};

class Records {
 public:
  // Creates the directory and the index when missing. Throws ahrs::Error (io) naming the path.
  explicit Records(std::string data_dir);
  ~Records();
  Records(const Records&) = delete;
  Records& operator=(const Records&) = delete;

  const std::string& data_dir() const { return dir_; }

  // At the daemon's start: the runs an earlier daemon left "running" in the index (it was
  // killed, or stopped while a board went on). One whose run.json already has its final status
  // (ahrsd stopped between writing it and the index) gets that status in the index; the others
  // end as "interrupted" with `reason`, in the index and in run.json (a run.json that is missing
  // or does not parse is written afresh from the index row). An on-device run the board
  // finished meanwhile can still be verified (its row keeps its boot and dataset ids). Returns
  // how many rows were closed.
  int close_unfinished(const std::string& reason);

  // Creates the run's folder and its index row (status "running").
  RunRecord begin_run(const std::string& serial, const std::string& kind);
  void update(const RunRecord& r, const RunUpdate& u);

  // Atomic writes into the run's folder. Throw ahrs::Error (io) "PATH: cannot write: reason".
  void write_json(const RunRecord& r, const std::string& name, const ojson& j);
  void write_text(const RunRecord& r, const std::string& name, const std::string& text);

  // The newest run of this board (serial) with this boot and dataset id, of this kind.
  std::optional<RunRecord> find(const std::string& serial, uint32_t boot_id, uint32_t dataset_id,
                                const std::string& kind);
  // The run by its number (a host upload's dataset_id).
  std::optional<RunRecord> find_number(const std::string& serial, int64_t number);
  // The newest runs, of one board or all (serial empty), newest first.
  ojson list(const std::string& serial, int limit);
  // One run's index row (the fields of list), or an empty object.
  ojson row(const RunRecord& r);

 private:
  void exec(const std::string& sql);

  std::string dir_;
  sqlite3* db_ = nullptr;
};

// The samples as CSV with a header, one line per sample in counts.
std::string dataset_csv(const core::Dataset& d);

// Now in UTC, ISO 8601 with milliseconds: 2026-12-14T05:18:51.123Z.
using hostcal::utc_now;

// A serial number made safe as one folder name: [A-Za-z0-9._-], anything else '_'.
std::string safe_name(const std::string& s);

}  // namespace ahrs::ahrsd
