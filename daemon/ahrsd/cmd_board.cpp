// Commands about the boards themselves: boards, subscribe, info, ping, calibration, store,
// erase, cancel, turntable, runs.
#include <chrono>

#include "ahrs/hostcal/correction.hpp"
#include "board.hpp"
#include "commands.hpp"
#include "control.hpp"
#include "daemon.hpp"
#include "json_msg.hpp"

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
  if (!r.decode(s, &why)) throw CommandError("internal", "board " + b.id() + ": " + why);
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
  if (!r.decode(p, &why)) throw CommandError("internal", "board " + b->id() + ": " + why);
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

asio::awaitable<ojson> cmd_store(CommandContext& ctx) {
  ctx.allow({"slot"});
  const uint8_t slot = slot_param(ctx, "auto");
  auto b = ctx.online_board(true);
  proto::CalStore req;
  req.slot = slot;
  const link::Response r = co_await b->call_patiently(req, kPatience);
  require_reply(*b, "cannot store the calibration", r);
  proto::CalStored st;
  std::string why;
  if (!r.decode(st, &why)) throw CommandError("internal", "board " + b->id() + ": " + why);
  ojson out{{"board", b->id()}, {"slot", st.slot}, {"sequence", st.sequence}};
  // The record of the run whose result is now stored.
  const link::Response g = co_await b->call_patiently(proto::CalGet{}, kPatience);
  proto::CalStateReply s;
  if (g.decode(s)) {
    const std::string serial = b->info().serial;
    std::optional<RunRecord> run;
    if (s.params.source == proto::CalSource::on_device_ga)
      run = ctx.daemon.records().find(serial, b->info().boot_id, s.params.dataset_id, "on_device");
    else if (s.params.source == proto::CalSource::host_upload)
      run = ctx.daemon.records().find_number(serial, s.params.dataset_id);
    if (run) {
      const std::string now = utc_now();
      ctx.daemon.records().write_json(*run, "store.json",
                                      {{"stored_utc", now}, {"slot", st.slot},
                                       {"sequence", st.sequence}, {"calibration", to_json(s)}});
      RunUpdate u;
      u.stored_utc = now;
      ctx.daemon.records().update(*run, u);
      out["run_id"] = run->run_id;
    }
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

asio::awaitable<ojson> cmd_cancel(CommandContext& ctx) {
  ctx.allow({});
  auto b = ctx.online_board();
  const link::Response r = co_await b->call_patiently(proto::CalCancel{}, kPatience);
  require_reply(*b, "cannot cancel", r);
  proto::Ack ack;
  (void)r.decode(ack);
  co_return ojson{{"board", b->id()}, {"dataset_id", ack.value}};
}

asio::awaitable<ojson> cmd_turntable(CommandContext& ctx) {
  ctx.allow({"heading", "pitch", "roll", "resume"});
  auto b = ctx.online_board();
  if ((b->info().capabilities & proto::capability::turntable) == 0)
    throw CommandError("unsupported", "board " + b->id() + " has no turntable (emulator only)");
  proto::Turntable req;
  if (ctx.get_bool("resume", false)) {
    req.mode = proto::TurntableMode::resume_manoeuvre;
  } else {
    if (!ctx.has("heading"))
      throw CommandError("bad_parameter", "turntable: give heading (and pitch, roll) or resume");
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
