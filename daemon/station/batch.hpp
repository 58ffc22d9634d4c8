// `ahrs-station run`: one batch under one profile, every board in its own thread.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "ahrs/station/store.hpp"

namespace ahrs::station {

// ahrs-station's exit codes (one table; `ahrs-station --help` and README.md list them).
inline constexpr int kExitPass = 0;         // every board tested passed
inline constexpr int kExitBoardFailed = 1;  // at least one board FAILED (the others may have passed)
inline constexpr int kExitUsage = 2;        // bad options or a bad profile (named)
inline constexpr int kExitNoDaemon = 3;     // no daemon on the socket, or it went away
inline constexpr int kExitNoBoard = 4;      // the daemon has no board to test
inline constexpr int kExitStore = 5;        // a result could not be recorded in the store
inline constexpr int kExitInterrupted = 130;  // Ctrl-C or SIGTERM: the runs in flight are FAIL "interrupted"

// ahrs-station's exit code of an error that stops it (a board's failure is its FAIL verdict).
int exit_code_of(const Error& e);

struct RunOptions {
  std::string profile;      // the station profile file
  std::string socket;       // ahrsd's control socket
  std::string data_dir;     // the station's data directory (store and batches by default)
  std::string db;           // the results store: an SQLite file or postgresql://...
  std::string batch_dir;    // default DATA-DIR/batches/BATCH-ID
  std::string station;      // default the host name
  std::string scan_file;    // lines "SERIAL LABEL": the operator's scans, bound to serials
  std::string reset_cmd;    // the fixture's power cycle, run as sh -c CMD reset SERIAL
  std::vector<std::string> boards;  // the fixtures' boards; empty: every board the daemon has
  std::vector<std::string> nmea;    // SERIAL=PORT: a fixture's reference compass (NMEA 0183)
  bool watch = false;       // go on testing boards as they are plugged in, until Ctrl-C
  unsigned count = 0;       // with watch: stop after this many boards (0: no limit)
  bool json = false;        // JSON events on stdout, one per line
  double reset_timeout_s = 60;
};

int run_batch(const RunOptions& o);

// The station's data directory by default: $XDG_DATA_HOME/ahrs-station, else
// ~/.local/share/ahrs-station.
std::string default_data_dir();
// The store by default: DATA-DIR/station.sqlite.
std::string default_store(const std::string& data_dir);
// The station's store for --db TARGET (empty: default_store): a shared database
// (postgresql://...) behind the spool DATA-DIR/spool (spool.hpp), so that a station that loses
// it goes on recording and sends the spool when it is back; an SQLite file directly.
std::unique_ptr<ResultStore> open_station_store(const std::string& target,
                                                const std::string& data_dir);

}  // namespace ahrs::station
