// calibrate on the host: the daemon collects the dataset by streaming, fits it with ga, lm or
// rls, checks the host gate, uploads the result with cal_set and reads it back.
#include <spdlog/spdlog.h>

#include "ahrs/core/ga.hpp"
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

// --- On the host ----------------------------------------------------------------------------

struct HostRequest {
  std::string method;
  uint32_t samples = 0;
  uint16_t divider = 1;
  double timeout_s = 5;
  bool detach = false;
  core::GaSettings ga{};
  std::optional<PlaceCheck> place;  // with location: the World Magnetic Model's checks
};

// A cancel asked for (`cancel`), or the client gone from a run not started detached: the host
// run stops before anything more reaches the board.
void stop_if_cancelled(CommandContext& ctx, Board& b, const HostRequest& q, const char* when) {
  if (!b.cancel_requested() && ctx.client_gone() && !q.detach)
    b.request_cancel("the client went away (the run was not started detached)");
  if (b.cancel_requested())
    throw control::error("cancelled", "board " + b.id() + ": host calibration cancelled " + when +
                                          " (" + b.cancel_reason() + "): nothing was uploaded");
}

asio::awaitable<std::unique_ptr<core::Dataset>> host_collect(CommandContext& ctx, Board& b,
                                                             const HostRequest& q) {
  auto data = make_dataset();
  data->mag_scale = b.info().mag_scale;
  data->acc_scale = b.info().acc_scale;
  const auto mb = co_await b.subscribe_raw(q.divider);
  const auto wait = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(q.timeout_s));
  const auto t0 = std::chrono::steady_clock::now();
  auto last_report = t0;
  while (data->count < q.samples) {
    stop_if_cancelled(ctx, b, q, "while collecting");
    auto s = co_await mb->pop(wait);
    if (!s)
    {
      if (mb->closed())
        throw control::error(b.gone_code(),
                             "board " + b.id() + ": stopped while collecting: " + b.gone_reason());
      throw control::error("board_offline", "board " + b.id() + ": no samples for " +
                                                std::to_string(static_cast<int>(q.timeout_s)) +
                                                " s while collecting");
    }
    core::RawSample& d = data->samples[data->count++];
    for (int k = 0; k < 3; ++k) {
      d.mag[k] = s->mag[k];
      d.acc[k] = s->acc[k];
    }
    const auto now = std::chrono::steady_clock::now();
    if (now - last_report > std::chrono::milliseconds(250) || data->count == q.samples) {
      last_report = now;
      ctx.event("progress", {{"phase", "collecting"}, {"samples", data->count},
                             {"samples_target", q.samples},
                             {"elapsed_s", std::chrono::duration<double>(now - t0).count()}});
    }
  }
  co_return data;
}

// cal_set, then cal_get: what the board applies must be what was sent, bit for bit.
asio::awaitable<proto::CalStateReply> upload(Board& b, const proto::CalSet& set) {
  const link::Response r = co_await b.call_patiently(set, kPatience);
  require_reply(b, "cannot upload the calibration", r);
  const link::Response g = co_await b.call_patiently(proto::CalGet{}, kPatience);
  require_reply(b, "cannot read the calibration back", g);
  proto::CalStateReply back;
  std::string why;
  if (!g.decode(back, &why)) throw control::error("internal", "board " + b.id() + ": " + why);
  uint8_t sent[proto::kMaxPayload], got[proto::kMaxPayload];
  size_t ns = 0, ng = 0;
  proto::CalSet echo;
  echo.params = back.params;
  const bool same = proto::encode_payload(set, sent, sizeof sent, ns) == proto::Status::ok &&
                    proto::encode_payload(echo, got, sizeof got, ng) == proto::Status::ok &&
                    ns == ng && std::equal(sent, sent + ns, got);
  if (!same)
    throw control::error(
        "failed", "board " + b.id() + ": the calibration read back differs from the one uploaded");
  co_return back;
}

asio::awaitable<ojson> host_run(CommandContext& ctx, Board& b, RunLog& log, const HostRequest& q) {
  Records& records = ctx.daemon.records();
  const RunRecord& rec = log.rec();
  const std::string& method = q.method;
  ctx.event("started", {{"board", b.id()}, {"run_id", rec.run_id}, {"method", method},
                        {"samples", q.samples}, {"detached", q.detach}, {"record", rec.dir}});
  std::unique_ptr<core::Dataset> data = co_await host_collect(ctx, b, q);
  records.write_text(rec, "dataset.csv", dataset_csv(*data));

  // Fit on the worker pool: the io thread keeps serving the other boards.
  ctx.event("progress", {{"phase", "fitting"}, {"method", method}, {"generation", 0},
                         {"generations", method == "ga" ? q.ga.generations : 0}});
  const core::Dataset& dref = *data;
  const core::GaSettings& ga = q.ga;
  const auto job = [&dref, &method, &ga]() { return host_fit(dref, method, ga); };
  const HostFit fit = co_await ctx.daemon.compute<HostFit>(job);
  auto fail = [&](const std::string& status, const std::string& code, const std::string& why) {
    records.write_json(rec, "result.json", {{"method", method}, {"status", status}, {"error", why}});
    log.finish(status, why);
    throw control::error(code, "board " + b.id() + ": " + why + " (run " + rec.run_id + ")");
  };
  if (fit.error)
    fail("fit_failed", "calibration_failed", "host " + method + " fit failed: " + fit.why());
  const uint16_t mask = host_gene_mask(method);
  // The board's gates, with the accelerometer rows when the GA used them.
  const GateResult gate = check_host_calibration(fit.genes, fit.norm, *data, mask,
                                                 method == "ga" ? ga.dip_weight : 0.0f);
  if (!gate.ok())
    fail(enum_name(gate.code), "gate_refused", "calibration failed: quality gate: " + gate.reason);
  stop_if_cancelled(ctx, b, q, "after the fit");

  const proto::CalSet set = host_upload_of(fit, static_cast<uint32_t>(rec.number));
  ojson result_file = result_json(method, fit.genes, fit.norm, data->mag_scale, fit.fitness,
                                  data->count, fit.generations, fit.seed, fit.elapsed_ms,
                                  result_dip_deg(fit.genes, fit.norm, data.get(), set.params.gene_mask),
                                  {{"uploaded", to_json(set.params)}, {"host_gate", "passed"},
                                   {"coverage", gate.figures.coverage.share},
                                   {"gene_mask", set.params.gene_mask},
                                   {"method_details", fit.extra}});
  if (q.place) {
    // Checked before the upload: an implausible host fit never reaches the board.
    const Plausibility p = check_plausibility(*q.place, result_file);
    result_file["location"] = p.record;
    if (!p.refusal.empty()) {
      result_file["status"] = "implausible";
      result_file["uploaded"] = nullptr;
      records.write_json(rec, "result.json", result_file);
      const std::string why = "the calibration is not plausible at " + q.place->location + ": " + p.refusal;
      log.finish("implausible", why);
      throw control::error("gate_refused", "board " + b.id() + ": " + why + " (run " + rec.run_id +
                                               "): nothing was uploaded; check the place, the date "
                                               "and for iron nearby");
    }
  }
  const proto::CalStateReply back = co_await upload(b, set);
  records.write_json(rec, "result.json", result_file);
  log.finish("ok", "");
  co_return ojson{{"board", b.id()}, {"mode", "host"}, {"method", method}, {"run_id", rec.run_id},
                  {"record", rec.dir}, {"status", "ok"}, {"read_back", "identical"},
                  {"calibration", to_json(back)}, {"result", result_file}};
}

}  // namespace

asio::awaitable<ojson> calibrate_on_host(CommandContext& ctx) {
  ctx.allow({"mode", "method", "preset", "seed", "generations", "samples", "divider",
             "population", "subset", "elite", "timeout_s", "accel_weight", "detach", "location",
             "date", "wmm_field_tolerance", "wmm_dip_tolerance"});
  HostRequest q;
  q.place = place_check_of(ctx);
  q.method = ctx.get_string("method", "ga", {"ga", "lm", "rls"});
  (void)ctx.get_string("preset", "paper", {"paper"});
  q.samples = static_cast<uint32_t>(ctx.get_uint("samples", core::kDatasetCapacity, 9, core::kDatasetCapacity));
  q.divider = static_cast<uint16_t>(ctx.get_uint("divider", 1, 1, 65535));
  q.timeout_s = ctx.get_number("timeout_s", 5.0, 0.1, 3600.0);
  q.detach = ctx.get_bool("detach", false);
  q.ga = ga_request(ctx, q.samples);

  auto b = ctx.online_board(true);
  const Board::Claim claim = b->claim("host calibration");
  Records& records = ctx.daemon.records();
  RunLog log(records, records.begin_run(b->info().serial, "host"), *b);
  const RunRecord& rec = log.rec();
  log.write("running");
  records.write_json(rec, "board.json", board_json(*b));
  ojson settings{{"method", q.method}, {"samples", q.samples}, {"divider", q.divider}};
  if (q.method == "ga") {
    settings["preset_name"] = "paper";
    settings["ga"] = to_json(cal_start_of(q.ga, proto::CalStart{}));
  }
  if (q.place) settings["location"] = place_json(*q.place);
  records.write_json(rec, "settings.json", settings);
  RunUpdate u;
  u.method = q.method;
  u.boot_id = b->info().boot_id;
  if (q.method == "ga") u.seed = static_cast<int64_t>(q.ga.seed);
  records.update(rec, u);
  spdlog::info("board {}: calibrate on the host with {}, run {} ({} samples{})", b->id(), q.method,
               rec.run_id, q.samples, q.detach ? ", detached" : "");
  try {
    co_return co_await host_run(ctx, *b, log, q);
  } catch (const Error& e) {
    if (e.code() != "shutting_down")
      log.finish(e.code().empty() ? "failed" : e.code(), e.what());
    else log.finish("interrupted", e.what());
    throw;
  } catch (const std::exception& e) {
    log.finish("failed", e.what());  // a bug, but the run still gets its final status
    throw;
  }
}

}  // namespace ahrs::ahrsd
