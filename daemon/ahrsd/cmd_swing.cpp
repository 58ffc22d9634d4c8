// swing: the compass swing of the paper's section 7 (Table 4). For each reference heading the
// board is brought there (the emulator's turntable, or a technician answering swing_prompt with
// swing_continue), the daemon waits until the streamed samples say the board is still for
// `settle_s` of device time, averages `average` headings on the circle and records reference,
// AHRS and error. With `nmea` the reference is a live compass on a second serial port. The
// result goes into a "swing" record linked to the board's calibration record, and optionally
// into out/swing.csv and out/swing.json.
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <map>

#include "ahrs/error.hpp"
#include "ahrs/hostcal/atomic_file.hpp"
#include "ahrs/swing/nmea_source.hpp"
#include "ahrs/swing/swing.hpp"
#include "board.hpp"
#include "commands.hpp"
#include "daemon.hpp"
#include "json_msg.hpp"
#include "run_files.hpp"

namespace ahrs::ahrsd {
namespace {

// The mean of one swing entry's headings. Headings spread round the whole circle have none: the
// swing fails there (a measurement gone wrong, not a bad parameter).
swing::CircularStats entry_mean(const std::vector<double>& deg, const std::string& what) {
  try {
    return swing::circular_mean(deg);
  } catch (const Error& e) {
    throw control::error("failed", what + ": " + e.what());
  }
}

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr Millis kPatience{5000};
constexpr double kPi = 3.14159265358979323846;

std::string deg_text(double d) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%05.1f°", d);
  return buf;
}

struct Params {
  std::vector<swing::Reference> table;
  double settle_s, timeout_s, max_rate, max_spread;
  uint64_t average;
  swing::Limits limits;
  std::optional<double> declination;
  std::string nmea;
  bool interactive, use_turntable;
};

Params read_params(CommandContext& ctx) {
  // The daemon (often root) creates files only in its data directory: a path a client picks
  // could make it write where the client itself cannot.
  if (ctx.has("out"))
    throw control::error("bad_parameter",
                         "swing: parameter out: ahrsd writes only in its data directory (the run's "
                         "record); `ahrsctl swing --out DIR` writes the files itself");
  ctx.allow({"reference", "settle_s", "average", "limits", "declination", "nmea",
             "interactive", "use_turntable", "timeout_s", "max_rate", "max_spread"});
  Params p;
  p.settle_s = ctx.get_number("settle_s", 2.0, 0.0, 600.0);
  p.timeout_s = ctx.get_number("timeout_s", 60.0, 1.0, 86400.0);
  p.max_rate = ctx.get_number("max_rate", 1.0, 0.001, 1000.0);
  p.max_spread = ctx.get_number("max_spread", 3.0, 0.001, 180.0);
  p.average = ctx.get_uint("average", swing::kDefaultAverage, 1, 100000);
  if (ctx.has("declination")) p.declination = ctx.get_number("declination", 0, -180.0, 180.0);
  p.nmea = ctx.get_string("nmea", "");
  p.interactive = ctx.get_bool("interactive", false);
  p.use_turntable = ctx.get_bool("use_turntable", true);
  const nlohmann::json& req = ctx.request();
  if (ctx.has("limits")) {
    const auto& l = req.at("limits");
    if (!l.is_object())
      throw control::error("bad_parameter",
                           "swing: parameter limits: expected {\"rms\": DEG, \"max\": DEG}");
    for (const auto& [k, v] : l.items()) {
      if ((k != "rms" && k != "max") || !v.is_number() || !(v.get<double>() > 0))
        throw control::error("bad_parameter",
                             "swing: parameter limits: '" + k +
                                 "' must be rms or max with a positive number of degrees");
      (k == "rms" ? p.limits.rms : p.limits.max) = v.get<double>();
    }
  }
  if (!ctx.has("reference")) {
    p.table = swing::default_reference();
  } else {
    const auto& t = req.at("reference");
    if (!t.is_array() || t.empty())
      throw control::error("bad_parameter",
                           "swing: parameter reference: expected a non-empty list of headings");
    for (size_t i = 0; i < t.size(); ++i) {
      const auto& e = t[i];
      const auto& h = e.is_object() ? e.value("heading", nlohmann::json()) : e;
      const std::string where = "swing: parameter reference[" + std::to_string(i) + "]: ";
      if (!h.is_number() || !std::isfinite(h.get<double>()) || h.get<double>() < 0 || h.get<double>() >= 360)
        throw control::error("bad_parameter", where + "expected a heading in [0, 360)");
      std::string label;
      if (e.is_object() && e.contains("label")) {
        if (!e["label"].is_string())
          throw control::error("bad_parameter", where + "label must be a string");
        label = e["label"].get<std::string>();
      }
      p.table.push_back({h.get<double>(), label});
    }
  }
  // The deviation fit needs five well-spread headings: say so before anyone turns a board.
  std::vector<double> ref, zero(p.table.size(), 0.0);
  for (const auto& r : p.table) ref.push_back(r.heading_deg);
  try {
    (void)swing::fit_deviation(ref, zero);
  } catch (const Error& e) {
    throw control::error("bad_parameter", std::string("swing: parameter reference: ") + e.what());
  }
  return p;
}

// Sliding window of the newest samples over settle_s of device time. The board is still when
// the window spans settle_s, no sample in it turned faster than max_rate, and the headings'
// circular spread is under max_spread.
class Stillness {
 public:
  Stillness(double settle_s, double max_rate, double max_spread)
      : span_us_(static_cast<uint64_t>(settle_s * 1e6)), max_rate_(max_rate), max_spread_(max_spread) {}
  void add(const proto::HeadingSample& h) {
    last_rate_ = h.gyro_rate_dps;
    if (h.gyro_rate_dps > max_rate_) {  // moving: start again
      reset();
      return;
    }
    const double a = h.heading_deg * kPi / 180.0;
    window_.push_back({h.device_time_us, std::sin(a), std::cos(a)});
    s_ += std::sin(a);
    c_ += std::cos(a);
    while (window_.size() > 1 && h.device_time_us - window_[1].t >= span_us_) {
      s_ -= window_.front().s;
      c_ -= window_.front().c;
      window_.pop_front();
    }
  }
  double spread() const {
    if (window_.empty()) return 180.0;
    const double n = static_cast<double>(window_.size());
    const double r = std::min(1.0, std::hypot(s_ / n, c_ / n));
    return r > 0 ? std::sqrt(-2.0 * std::log(r)) * 180.0 / kPi : 180.0;
  }
  bool still() const {
    return !window_.empty() && window_.back().t - window_.front().t >= span_us_ &&
           spread() <= max_spread_;
  }
  double last_rate() const { return last_rate_; }
  void reset() {
    window_.clear();
    s_ = c_ = 0;
  }

 private:
  struct Item {
    uint64_t t;
    double s, c;
  };
  std::deque<Item> window_;
  double s_ = 0, c_ = 0;
  uint64_t span_us_;
  double max_rate_, max_spread_, last_rate_ = 0;
};

class Swing {
 public:
  Swing(CommandContext& ctx, Board& b, const Params& p) : ctx_(ctx), b_(b), p_(p) {}

  bool turntable = false;
  std::shared_ptr<swing::NmeaSource> nmea;
  std::shared_ptr<SwingPrompt> prompt;
  std::shared_ptr<Mailbox<proto::HeadingSample>> headings;
  bool all_calibrated = true;

  asio::awaitable<proto::HeadingSample> next() {
    auto h = co_await headings->pop(std::chrono::seconds(5));
    if (!h) {
      if (headings->closed())
        throw control::error(b_.gone_code(), "board " + b_.id() + ": stopped: " + b_.gone_reason());
      throw control::error("board_offline", "board " + b_.id() +
                                                ": swing: no heading sample for 5 s (board " +
                                                link::state_name(b_.state()) + ")");
    }
    if (ctx_.client_gone())
      throw control::error("failed", "board " + b_.id() + ": swing: the client went away");
    if (nmea && !nmea->error().empty()) throw control::error("failed", nmea->error());
    co_return *h;
  }

  // Until the technician answers (interactive), or the compass reads near the target.
  asio::awaitable<void> wait_for_board(size_t i, const swing::Reference& ref) {
    prompt->waiting = true;
    prompt->continued = false;
    prompt->index = i;
    prompt->target = ref.heading_deg;
    struct Done {
      SwingPrompt& w;
      ~Done() { w.waiting = false; }
    } done{*prompt};
    const std::string where = ref.label.empty() ? "" : " (" + ref.label + ")";
    ctx_.event("swing_prompt", {{"index", i}, {"count", p_.table.size()}, {"target", ref.heading_deg},
                                {"label", ref.label}, {"token", prompt->token},
                                {"wait_for", p_.interactive ? "swing_continue" : "nmea"},
                                {"message", "turn the board to " + deg_text(ref.heading_deg) + where +
                                                (p_.interactive ? ", then press Enter" : ", the swing goes on once the reference compass reads it")}});
    uint64_t t0 = 0;
    for (;;) {
      const proto::HeadingSample h = co_await next();
      if (t0 == 0) t0 = h.device_time_us;
      if (prompt->continued) co_return;
      if (!p_.interactive && nmea && !nmea->readings().empty() &&
          std::abs(swing::heading_error(ref.heading_deg, nmea->readings().back().magnetic_deg)) <=
              10.0)
        co_return;
      if (!p_.interactive && (h.device_time_us - t0) * 1e-6 > p_.timeout_s)
        throw control::error("failed",
                             "board " + b_.id() + ": swing entry " + std::to_string(i + 1) + " (" +
                                 deg_text(ref.heading_deg) +
                                 "): the reference compass did not come within 10° of it in " +
                                 std::to_string(static_cast<int>(p_.timeout_s)) + " s");
    }
  }

  asio::awaitable<swing::Row> measure(size_t i, const swing::Reference& ref, ojson& extra) {
    if (turntable) {
      proto::Turntable t;
      t.mode = proto::TurntableMode::hold;
      t.heading_deg = static_cast<float>(ref.heading_deg);
      // Named, not temporaries: GCC 12 mishandles non-trivial temporaries in co_await expressions.
      const link::Response moved = co_await b_.call_patiently(t, kPatience);
      require_reply(b_, "swing: turntable", moved);
      // What waited in the queue was sampled before the move.
      while (headings->size() > 0) (void)co_await headings->pop(std::chrono::seconds(0));
      ctx_.event("swing_move", {{"index", i}, {"count", p_.table.size()}, {"target", ref.heading_deg},
                                {"label", ref.label}, {"by", "turntable"}});
    } else {
      co_await wait_for_board(i, ref);
    }
    Stillness still(p_.settle_s, p_.max_rate, p_.max_spread);
    uint64_t t0 = 0;
    for (;;) {
      const proto::HeadingSample h = co_await next();
      if (t0 == 0) t0 = h.device_time_us;
      // A turntable move starts at zero rate: its first 0.5 s cannot tell a still board.
      if (turntable && h.device_time_us - t0 < 500000) continue;
      still.add(h);
      if (still.still()) break;
      if ((h.device_time_us - t0) * 1e-6 > p_.timeout_s) {
        char buf[256];
        std::snprintf(buf, sizeof buf, "the board was not still for %.1f s within %.0f s of device time "
                      "(last gyro rate %.2f °/s, heading spread %.2f°; limits %.2f °/s, %.2f°)",
                      p_.settle_s, p_.timeout_s, still.last_rate(), still.spread(), p_.max_rate, p_.max_spread);
        throw control::error("failed", "board " + b_.id() + ": swing entry " +
                                           std::to_string(i + 1) + " (" +
                                           deg_text(ref.heading_deg) + "): " + buf);
      }
    }
    // Average while still; the compass readings that arrive meanwhile are the live reference.
    const auto start = Clock::now();
    std::vector<double> samples;
    bool calibrated = true;
    while (samples.size() < p_.average) {
      const proto::HeadingSample h = co_await next();
      if (h.gyro_rate_dps > p_.max_rate)
        throw control::error("failed", "board " + b_.id() + ": swing entry " +
                                           std::to_string(i + 1) +
                                           ": the board moved while its heading was averaged (" +
                                           std::to_string(h.gyro_rate_dps) + " °/s)");
      samples.push_back(h.heading_deg);
      calibrated = calibrated && h.calibrated;
    }
    all_calibrated = all_calibrated && calibrated;
    const std::string entry = "board " + b_.id() + ": swing entry " + std::to_string(i + 1);
    const swing::CircularStats ahrs = entry_mean(samples, entry + ": the board's headings");
    swing::Row row{ref.heading_deg, ahrs.mean_deg, 0, ahrs.spread_deg, ref.label};
    extra = {{"target", ref.heading_deg}, {"samples", samples.size()}, {"calibrated", calibrated}};
    if (nmea) {
      // A short average may fall between two sentences: wait (still) for the next one.
      std::vector<double> refs;
      for (const auto deadline = Clock::now() + std::chrono::seconds(3); Clock::now() < deadline;) {
        for (const auto& [t, deg] : nmea->readings())
          if (t >= start) refs.push_back(deg);
        if (!refs.empty()) break;
        const proto::HeadingSample h = co_await next();
        if (h.gyro_rate_dps > p_.max_rate) break;
      }
      if (refs.empty())
        throw control::error("failed", "nmea " + nmea->path() +
                                           ": no heading sentence within 3 s of averaging the "
                                           "board's heading" +
                                           nmea->rejected_text());
      const swing::CircularStats r = entry_mean(refs, entry + ": nmea " + nmea->path());
      row.reference_deg = r.mean_deg;
      extra["nmea_sentences"] = refs.size();
      extra["nmea_spread"] = r.spread_deg;
    }
    row.error_deg = swing::heading_error(row.reference_deg, row.heading_deg);
    co_return row;
  }

 private:
  CommandContext& ctx_;
  Board& b_;
  const Params& p_;
};

std::string rows_csv(const std::vector<swing::Row>& rows, const ojson& extra) {
  std::string out = "index,label,target_deg,reference_deg,heading_deg,error_deg,spread_deg,samples\n";
  char buf[256];
  for (size_t i = 0; i < rows.size(); ++i) {
    const swing::Row& r = rows[i];
    std::snprintf(buf, sizeof buf, ",%.3f,%.4f,%.4f,%.4f,%.4f,%llu\n", extra[i]["target"].get<double>(),
                  r.reference_deg, r.heading_deg, r.error_deg, r.spread_deg,
                  static_cast<unsigned long long>(extra[i]["samples"].get<uint64_t>()));
    std::string label = r.label;
    for (char& c : label)
      if (c == ',' || c == '"' || c == '\n') c = ' ';
    out += std::to_string(i) + "," + label + buf;  // from 0, as the rows of swing.json
  }
  return out;
}

// The record of the calibration the board applies now (as store finds it), if this daemon has it.
asio::awaitable<std::optional<RunRecord>> calibration_record(CommandContext& ctx, Board& b) {
  const link::Response g = co_await b.call_patiently(proto::CalGet{}, kPatience);
  proto::CalStateReply s;
  if (!g.decode(s) || s.state == proto::CalState::none) co_return std::nullopt;
  const std::string serial = b.info().serial;
  if (s.params.source == proto::CalSource::on_device_ga)
    co_return ctx.daemon.records().find(serial, b.info().boot_id, s.params.dataset_id, "on_device");
  if (s.params.source == proto::CalSource::host_upload)
    co_return ctx.daemon.records().find_number(serial, s.params.dataset_id);
  co_return std::nullopt;
}

asio::awaitable<ojson> run_swing(CommandContext& ctx, Board& b, Swing& sw, const Params& p) {
  const std::string started = utc_now();
  std::vector<swing::Row> rows;
  ojson extra = ojson::array(), row_json = ojson::array();
  for (size_t i = 0; i < p.table.size(); ++i) {
    ojson x;
    const swing::Row r = co_await sw.measure(i, p.table[i], x);
    rows.push_back(r);
    ojson j{{"index", i}, {"label", r.label}, {"reference", r.reference_deg}, {"heading", r.heading_deg},
            {"error", r.error_deg}, {"spread", r.spread_deg}};
    for (auto& [k, v] : x.items()) j[k] = v;
    extra.push_back(x);
    row_json.push_back(j);
    ojson e = j;
    e["count"] = p.table.size();
    ctx.event("swing_row", e);
  }
  swing::Summary s{};
  try {
    s = swing::summarise(rows, p.limits);
  } catch (const Error& e) {
    throw control::error("failed", "board " + b.id() + ": swing: " + e.what());
  }
  const swing::Coefficients& c = s.coefficients;
  ojson out{{"board", b.id()},
            {"reference_source", sw.nmea ? "nmea" : "table"},
            {"moved_by", sw.turntable ? "turntable" : "technician"},
            {"rows", row_json},
            {"rms", s.rms},
            {"max", s.max_abs},
            {"mean", s.mean},
            {"coefficients", {{"A", c.A}, {"B", c.B}, {"C", c.C}, {"D", c.D}, {"E", c.E}}},
            {"pass", s.pass},
            {"limits", {{"rms", p.limits.rms}, {"max", p.limits.max}}},
            {"calibrated", sw.all_calibrated},
            {"settle_s", p.settle_s},
            {"average", p.average}};
  if (sw.nmea)
    out["nmea"] = {{"port", p.nmea}, {"sentence", sw.nmea->sentence()},
                   {"accepted", sw.nmea->good()}, {"rejected", sw.nmea->bad()}};
  if (p.declination) out["declination"] = *p.declination;
  out["finished_utc"] = utc_now();

  // The records: a run of kind swing, linked to the calibration it measured, whose folder gets
  // a copy too.
  Records& records = ctx.daemon.records();
  const std::optional<RunRecord> cal = co_await calibration_record(ctx, b);
  RunLog log(records, records.begin_run(b.info().serial, "swing"), b, started);
  const RunRecord& rec = log.rec();
  out["run_id"] = rec.run_id;
  out["record"] = rec.dir;
  out["calibration_run"] = cal ? ojson(cal->run_id) : ojson(nullptr);
  const std::string csv = rows_csv(rows, extra);
  records.write_json(rec, "board.json", board_json(b));
  records.write_json(rec, "swing.json", out);
  records.write_text(rec, "swing.csv", csv);
  if (cal) records.write_json(*cal, "swing-" + rec.run_id + ".json", out);
  RunUpdate u;
  u.method = sw.nmea ? "nmea" : "table";
  if (cal) u.linked_run = cal->run_id;
  log.finish(s.pass ? "pass" : "fail", "", {{"calibration_run", out["calibration_run"]}}, u);
  // The table as in the record's swing.csv, for a client that wants its own copy (the daemon
  // writes nowhere but its data directory: ahrsctl swing --out writes with the user's rights).
  out["swing_csv"] = csv;
  co_return out;
}

asio::awaitable<ojson> cmd_swing(CommandContext& ctx) {
  const Params p = read_params(ctx);
  auto b = ctx.online_board(true);
  Swing sw(ctx, *b, p);
  sw.turntable = p.use_turntable && (b->info().capabilities & proto::capability::turntable) != 0;
  if (!sw.turntable && p.nmea.empty() && !p.interactive) {
    const bool has_table = (b->info().capabilities & proto::capability::turntable) != 0;
    throw control::error(
        "failed", "board " + b->id() + ": swing: nobody can turn the board: " +
                      std::string(has_table ? "its turntable is not to be used (manual swing), "
                                            : "it has no turntable, ") +
                      "no nmea reference compass was given and the client cannot "
                      "answer prompts (not a terminal)");
  }
  const Board::Claim claim = b->claim("swing");

  if (!p.nmea.empty()) {
    std::string error;
    sw.nmea = swing::NmeaSource::start(ctx.daemon.io().get_executor(), p.nmea, p.declination,
                                       error);
    if (!sw.nmea) throw control::error("failed", error);
  }
  const swing::NmeaStopper stop_nmea{sw.nmea};
  sw.prompt = std::make_shared<SwingPrompt>();
  sw.prompt->token = b->id() + "-" + std::to_string(Clock::now().time_since_epoch().count() % 1000000007);
  ctx.daemon.swing_prompts()[b->id()] = sw.prompt;

  const Board::HeadingOptions magnetic{};  // one heading per sensor sample
  const auto subscribed = co_await b->subscribe_heading(magnetic);
  sw.headings = subscribed.mailbox();

  if (sw.nmea) {
    // The first sentence: a compass that is silent or speaks HDT without a declination is
    // found out before anyone turns the board.
    for (int tries = 0; tries < 50 && sw.nmea->good() == 0 && sw.nmea->error().empty() &&
                        !sw.nmea->ended();
         ++tries)
      (void)co_await sw.headings->pop(std::chrono::milliseconds(100));
    if (!sw.nmea->error().empty()) throw control::error("failed", sw.nmea->error());
    if (sw.nmea->good() == 0)
      throw control::error("failed", "nmea " + p.nmea +
                                         ": no valid heading sentence (HDG, HDM, HDT) within 5 s" +
                                         sw.nmea->rejected_text());
  }

  std::exception_ptr error;
  ojson out;
  try {
    ojson result = co_await run_swing(ctx, *b, sw, p);
    out = std::move(result);
  } catch (...) {
    error = std::current_exception();
  }
  ctx.daemon.swing_prompts().erase(b->id());
  if (sw.turntable) {
    // Back to the calibration manoeuvre, as the turntable found it.
    proto::Turntable t;
    t.mode = proto::TurntableMode::resume_manoeuvre;
    (void)co_await b->call_patiently(t, kPatience);
  }
  if (error) std::rethrow_exception(error);
  co_return out;
}

// The technician's Enter at a swing_prompt.
asio::awaitable<ojson> cmd_swing_continue(CommandContext& ctx) {
  ctx.allow({"token"});
  auto b = ctx.board();
  auto& prompts = ctx.daemon.swing_prompts();
  auto it = prompts.find(b->id());
  std::shared_ptr<SwingPrompt> w = it == prompts.end() ? nullptr : it->second.lock();
  if (!w) throw control::error("failed", "board " + b->id() + ": no swing is running");
  if (ctx.has("token") && ctx.get_string("token", "") != w->token)
    throw control::error(
        "failed", "board " + b->id() + ": swing_continue: token does not match the running swing");
  if (!w->waiting)
    throw control::error("failed", "board " + b->id() + ": the swing is not waiting at a prompt");
  w->continued = true;
  co_return ojson{{"board", b->id()}, {"index", w->index}, {"target", w->target}};
}

}  // namespace

void register_swing_commands(CommandTable& t) {
  t["swing"] = cmd_swing;
  t["swing_continue"] = cmd_swing_continue;
}

}  // namespace ahrs::ahrsd
