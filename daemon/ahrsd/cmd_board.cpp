// Commands about the boards themselves: boards, subscribe, info, ping, calibration, store,
// erase, cancel, turntable, runs.
#include <spdlog/spdlog.h>

#include <chrono>
#include <fstream>

#include "ahrs/hostcal/correction.hpp"
#include "board.hpp"
#include "commands.hpp"
#include "control.hpp"
#include "daemon.hpp"
#include "json_msg.hpp"
#include "run_files.hpp"

namespace ahrs::ahrsd {
namespace {

constexpr Millis kPatience{5000};  // how long a command waits for a board that dropped out

asio::awaitable<ojson> cmd_boards(CommandContext& ctx) {
  ctx.allow({});
  ojson list = ojson::array();
  for (const auto& b : ctx.daemon.boards()) list.push_back(b->describe());
  co_return ojson{{"boards", list}};
}

asio::awaitable<ojson> cmd_subscribe(CommandContext& ctx) {
  ctx.allow({"enable"});
  const bool on = ctx.get_bool("enable", true);
  if (auto c = ctx.connection()) c->set_subscribed(on);
  ojson list = ojson::array();
  for (const auto& b : ctx.daemon.boards()) list.push_back(b->describe());
  co_return ojson{{"subscribed", on}, {"boards", list}};
}

// The active calibration in the sensor's units (µT): corrected = D - K·D - bias, |corrected| ≈ 1.
ojson in_units(const proto::CalParams& p, float mag_scale) {
  hostcal::GeneVector g{};
  for (int i = 0; i < 9; ++i) g[i] = p.genes[i];
  core::Normalisation n{{p.centre[0], p.centre[1], p.centre[2]}, p.scale};
  const hostcal::Correction c = hostcal::genes_to_input(g, n, mag_scale);
  ojson k = ojson::array();
  for (const auto& row : c.K) k.push_back(ojson::array({row[0], row[1], row[2]}));
  return ojson{{"unit", "uT"}, {"bias", c.bias}, {"K", k}};
}

asio::awaitable<ojson> calibration_state(Board& b) {
  const link::Response r = co_await b.call_patiently(proto::CalGet{}, kPatience);
  require_reply(b, "cannot read the calibration", r);
  proto::CalStateReply s;
  std::string why;
  if (!r.decode(s, &why)) throw control::error("internal", "board " + b.id() + ": " + why);
  ojson out = to_json(s);
  if (s.state != proto::CalState::none && s.params.scale > 0.0f)
    out["input_units"] = in_units(s.params, b.info().mag_scale);
  co_return out;
}

asio::awaitable<ojson> cmd_info(CommandContext& ctx) {
  ctx.allow({});
  auto b = ctx.online_board();
  ojson out = b->describe();
  out["info"] = to_json(b->info());
  out["calibration"] = co_await calibration_state(*b);
  co_return out;
}

asio::awaitable<ojson> cmd_ping(CommandContext& ctx) {
  ctx.allow({});
  auto b = ctx.online_board();
  const auto t0 = std::chrono::steady_clock::now();
  const link::Response r = co_await b->call(proto::Ping{});
  const double rtt =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  require_reply(*b, "ping", r);
  proto::PingReply p;
  std::string why;
  if (!r.decode(p, &why)) throw control::error("internal", "board " + b->id() + ": " + why);
  co_return ojson{{"board", b->id()}, {"device_time_us", p.device_time_us}, {"rtt_ms", rtt}};
}

asio::awaitable<ojson> cmd_calibration(CommandContext& ctx) {
  ctx.allow({});
  auto b = ctx.online_board();
  ojson out = co_await calibration_state(*b);
  out["board"] = b->id();
  co_return out;
}

uint8_t slot_param(CommandContext& ctx, const char* auto_name) {
  if (!ctx.has("slot")) return proto::kAutoSlot;
  if (ctx.get_string("slot", auto_name, {auto_name, "0", "1"}) == auto_name) return proto::kAutoSlot;
  return ctx.get_string("slot", "") == "0" ? 0 : 1;
}

// A run asked to be checked at a place (its settings.json has "location") is storable only when
// its result says plausible: one that ended on the daemon's side before the check (the link
// lost, ahrsd stopped) while the board finished it was never checked. Empty: no such refusal.
std::string place_refusal(const AppliedRun& a, const std::string& run) {
  const ojson settings = run_json(a, "settings.json");
  if (!settings.is_object() || !settings.contains("location")) return "";
  const ojson result = run_json(a, "result.json");
  const std::string place = settings["location"].value("location", std::string("?"));
  if (result.is_object() && result.contains("location") &&
      result["location"].value("plausible", false))
    return "";
  return run + " was to be checked at " + place + " and was not (it ended " +
         a.row.value("status", std::string("?")) + " before the check): calibrate again";
}

// Why the calibration the board applies may not be stored (empty: it may): an on-device run
// must be verified IDENTICAL by the host replay, a host run must have passed its gates, and a
// run asked to be checked at a place must have been found plausible there.
std::string store_refusal(const AppliedRun& a) {
  const proto::CalParams& p = a.state.params;
  if (a.state.state == proto::CalState::none) return "the board applies no calibration";
  const std::string run = a.run ? "run " + a.run->run_id : std::string();
  if (p.source == proto::CalSource::host_upload) {
    if (!a.run) return "the board applies a host upload this daemon has no record of";
    if (a.row.value("status", "") != "ok")
      return "host " + run + " did not pass its gates (status " + a.row.value("status", "?") + ")";
    return "";
  }
  if (p.source != proto::CalSource::on_device_ga) return "the board's calibration has no known source";
  if (!a.run)
    return "the board applies its on-device run " + std::to_string(p.dataset_id) +
           ", which this daemon has no record of: run ahrsctl verify first";
  // A run that ended otherwise on the daemon's side (the link lost, ahrsd restarted) while the
  // board finished it is storable once verified; one found implausible at its place is not.
  if (a.row.value("status", "") == "implausible")
    return run + " was found implausible: " + a.row.value("reason", std::string("?"));
  if (const std::string why = place_refusal(a, run); !why.empty()) return why;
  const ojson v = a.row.value("verified", ojson());
  if (v.is_null()) return run + " was not verified: run ahrsctl verify first";
  if (v != "identical") return "the verification of " + run + " found the host replay DIFFERENT from the board";
  return "";
}

asio::awaitable<ojson> cmd_store(CommandContext& ctx) {
  ctx.allow({"slot", "force", "reason"});
  const uint8_t slot = slot_param(ctx, "auto");
  const bool force = ctx.get_bool("force", false);
  const std::string reason = ctx.get_string("reason", "");
  if (force && reason.find_first_not_of(" \t") == std::string::npos)
    throw control::error("bad_parameter",
                         "store: force needs a reason (it is recorded with the run)");
  auto b = ctx.online_board(true);
  Records& records = ctx.daemon.records();
  const AppliedRun applied = co_await applied_run(records, *b);
  const std::string refusal = store_refusal(applied);
  if (!refusal.empty() && (!force || applied.state.state == proto::CalState::none)) {
    spdlog::info("board {}: store refused: {}", b->id(), refusal);
    throw control::error("not_verified", "board " + b->id() + ": store refused: " + refusal +
                                             " (store --force --reason TEXT overrides, recorded)");
  }
  proto::CalStore req;
  req.slot = slot;
  const link::Response r = co_await b->call_patiently(req, kPatience);
  require_reply(*b, "cannot store the calibration", r);
  proto::CalStored st;
  std::string why;
  if (!r.decode(st, &why)) throw control::error("internal", "board " + b->id() + ": " + why);
  spdlog::info("board {}: stored in slot {} (sequence {}){}{}", b->id(), st.slot, st.sequence,
               applied.run ? ", run " + applied.run->run_id : std::string(),
               refusal.empty() ? std::string() : ", FORCED over: " + refusal + " (" + reason + ")");
  ojson out{{"board", b->id()}, {"slot", st.slot}, {"sequence", st.sequence}, {"forced", !refusal.empty()}};
  if (!refusal.empty()) out["overridden"] = refusal;
  if (applied.run) {
    const std::string now = utc_now();
    ojson rec{{"stored_utc", now}, {"slot", st.slot}, {"sequence", st.sequence},
              {"verified", applied.row.value("verified", ojson())},
              {"forced", !refusal.empty()},
              {"force_reason", refusal.empty() ? ojson(nullptr) : ojson(reason)},
              {"overridden", refusal.empty() ? ojson(nullptr) : ojson(refusal)},
              {"calibration", to_json(applied.state)}};
    records.write_json(*applied.run, "store.json", rec);
    RunUpdate u;
    u.stored_utc = now;
    records.update(*applied.run, u);
    out["run_id"] = applied.run->run_id;
  }
  co_return out;
}

asio::awaitable<ojson> cmd_erase(CommandContext& ctx) {
  ctx.allow({"slot"});
  const uint8_t slot = slot_param(ctx, "both");
  auto b = ctx.online_board(true);
  proto::CalErase req;
  req.slot = slot;
  const link::Response r = co_await b->call_patiently(req, kPatience);
  require_reply(*b, "cannot erase", r);
  proto::Ack ack;
  (void)r.decode(ack);
  ojson erased = ojson::array();
  for (int i = 0; i < 2; ++i)
    if ((ack.value & (1u << i)) != 0) erased.push_back(i);
  co_return ojson{{"board", b->id()}, {"erased_slots", erased}};
}

// Cancels what keeps the board busy: a host calibration stops before it uploads anything; an
// on-device run is cancelled on the board (cal_cancel). `reason` goes into the run's record.
asio::awaitable<ojson> cmd_cancel(CommandContext& ctx) {
  ctx.allow({"reason"});
  const std::string reason = ctx.get_string("reason", "cancelled by a cancel request");
  auto b = ctx.online_board();
  spdlog::info("board {}: cancel ({}){}", b->id(), reason, b->busy() ? ": " + b->busy_with() : "");
  if (b->busy_with() == "host calibration") {
    b->request_cancel(reason);
    co_return ojson{{"board", b->id()}, {"cancelled", "host calibration"}, {"dataset_id", nullptr}};
  }
  // The reason first: the run's cal_result (cancelled) may arrive before this reply.
  if (b->busy_with() == "on-device calibration") b->request_cancel(reason);
  const link::Response r = co_await b->call_patiently(proto::CalCancel{}, kPatience);
  if (r.outcome == link::Outcome::nack && r.nack.code == proto::ErrorCode::not_running)
    throw control::error("failed", "board " + b->id() +
                                       ": nothing to cancel: no calibration is "
                                       "collecting or fitting on it");
  require_reply(*b, "cannot cancel", r);
  proto::Ack ack;
  (void)r.decode(ack);
  co_return ojson{{"board", b->id()}, {"cancelled", "on-device calibration"}, {"dataset_id", ack.value}};
}

asio::awaitable<ojson> cmd_turntable(CommandContext& ctx) {
  ctx.allow({"heading", "pitch", "roll", "resume"});
  auto b = ctx.online_board();
  if ((b->info().capabilities & proto::capability::turntable) == 0)
    throw control::error("unsupported", "board " + b->id() + " has no turntable (emulator only)");
  proto::Turntable req;
  if (ctx.get_bool("resume", false)) {
    req.mode = proto::TurntableMode::resume_manoeuvre;
  } else {
    if (!ctx.has("heading"))
      throw control::error("bad_parameter", "turntable: give heading (and pitch, roll) or resume");
    req.mode = proto::TurntableMode::hold;
    req.heading_deg = static_cast<float>(ctx.get_number("heading", 0, 0, 359.999));
    req.pitch_deg = static_cast<float>(ctx.get_number("pitch", 0, -90, 90));
    req.roll_deg = static_cast<float>(ctx.get_number("roll", 0, -180, 180));
  }
  const link::Response r = co_await b->call_patiently(req, kPatience);
  require_reply(*b, "turntable", r);
  co_return ojson{{"board", b->id()}, {"turntable", to_json(req)}};
}

asio::awaitable<ojson> cmd_runs(CommandContext& ctx) {
  ctx.allow({"limit"});
  const int limit = static_cast<int>(ctx.get_uint("limit", 20, 1, 100000));
  std::string serial;
  if (ctx.board_id()) {
    auto b = ctx.board();
    serial = b->has_info() ? std::string(b->info().serial) : *ctx.board_id();
  }
  co_return ojson{{"data_dir", ctx.daemon.records().data_dir()},
                  {"runs", ctx.daemon.records().list(serial, limit)}};
}

}  // namespace

void register_board_commands(CommandTable& t) {
  t["boards"] = cmd_boards;
  t["subscribe"] = cmd_subscribe;
  t["info"] = cmd_info;
  t["ping"] = cmd_ping;
  t["calibration"] = cmd_calibration;
  t["store"] = cmd_store;
  t["erase"] = cmd_erase;
  t["cancel"] = cmd_cancel;
  t["turntable"] = cmd_turntable;
  t["runs"] = cmd_runs;
}

}  // namespace ahrs::ahrsd
