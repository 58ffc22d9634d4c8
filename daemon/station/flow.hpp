// One board's test at the station: the steps of result.hpp's Step in order, each through the
// daemon's control socket (daemon/CONTROL.md), on a connection of its own. The first step that
// fails ends the test with FAIL, its name and the reason in plain words; every board runs in
// its own thread, and a FAIL never stops another board.
#pragma once
#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "ahrs/hostcal/utc_time.hpp"
#include "ahrs/station/result.hpp"
#include "client.hpp"
#include "console.hpp"
#include "profile.hpp"

namespace ahrs::station {

using ojson = nlohmann::ordered_json;

// What every board's test of a batch shares.
struct FlowContext {
  const Profile* profile = nullptr;
  std::string socket;       // the daemon's control socket
  std::string station;      // the station's name
  std::string batch_id;
  std::string batch_dir;    // BATCH-DIR: the result goes to BATCH-DIR/boards/SERIAL/
  std::string reset_cmd;    // the fixture's power cycle (sh -c), empty: read back without one
  // Serial -> the port of its fixture's reference compass: the swing's reference is then what
  // the compass reads (the daemon's swing `nmea`), not the table's headings.
  std::map<std::string, std::string> nmea;
  double reset_timeout_s = 60;
  Console* console = nullptr;
  // The operator's label scan of a serial ("" when none); may block for the operator.
  std::function<std::string(const std::string& serial)> scan;
  const std::atomic<bool>* interrupted = nullptr;
};

class BoardFlow {
 public:
  BoardFlow(const FlowContext& ctx, std::string board, std::string run_id);
  // Runs every step; never throws: any failure is the result's FAIL.
  StationResult run();
  // From another thread (Ctrl-C): cancels a calibration in flight on the board and ends the
  // call in progress; run() then returns FAIL "interrupted".
  void abort();

 private:
  void identify();
  void wait_until_free();
  void collect_and_calibrate();
  void verify();
  void limits();
  void store();
  void readback();
  void swing();
  void write_files();
  void claim_board_dir();
  void reset_board(const std::string& boot_id);
  void enter(Step s, const std::string& text = "");
  [[noreturn]] void fail(const std::string& reason);
  ojson call(const std::string& cmd, ojson params,
             const std::function<void(const ojson&)>& on_event = {});

  const FlowContext& ctx_;
  std::string board_;
  StationResult r_;
  std::atomic<Step> step_{Step::identify};  // read by abort() from the signal thread
  std::mutex client_mutex_;
  std::unique_ptr<ahrsctl::Client> client_;
  bool turntable_ = false;
  ojson cal_, verify_, swing_;
  std::string record_, swing_record_;
  bool board_dir_claimed_ = false;  // an earlier attempt's files moved aside
  ojson step_times_ = ojson::object();
  double step_started_ = 0;
};

// The current time in UTC, ISO 8601 with milliseconds ("2026-12-17T08:30:41.123Z").
using hostcal::utc_now;

}  // namespace ahrs::station
