// calibrate: on the device (the board collects its dataset and runs the GA; the daemon follows
// its progress and records the run), or on the host (cmd_calibrate_host.cpp).
#include <spdlog/spdlog.h>

#include <random>
#include <variant>

#include "ahrs/core/ga.hpp"
#include "ahrs/core/refine.hpp"
#include "ahrs/core/vertical.hpp"
#include "board.hpp"
#include "commands.hpp"
#include "daemon.hpp"
#include "gates.hpp"
#include "json_msg.hpp"
#include "plausibility.hpp"
#include "replay.hpp"
#include "run_files.hpp"

namespace ahrs::ahrsd {
namespace {

constexpr Millis kPatience{15000};
constexpr Millis kRebootWait{60000};

uint64_t random_seed() {
  static std::random_device device;
  return 1 + (static_cast<uint64_t>(device()) % 0xfffffffeu);
}

}  // namespace

core::GaSettings ga_request(CommandContext& ctx, uint32_t samples, uint32_t generations) {
  core::GaSettings g = core::preset_paper();
  g.generations = generations;
  g.seed = ctx.has("seed") ? ctx.get_uint("seed", 1, 0, UINT64_MAX) : random_seed();
  g.generations =
      static_cast<uint32_t>(ctx.get_uint("generations", g.generations, 1, core::kMaxGenerations));
  g.population = static_cast<uint32_t>(
      ctx.get_uint("population", g.population, core::kMinPopulation, core::kMaxPopulation));
  g.subset = static_cast<uint32_t>(
      ctx.get_uint("subset", g.subset, core::kMinSubset, core::kMaxSubset));
  g.elite = static_cast<uint32_t>(ctx.get_uint("elite", g.elite, 0, core::kMaxElite));
  // The accelerometer term (the dip's constancy) with this weight; 0: the paper's fitness.
  g.dip_weight = static_cast<float>(ctx.get_number("accel_weight", 0.0, 0.0, 100.0));
  // A host GA on its noise-weighted form, as the board's GA alone (an on-device run's settings
  // are the board's mapping of cal_start, which this flag does not enter).
  g.noise_weighted = true;
  if (g.subset > samples)
    throw control::error("bad_parameter", "calibrate: subset " + std::to_string(g.subset) +
                                              " is larger than samples " + std::to_string(samples));
  if (g.elite + 2 > g.population)
    throw control::error("bad_parameter", "calibrate: elite " + std::to_string(g.elite) +
                                              " must be at most population - 2 (" +
                                              std::to_string(g.population - 2) + ")");
  if (g.generations < g.archive_interval)
    throw control::error("bad_parameter", "calibrate: generations " +
                                              std::to_string(g.generations) +
                                              " must be at least the archive interval (" +
                                              std::to_string(g.archive_interval) + ")");
  if (core::validate(g) != core::Status::ok)
    throw control::error("bad_parameter", "calibrate: the GA settings are out of range");
  return g;
}

namespace {

ojson progress_json(const proto::CalProgress& p) {
  return ojson{{"phase", enum_name(p.phase)},
               {"dataset_id", p.dataset_id},
               {"samples", p.samples_collected},
               {"samples_target", p.samples_target},
               {"coverage", p.coverage},
               {"generation", p.generation},
               {"generations", p.generations},
               {"best_fitness", p.best_fitness},
               {"mutation_step", p.mutation_step},
               {"elapsed_s", p.elapsed_us * 1e-6}};
}

bool ended(proto::CalPhase p) {
  return p == proto::CalPhase::done || p == proto::CalPhase::failed ||
         p == proto::CalPhase::cancelled;
}

// The code of a run that ended without a usable result: a quality gate, a cancel, or another
// failure of the calibration.
std::string failure_code(proto::ErrorCode status) {
  if (status == proto::ErrorCode::cancelled) return "cancelled";
  return proto::is_quality_gate(status) ? "gate_refused" : "calibration_failed";
}

// --- On the device --------------------------------------------------------------------------

asio::awaitable<proto::CalProgress> cal_status(Board& b) {
  const link::Response r = co_await b.call_patiently(proto::CalStatus{}, kPatience);
  require_reply(b, "cal_status", r);
  proto::CalProgress p;
  std::string why;
  if (!r.decode(p, &why)) throw control::error("internal", "board " + b.id() + ": " + why);
  co_return p;
}

// The run a cal_start began: its dataset_id, and the boot of the board that runs it.
struct StartedRun {
  uint32_t dataset_id = 0;
  uint32_t boot_id = 0;
};

// Sends cal_start and returns the new run. When the board drops out before the ack arrives,
// the start may or may not have happened: the daemon asks the board when it is back, and adopts
// the run it finds running instead of starting a second one. A board that restarted meanwhile
// has no run: the next cal_start starts it there, so the run's boot is the one that answered
// (the one before the start would call the run lost at its first status check, while the board
// goes on and applies it).
template <class Start>  // proto::CalStart or proto::CalStartVertical
asio::awaitable<StartedRun> start_run(Board& b, const Start& start) {
  const proto::CalProgress at_start = co_await cal_status(b);  // (GCC 12: not in parentheses)
  const uint32_t before = at_start.dataset_id;
  for (int attempt = 0; attempt < 3; ++attempt) {
    const link::Response r = co_await b.call(start);
    if (r.ok()) {
      proto::Ack ack;
      (void)r.decode(ack);
      co_return StartedRun{ack.value, b.info().boot_id};
    }
    if (r.outcome == link::Outcome::nack && r.nack.code == proto::ErrorCode::busy)
      throw control::error("board_busy",
                           "board " + b.id() + ": a calibration is already running on it");
    if (r.outcome != link::Outcome::offline && r.outcome != link::Outcome::closed)
      require_reply(b, "cannot start the calibration", r);
    if (!co_await b.wait_online(kPatience)) require_reply(b, "cannot start the calibration", r);
    const proto::CalProgress p = co_await cal_status(b);
    if (p.dataset_id != before && !ended(p.phase) && p.phase != proto::CalPhase::idle)
      co_return StartedRun{p.dataset_id, b.info().boot_id};
  }
  throw control::error("board_offline", "board " + b.id() + ": cal_start got no answer");
}

// The client went away from a run it did not start detached: the board is told to cancel, once
// (its cal_result with status cancelled ends the run). A `cancel` request tells the board itself.
asio::awaitable<void> cancel_if_asked(CommandContext& ctx, Board& b, bool detach, bool& sent) {
  if (sent || b.cancel_requested() || detach || !ctx.client_gone()) co_return;
  sent = true;
  b.request_cancel("the client went away (the run was not started detached)");
  spdlog::info("board {}: cancelling the on-device run: {}", b.id(), b.cancel_reason());
  const link::Response r = co_await b.call_patiently(proto::CalCancel{}, kPatience);
  (void)r;  // nack not_running: it ended meanwhile, and its result says how
}

// Follows the run to its cal_result: events, or asking the board after a second without one.
asio::awaitable<proto::CalResult> await_result(CommandContext& ctx, Board& b, uint32_t id,
                                               uint32_t boot, bool detach,
                                               Mailbox<CalEvent>& watcher) {
  bool cancel_sent = false;
  bool ending = false;  // the board said the run ended: its cal_result should follow at once
  for (;;) {
    co_await cancel_if_asked(ctx, b, detach, cancel_sent);
    auto ev = co_await watcher.pop(ending ? Millis(150) : Millis(1000));
    if (watcher.closed() && b.retired())
      throw control::error("board_offline", "board " + b.id() + ": run " + std::to_string(id) +
                                                " is lost: " + b.gone_reason());
    if (watcher.closed())
      throw control::error("shutting_down", "ahrsd is shutting down: board " + b.id() +
                                                " goes on with run " + std::to_string(id) +
                                                "; ahrsctl verify fetches it after a restart");
    if (ev) {
      if (const auto* p = std::get_if<proto::CalProgress>(&*ev)) {
        if (p->dataset_id == id) {
          ctx.event("progress", progress_json(*p));
          ending = ended(p->phase);
        }
      } else if (const auto* r = std::get_if<proto::CalResult>(&*ev)) {
        if (r->dataset_id == id) co_return *r;
      }
      continue;
    }
    // No event for a second, or no cal_result soon after the run ended (lost, or the board
    // dropped out): ask.
    ending = false;
    if (!b.online() && !co_await b.wait_online(kRebootWait) && b.retired())
      throw control::error("board_offline", "board " + b.id() + ": run " + std::to_string(id) +
                                                " is lost: " + b.gone_reason());
    if (!b.online())
      throw control::error("board_offline", "board " + b.id() + ": the link was lost during run " +
                                                std::to_string(id) + " (offline for " +
                                                std::to_string(kRebootWait.count() / 1000) + " s)");
    if (b.info().boot_id != boot)
      throw control::error("board_rebooted", "board " + b.id() + " rebooted during run " +
                                                 std::to_string(id) + ": the run is lost");
    const proto::CalProgress p = co_await cal_status(b);
    if (p.dataset_id != id)
      throw control::error("failed",
                           "board " + b.id() + ": another run replaced run " + std::to_string(id));
    ctx.event("progress", progress_json(p));
    if (ended(p.phase)) {
      const link::Response r = co_await b.call_patiently(proto::CalResultGet{}, kPatience);
      require_reply(b, "cal_result_get", r);
      proto::CalResult res;
      std::string why;
      if (!r.decode(res, &why)) throw control::error("internal", "board " + b.id() + ": " + why);
      if (res.dataset_id == id) co_return res;
    }
  }
}

// Why a run that ended on the board without a usable result failed, in plain words.
std::string device_failure(const Board& b, const proto::CalResult& res) {
  if (res.status == proto::ErrorCode::cancelled)
    return "cancelled" + (b.cancel_requested() ? " (" + b.cancel_reason() + ")" : std::string(" on the board")) +
           ": nothing was applied";
  std::string why = gate_sentence(res.status);
  if (proto::is_quality_gate(res.status)) {
    why = "quality gate: " + why;
    const std::string rest = reasons_sentence(res.quality_reasons & ~proto::quality_bit(res.status));
    if (!rest.empty()) why += "; also " + rest;
  }
  return why;
}

// The name runs and results give an on-device method: ga+lm (the GA, then the board's
// refinement) or ga (the paper's GA alone).
const char* device_method_name(const proto::CalStart& start) {
  return start.method == proto::CalMethod::on_device_ga_lm ? "ga+lm" : "ga";
}

// The result file of an on-device run: the board's result, in the units of the sensor too.
// data: the run's dataset as downloaded (nullptr when it could not be), for the dip.
ojson device_result_file(const Board& b, const proto::CalResult& res, const proto::CalStart& start,
                         const core::Dataset* data) {
  ojson board_result = to_json(res);
  board_result["quality_reasons_names"] = quality_reason_names(res.quality_reasons);
  if (res.quality_reasons != 0) board_result["quality_reasons_text"] = reasons_sentence(res.quality_reasons);
  if (!(res.scale > 0.0f))
    return ojson{{"method", device_method_name(start)}, {"status", enum_name(res.status)},
                 {"board_result", board_result}};
  core::Genes g{};
  for (int i = 0; i < 9; ++i) g.s[i] = res.genes[i];
  const core::Normalisation n{{res.centre[0], res.centre[1], res.centre[2]}, res.scale};
  core::FitnessSummary f{};
  f.sse = res.sse;
  f.rms = res.rms;
  f.mean_abs = res.mean_abs;
  f.count = res.dataset_count;
  ojson out = result_json(device_method_name(start), g, n, b.info().mag_scale, f, res.dataset_count, res.generations,
                          res.seed, res.elapsed_us * 1e-3, result_dip_deg(g, n, data, res.gene_mask),
                          {{"board_result", board_result},
                           {"gene_mask", res.gene_mask},
                           {"coverage", res.coverage},
                           {"accelerometer_term", start.use_accelerometer}});
  if (res.status != proto::ErrorCode::ok) out["status"] = enum_name(res.status);
  return out;
}

asio::awaitable<ojson> follow_device_run(CommandContext& ctx, Board& b, RunLog& log,
                                         const proto::CalStart& start, bool detach,
                                         const std::optional<PlaceCheck>& place,
                                         std::optional<float> sin_inclination) {
  Records& records = ctx.daemon.records();
  const RunRecord& rec = log.rec();
  auto watcher = b.watch_calibration();
  const proto::CalStartVertical vertical{start, sin_inclination.value_or(0.0f)};
  const StartedRun started =
      sin_inclination ? co_await start_run(b, vertical) : co_await start_run(b, start);
  const uint32_t id = started.dataset_id;
  const uint32_t boot = started.boot_id;
  RunUpdate u;
  u.dataset_id = id;
  u.boot_id = boot;
  u.seed = static_cast<int64_t>(start.seed);
  u.method = device_method_name(start);
  records.update(rec, u);
  ctx.event("started", {{"board", b.id()}, {"run_id", rec.run_id}, {"dataset_id", id},
                        {"seed", start.seed}, {"samples", start.dataset_size},
                        {"generations", start.generations}, {"detached", detach}, {"record", rec.dir}});
  const proto::CalResult res = co_await await_result(ctx, b, id, boot, detach, *watcher);
  const bool ok = res.status == proto::ErrorCode::ok;

  // The dataset, for the record and for a later replay.
  ctx.event("progress", {{"phase", "download"}, {"samples", 0}, {"samples_target", res.dataset_count}});
  std::optional<FetchedDataset> fetched;
  std::string fetch_error;
  try {
    // Named, not a temporary: GCC 12 mishandles non-trivial temporaries in co_await
    // expressions (destroyed twice), so none is ever written there.
    const std::function<void(uint32_t, uint32_t)> report = [&](uint32_t n, uint32_t total) {
      if (n == total || n % 400 < 20)
        ctx.event("progress", {{"phase", "download"}, {"samples", n}, {"samples_target", total}});
    };
    fetched = co_await fetch_dataset(b, id, report);
  } catch (const Error& e) {
    fetch_error = e.what();
  }
  // Outside the try: a record that cannot be written fails the run, it is no download error.
  if (fetched) records.write_text(rec, "dataset.csv", dataset_csv(*fetched->data));
  ojson result_file = device_result_file(b, res, start, fetched ? fetched->data.get() : nullptr);
  std::string implausible;
  std::string status = ok ? "ok" : enum_name(res.status);
  if (ok && place && !fetched) {
    // The dip needs the dataset: fail closed rather than pass on the field strength alone.
    status = "unchecked";
    implausible = "the calibration could not be checked at " + place->location +
                  ": the dataset could not be downloaded (" + fetch_error + ")";
  } else if (ok && place) {
    const Plausibility p = check_plausibility(*place, result_file);
    result_file["location"] = p.record;
    if (!p.refusal.empty()) {
      status = "implausible";
      implausible = "the calibration is not plausible at " + place->location + ": " + p.refusal;
    }
  }
  records.write_json(rec, "result.json", result_file);
  const std::string why = !ok ? device_failure(b, res) : implausible;
  log.finish(status, why,
             {{"dataset_id", id}, {"seed", start.seed},
              {"dataset_file", fetched ? ojson("dataset.csv") : ojson(nullptr)},
              {"dataset_error", fetch_error.empty() ? ojson(nullptr) : ojson(fetch_error)}});
  if (!ok)
    throw control::error(failure_code(res.status), "board " + b.id() + ": calibration failed: " +
                                                       why + " (run " + rec.run_id + ")");
  if (!implausible.empty())
    throw control::error("gate_refused",
                         "board " + b.id() + ": " + implausible + " (run " + rec.run_id +
                             "; the board applies it until it is reset, it cannot be "
                             "stored): check the place, the date and for iron nearby");
  ojson out{{"board", b.id()}, {"mode", "device"}, {"run_id", rec.run_id}, {"record", rec.dir},
            {"dataset_id", id}, {"status", "ok"}, {"result", result_file}};
  if (!fetch_error.empty()) out["dataset_error"] = fetch_error;
  co_return out;
}

// A vehicle that can only yaw, at a known place: with the reduced model (given, or by coverage)
// the board fits the vertical axis from the dip at the World Magnetic Model's inclination there
// (cal_start_vertical), when it can; the sine it is sent. nullopt: a plain cal_start (a model
// that fits the vertical axis itself, no place, or a board without the capability or an
// accelerometer, an inclination beyond 89°; the reduced model's result then says its vertical
// axis is not calibrated).
std::optional<float> vertical_request(const Board& b, const proto::CalStart& start,
                                      const std::optional<PlaceCheck>& place) {
  if (!place || (start.gene_mask != core::kYawGenes && start.gene_mask != 0)) return std::nullopt;
  if ((b.info().capabilities & proto::capability::vertical_fit) == 0 || !(b.info().acc_scale > 0.0f))
    return std::nullopt;
  const auto s =
      static_cast<float>(std::sin(place->field.inclination_deg * 3.14159265358979323846 / 180.0));
  // Beyond 89° (near a magnetic pole) the board refuses it, and no heading is left to calibrate.
  if (!(std::fabs(s) <= core::kMaxSinInclination)) return std::nullopt;
  return s;
}

asio::awaitable<ojson> calibrate_on_device(CommandContext& ctx) {
  ctx.allow({"mode", "preset", "seed", "generations", "samples", "divider", "population",
             "subset", "elite", "timeout_s", "field_ut", "accel_weight", "gene_mask",
             "min_angle_deg", "coverage_target", "detach", "refine_iterations", "location", "date",
             "wmm_field_tolerance", "wmm_dip_tolerance"});
  const std::optional<PlaceCheck> place = place_check_of(ctx);
  // refined (default): the GA with fewer generations, then the board's refinement; paper: the
  // paper's GA alone (Table 1).
  const std::string preset = ctx.get_string("preset", "refined", {"refined", "paper"});
  const bool refined = preset == "refined";
  const auto samples =
      static_cast<uint16_t>(ctx.get_uint("samples", core::kDatasetCapacity, 9, core::kDatasetCapacity));
  const core::GaSettings ga = ga_request(
      ctx, samples, refined ? core::kOnboardGenerations : core::preset_paper().generations);
  proto::CalStart start;
  start.preset = refined ? proto::Preset::custom : proto::Preset::paper;
  start.dataset_size = samples;
  start.sample_divider = static_cast<uint16_t>(ctx.get_uint("divider", 1, 1, 65535));
  start.collect_timeout_s = static_cast<uint16_t>(ctx.get_uint("timeout_s", 0, 0, 65535));
  start.field_ut = static_cast<float>(ctx.get_number("field_ut", 0.0, 0.0, 10000.0));
  start = cal_start_of(ga, start);
  // Coverage, sample acceptance, the reduced model (gene_mask 0: chosen by coverage).
  start.gene_mask = static_cast<uint16_t>(ctx.get_uint("gene_mask", proto::kAllGenes, 0, proto::kAllGenes));
  start.min_angle_deg = static_cast<float>(ctx.get_number("min_angle_deg", 0.0, 0.0, 60.0));
  start.coverage_target = static_cast<float>(ctx.get_number("coverage_target", 0.0, 0.0, 1.0));
  start.method = refined ? proto::CalMethod::on_device_ga_lm : proto::CalMethod::on_device_ga;
  if (!refined && ctx.has("refine_iterations"))
    throw control::error("bad_parameter", "calibrate: refine_iterations is for the refined preset");
  start.refine_iterations = refined ? static_cast<uint16_t>(ctx.get_uint(
                                          "refine_iterations", core::kOnboardRefineIterations, 1,
                                          core::kMaxRefineIterations))
                                    : 0;

  auto b = ctx.online_board(true);
  if (start.use_accelerometer && (b->info().capabilities & proto::capability::accel_term) == 0)
    throw control::error("unsupported",
                         "board " + b->id() + " has no accelerometer term in its GA");
  if (start.min_angle_deg > 0.0f &&
      (b->info().capabilities & proto::capability::sample_acceptance) == 0)
    throw control::error("unsupported", "board " + b->id() + " does not accept min_angle_deg");
  const std::optional<float> sin_inclination = vertical_request(*b, start, place);
  const Board::Claim claim = b->claim("on-device calibration");
  const bool detach = ctx.get_bool("detach", false);
  Records& records = ctx.daemon.records();
  RunLog log(records, records.begin_run(b->info().serial, "on_device"), *b);
  const RunRecord& rec = log.rec();
  log.write("running");
  records.write_json(rec, "board.json", board_json(*b));
  ojson settings = to_json(start);
  settings["preset_name"] = preset;
  if (place) settings["location"] = place_json(*place);
  if (sin_inclination)
    settings["vertical"] = {{"request", "cal_start_vertical"},
                            {"inclination_deg", place->field.inclination_deg},
                            {"sin_inclination", *sin_inclination}};
  records.write_json(rec, "settings.json", settings);
  spdlog::info("board {}: calibrate on the device, run {} (seed {}, {} samples, {} generations{})",
               b->id(), rec.run_id, start.seed, samples, start.generations, detach ? ", detached" : "");
  try {
    co_return co_await follow_device_run(ctx, *b, log, start, detach, place, sin_inclination);
  } catch (const Error& e) {
    // The board goes on with the run while the daemon stops: it did not end ("running").
    if (e.code() != "shutting_down") log.finish(e.code().empty() ? "failed" : e.code(), e.what());
    throw;
  } catch (const std::exception& e) {
    log.finish("failed", e.what());  // a bug, but the run still gets its final status
    throw;
  }
}

asio::awaitable<ojson> cmd_calibrate(CommandContext& ctx) {
  const std::string mode = ctx.get_string("mode", "device", {"device", "host"});
  if (mode == "host") co_return co_await calibrate_on_host(ctx);
  co_return co_await calibrate_on_device(ctx);
}

}  // namespace

void register_calibrate_commands(CommandTable& t) { t["calibrate"] = cmd_calibrate; }

}  // namespace ahrs::ahrsd
