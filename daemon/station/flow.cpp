#include "flow.hpp"

#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <thread>

#include "ahrs/station/result_json.hpp"
#include "batch_files.hpp"
#include "verdict.hpp"

namespace ahrs::station {
namespace {

namespace fs = std::filesystem;

// Ends a step: the reason is the operator's, in plain words.
struct StepFailed {
  std::string reason;
};

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string percent(double f) { return std::to_string(static_cast<int>(std::lround(100 * f))) + " %"; }

}  // namespace

BoardFlow::BoardFlow(const FlowContext& ctx, std::string board, std::string run_id)
    : ctx_(ctx), board_(std::move(board)) {
  r_.run_id = std::move(run_id);
  r_.batch_id = ctx.batch_id;
  r_.station = ctx.station;
  r_.serial = board_;
  r_.profile_name = ctx.profile->name;
  r_.profile_version = ctx.profile->version;
  r_.profile_sha256 = ctx.profile->sha256;
  r_.profile_text = ctx.profile->text;
}

void BoardFlow::enter(Step s, const std::string& text) {
  const double t = now_s();
  if (step_started_ > 0) step_times_[step_name(step_)] = std::round((t - step_started_) * 1000) / 1000;
  step_ = s;
  step_started_ = t;
  if (s != Step::done) ctx_.console->step(board_, s, text);
}

void BoardFlow::fail(const std::string& reason) { throw StepFailed{reason}; }

ojson BoardFlow::call(const std::string& cmd, ojson params,
                      const std::function<void(const ojson&)>& on_event) {
  if (ctx_.interrupted->load()) fail("interrupted");
  params["board"] = board_;
  return client_->call(cmd, std::move(params), on_event);
}

StationResult BoardFlow::run() {
  r_.started_utc = utc_now();
  try {
    {
      std::lock_guard lock(client_mutex_);
      client_ = std::make_unique<ahrsctl::Client>(ctx_.socket);
    }
    identify();
    claim_board_dir();
    collect_and_calibrate();
    verify();
    limits();
    store();
    readback();
    swing();
    enter(Step::done);
    r_.verdict = "PASS";
  } catch (const StepFailed& f) {
    r_.reason = f.reason;
  } catch (const Error& e) {
    r_.reason = e.what();
  } catch (const std::exception& e) {
    r_.reason = std::string("station error: ") + e.what();
  }
  if (r_.verdict != "PASS") {
    if (ctx_.interrupted->load()) r_.reason = "interrupted";
    r_.verdict = "FAIL";
    r_.failed_step = step_name(step_);
    enter(Step::done);
  }
  r_.step_times_json = step_times_.dump();
  r_.finished_utc = utc_now();
  try {
    write_files();
  } catch (const std::exception& e) {
    ctx_.console->note("error", std::string("the batch folder could not be written: ") + e.what(), board_);
  }
  return r_;
}

void BoardFlow::abort() {
  std::lock_guard lock(client_mutex_);
  if (!client_) return;
  if (step_ == Step::collect || step_ == Step::calibrate) {
    try {
      ahrsctl::Client(ctx_.socket).call("cancel", {{"board", board_}, {"reason", "interrupted at the station"}});
    } catch (const std::exception&) {
      // Nothing to cancel, or no daemon: closing the connection below cancels it anyway.
    }
  }
  client_->shutdown();
}

void BoardFlow::identify() {
  enter(Step::identify, "reading the board");
  const ojson info = call("info", ojson::object());
  r_.serial = info.value("serial", board_);
  r_.firmware = info.value("firmware", "");
  r_.sensor_model = info.value("sensor_model", "");
  if (ctx_.scan) {
    if (ctx_.profile->scan_required) ctx_.console->progress(board_, -1, "scan the label of " + r_.serial);
    r_.operator_scan = ctx_.scan(r_.serial);
  }
  if (auto p = identify_problem(*ctx_.profile, info, r_.operator_scan)) fail(*p);
}

// A board can still be busy with a run whose client has gone (a station killed mid-batch and
// restarted: ahrsd cancels that run, which takes a moment to end), or with a technician's
// command. Its calibration would be refused with board_busy; it is waited for instead, for a
// bounded time.
void BoardFlow::wait_until_free() {
  constexpr double kBusyWaitS = 60;
  const double t0 = now_s();
  for (;;) {
    if (ctx_.interrupted->load()) fail("interrupted");
    std::string busy;
    for (const auto& b : client_->call("boards", ojson::object()).value("boards", ojson::array()))
      if (b.value("id", "") == board_ && b.contains("busy") && b["busy"].is_string())
        busy = b["busy"].get<std::string>();
    if (busy.empty()) return;
    if (now_s() - t0 > kBusyWaitS)
      fail("the board stayed busy (" + busy + ") for " + std::to_string(static_cast<int>(kBusyWaitS)) + " s");
    ctx_.console->progress(board_, -1, "waiting for the board's " + busy + " to end");
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
}

void BoardFlow::collect_and_calibrate() {
  const Profile& p = *ctx_.profile;
  wait_until_free();
  // A fixture with a turntable moves the board through the calibration manoeuvre; without
  // one (unsupported) the operator turns it, guided by the live coverage.
  try {
    call("turntable", {{"resume", true}});
    turntable_ = true;
  } catch (const Error& e) {
    if (e.code() != "unsupported") throw;
  }
  enter(Step::collect, turntable_ ? "the fixture turns the board" : "turn the board slowly in every direction");
  ojson q{{"mode", "device"}, {"preset", p.preset}, {"samples", p.samples}, {"timeout_s", p.collect_timeout_s}};
  if (auto seed = seed_for(p, r_.serial)) q["seed"] = *seed;
  if (p.coverage_target > 0) q["coverage_target"] = p.coverage_target;
  const auto on_event = [&](const ojson& e) {
    if (e.value("event", "") == "started") {
      record_ = e.value("record", "");
      r_.cal_run_id = e.value("run_id", "");
      return;
    }
    if (e.value("event", "") != "progress") return;
    const std::string phase = e.value("phase", "");
    if (phase == "collecting") {
      const double cov = e.value("coverage", 0.0);
      const double target = p.coverage_target > 0 ? p.coverage_target : 1.0;
      const double f = std::max(cov / target, 1.0 * e.value("samples", 0) / std::max(1, e.value("samples_target", 1)));
      ctx_.console->progress(board_, std::min(1.0, f), (turntable_ ? "" : "turn the board: ") +
                             std::string("coverage ") + percent(cov) + ", " +
                             std::to_string(e.value("samples", 0)) + " samples");
    } else if (phase == "fitting") {
      if (step_ == Step::collect) enter(Step::calibrate, "fitting on the board");
      const int g = e.value("generation", 0), n = std::max(1, e.value("generations", 1));
      ctx_.console->progress(board_, 1.0 * g / n, "generation " + std::to_string(g) + "/" + std::to_string(n));
    }
  };
  try {
    cal_ = call("calibrate", q, on_event);
  } catch (const Error& e) {
    if (ctx_.interrupted->load()) fail("interrupted");
    const Step s = step_of_calibrate_error(e.code(), e.what());
    if (s != step_) enter(s);
    fail(e.what());
  }
  if (step_ == Step::collect) enter(Step::calibrate);
  r_.cal_run_id = cal_.value("run_id", r_.cal_run_id);
  record_ = cal_.value("record", record_);
  take_figures(r_, cal_.value("result", ojson::object()));
}

void BoardFlow::verify() {
  enter(Step::verify, "replaying the calibration on the host");
  verify_ = call("verify", ojson::object());
  if (auto p = verify_problem(verify_)) fail(*p);
}

void BoardFlow::limits() {
  enter(Step::limits);
  if (auto p = limits_problem(*ctx_.profile, cal_.value("result", ojson::object()))) fail(*p);
}

void BoardFlow::store() {
  enter(Step::store, "writing the calibration to the board's memory");
  const ojson s = call("store", ojson::object());
  if (s.value("run_id", "") != r_.cal_run_id)
    fail("the board stored run " + s.value("run_id", "?") + ", not the run tested (" + r_.cal_run_id + ")");
}

void BoardFlow::readback() {
  enter(Step::readback, ctx_.reset_cmd.empty() ? "reading back" : "resetting the board");
  const ojson before = call("calibration", ojson::object());
  if (!ctx_.reset_cmd.empty()) reset_board(call("info", ojson::object()).value("boot_id", ojson()).dump());
  const ojson after = call("calibration", ojson::object());
  if (auto p = readback_problem(before, after)) fail(*p);
}

}  // namespace ahrs::station

namespace ahrs::station {

// The fixture's power cycle: `sh -c RESET-CMD reset SERIAL` (the serial as $1), its output in
// the board's folder; then the daemon must see the board again with a new boot id.
void BoardFlow::reset_board(const std::string& boot_id) {
  const fs::path dir = board_dir(ctx_.batch_dir, r_.serial);
  fs::create_directories(dir);
  const int status = run_command(ctx_.reset_cmd, r_.serial, (dir / "reset.log").string());
  if (status != 0)
    fail("the fixture's reset command failed (exit " + std::to_string(status) + ", see " +
         (dir / "reset.log").string() + ")");
  const double t0 = now_s();
  for (;;) {
    if (ctx_.interrupted->load()) fail("interrupted");
    const ojson boards = client_->call("boards", ojson::object());
    for (const auto& b : boards.value("boards", ojson::array()))
      if (b.value("id", "") == board_ && b.value("state", "") == "online" &&
          b.value("boot_id", ojson()).dump() != boot_id)
        return;
    if (now_s() - t0 > ctx_.reset_timeout_s)
      fail("the board did not come back within " + std::to_string(static_cast<int>(ctx_.reset_timeout_s)) +
           " s of its reset");
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
}

void BoardFlow::swing() {
  const Profile& p = *ctx_.profile;
  if (p.swing_headings.empty()) return;
  const auto compass = ctx_.nmea.find(r_.serial);
  const bool nmea = compass != ctx_.nmea.end();
  enter(Step::swing, std::string(turntable_ ? "the fixture turns the board" : "compass swing") +
                         (nmea ? ", against its reference compass" : ""));
  ojson q{{"reference", p.swing_headings},
          {"limits", {{"rms", p.swing_rms_max_deg}, {"max", p.swing_max_deg}}},
          {"settle_s", p.swing_settle_s}};
  if (nmea) q["nmea"] = compass->second;
  if (p.swing_average > 0) q["average"] = p.swing_average;
  swing_ = call("swing", q, [&](const ojson& e) {
    const std::string ev = e.value("event", "");
    const int i = e.value("index", 0), n = std::max(1, e.value("count", 1));
    if (ev == "swing_move")
      ctx_.console->progress(board_, 1.0 * i / n, "heading " + std::to_string(i + 1) + "/" + std::to_string(n));
    else if (ev == "swing_row")
      ctx_.console->progress(board_, 1.0 * (i + 1) / n, "heading " + std::to_string(i + 1) + "/" +
                                                         std::to_string(n) + " done");
  });
  if (swing_.contains("rms")) r_.swing_rms_deg = swing_["rms"].get<double>();
  if (swing_.contains("max")) r_.swing_max_deg = swing_["max"].get<double>();
  swing_record_ = swing_.value("record", "");
  if (auto problem = swing_problem(p, swing_)) fail(*problem);
}

// Once per attempt, as soon as the serial is known and before any file of this attempt (the
// reset log, the results) goes into the board's folder.
void BoardFlow::claim_board_dir() {
  if (board_dir_claimed_) return;
  board_dir_claimed_ = true;
  const fs::path dir = board_dir(ctx_.batch_dir, r_.serial);
  fs::create_directories(dir);
  if (const fs::path to = set_aside_earlier_attempt(dir, r_.run_id); !to.empty())
    ctx_.console->note("retest", "an earlier attempt's files moved to " + to.string(), board_);
}

void BoardFlow::write_files() {
  const fs::path dir = board_dir(ctx_.batch_dir, r_.serial);
  claim_board_dir();
  write_atomic(dir / "result.json", result_to_json(r_).dump(2) + "\n");
  if (!record_.empty()) {
    copy_atomic(fs::path(record_) / "dataset.csv", dir / "dataset.csv");
    copy_atomic(fs::path(record_) / "result.json", dir / "calibration.json");
  }
  if (!verify_.is_null()) write_atomic(dir / "verification.json", verify_.dump(2) + "\n");
  if (swing_.contains("swing_csv") && swing_["swing_csv"].is_string())
    write_atomic(dir / "swing.csv", swing_["swing_csv"].get<std::string>());
  else if (!swing_record_.empty())
    copy_atomic(fs::path(swing_record_) / "swing.csv", dir / "swing.csv");
}

}  // namespace ahrs::station
