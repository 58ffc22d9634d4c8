// verify: checks the calibration the board applies, exactly that run. An on-device run: the
// host replay (downloads the dataset, checked against its CRC, and the settings, replays the GA
// with the same code and seed on the worker pool, compares the 9 float32 genes, the
// normalisation and the final fitness bit for bit; fits lm on the same data for reference). A
// host run: nothing ran on the board to replay, so it checks that the parameters the board
// applies are bit for bit the ones the host fitted, gated and uploaded. The report goes into
// the run's record, and `store` reads its verdict there.
#include <spdlog/spdlog.h>

#include <bit>
#include <cstdio>
#include <fstream>

#include "ahrs/core/vertical.hpp"
#include "board.hpp"
#include "commands.hpp"
#include "daemon.hpp"
#include "json_msg.hpp"
#include "replay.hpp"
#include "run_files.hpp"

namespace ahrs::ahrsd {
namespace {

constexpr Millis kPatience{15000};

std::string hex32(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

// Each float of `board` against the one recorded, bit for bit.
ojson compare_floats(const std::string& name, const ojson& board, const ojson& recorded, bool& same) {
  ojson out = ojson::array();
  for (size_t i = 0; i < board.size(); ++i) {
    const auto fb = static_cast<float>(board[i].get<double>());
    const bool have = recorded.is_array() && i < recorded.size() && recorded[i].is_number();
    const float fr = have ? static_cast<float>(recorded[i].get<double>()) : 0.0f;
    const bool eq = have && std::bit_cast<uint32_t>(fb) == std::bit_cast<uint32_t>(fr);
    same = same && eq;
    out.push_back({{"name", name + "[" + std::to_string(i) + "]"}, {"board", board[i]},
                   {"recorded", have ? recorded[i] : ojson(nullptr)}, {"identical", eq}});
  }
  return out;
}

// A host run: the board runs nothing to replay. What is checked: the run passed the host's
// quality gate and its read-back, and the parameters the board applies now are bit for bit the
// ones recorded as uploaded.
ojson verify_host_run(CommandContext& ctx, Board& b, const AppliedRun& a) {
  if (!a.run)
    throw control::error("failed",
                         "board " + b.id() + " applies a host upload (number " +
                             std::to_string(a.state.params.dataset_id) +
                             ") this daemon has no record of: nothing to check it against");
  ojson result;
  try {
    std::ifstream in(a.run->dir + "/result.json");
    result = ojson::parse(in);
  } catch (const std::exception&) {
    result = ojson::object();
  }
  const ojson applied = to_json(a.state.params);
  const ojson uploaded = result.value("uploaded", ojson::object());
  bool same = uploaded.is_object() && !uploaded.empty();
  ojson checks = ojson::array();
  for (const char* k : {"genes", "centre"}) {
    ojson c = compare_floats(k, applied[k], uploaded.value(k, ojson()), same);
    for (auto& x : c) checks.push_back(x);
  }
  for (auto& x : compare_floats("scale", ojson::array({applied["scale"]}),
                                ojson::array({uploaded.value("scale", ojson())}), same))
    checks.push_back(x);
  const bool gate = a.row.value("status", "") == "ok" && result.value("host_gate", "") == "passed";
  const bool ok = same && gate;
  ojson report{{"board", b.id()},
               {"kind", "host"},
               {"method", a.row.value("method", ojson())},
               {"run_id", a.run->run_id},
               {"record", a.run->dir},
               {"identical", ok},
               {"replayed", false},
               {"what", "a host run: nothing ran on the board to replay; checked that the run passed "
                        "the host quality gate and its read-back, and that the parameters the board "
                        "applies are bit for bit those uploaded"},
               {"host_gate", gate ? "passed" : "not passed"},
               {"run_status", a.row.value("status", "")},
               {"applied_matches_upload", same},
               {"parameters", checks},
               {"verified_utc", utc_now()}};
  Records& records = ctx.daemon.records();
  records.write_json(*a.run, "verification.json", report);
  RunUpdate u;
  u.verified = ok ? "identical" : "different";
  records.update(*a.run, u);
  return report;
}

// The result of the run whose calibration the board applies, as the board reports it; refused
// when the board's last run is another one or ended before the GA produced a result.
asio::awaitable<proto::CalResult> applied_result(Board& b, const AppliedRun& applied) {
  const link::Response r = co_await b.call_patiently(proto::CalResultGet{}, kPatience);
  if (r.outcome == link::Outcome::nack && r.nack.code == proto::ErrorCode::no_dataset)
    throw control::error("no_dataset", "board " + b.id() + " has no calibration run to verify");
  require_reply(b, "cal_result_get", r);
  proto::CalResult res;
  std::string why;
  if (!r.decode(res, &why)) throw control::error("internal", "board " + b.id() + ": " + why);
  if (res.dataset_id != applied.state.params.dataset_id)
    throw control::error(
        "failed", "board " + b.id() + " applies the calibration of its run " +
                      std::to_string(applied.state.params.dataset_id) +
                      ", but its dataset is of run " + std::to_string(res.dataset_id) + " (" +
                      enum_name(res.status) + "): the applied run cannot be replayed any more");
  if (!(res.scale > 0.0f))
    throw control::error("failed", "board " + b.id() + ": run " + std::to_string(res.dataset_id) +
                                       " ended with " + enum_name(res.status) +
                                       " before the GA produced a result: nothing to verify");
  co_return res;
}

// What the board applies is, bit for bit, the result it reported (genes, centre, scale).
bool applied_matches(const proto::CalParams& ap, const proto::CalResult& res) {
  auto same = [](float x, float y) { return std::bit_cast<uint32_t>(x) == std::bit_cast<uint32_t>(y); };
  bool ok = same(ap.scale, res.scale);
  for (int i = 0; i < 9; ++i) ok = ok && same(ap.genes[i], res.genes[i]);
  for (int i = 0; i < 3; ++i) ok = ok && same(ap.centre[i], res.centre[i]);
  return ok;
}

// The record of the run: the one this daemon wrote when it started the run, or for a run it
// did not follow (another host started it, or the daemon restarted) a new one, with everything
// needed to replay it again.
RunRecord record_of(Records& records, Board& b, const proto::DatasetInfo& info,
                    const proto::CalResult& res, const core::Dataset& data) {
  const std::string serial = b.info().serial;
  if (std::optional<RunRecord> rec = records.find(serial, b.info().boot_id, res.dataset_id, "on_device"))
    return *rec;
  RunLog log(records, records.begin_run(serial, "verify"), b);
  const RunRecord& rec = log.rec();
  records.write_json(rec, "board.json", board_json(b));
  records.write_json(rec, "settings.json", to_json(info.settings));
  records.write_text(rec, "dataset.csv", dataset_csv(data));
  const char* method = res.method == proto::CalMethod::on_device_ga_lm ? "ga+lm" : "ga";
  records.write_json(rec, "result.json", {{"method", method}, {"board_result", to_json(res)}});
  RunUpdate u;
  u.dataset_id = res.dataset_id;
  u.boot_id = b.info().boot_id;
  u.seed = static_cast<int64_t>(res.seed);
  u.method = method;
  log.finish(enum_name(res.status), "", {{"dataset_id", res.dataset_id}}, u);
  return rec;
}

// The replay's report completed with the downloaded dataset against the result, and the applied
// parameters against the result: identical only when all three agree.
ojson on_device_report(const Verification& v, const FetchedDataset& fetched,
                       const proto::CalResult& res, const proto::CalParams& applied) {
  const proto::DatasetInfo& info = fetched.info;
  // The dataset the board reported with its result must be the one downloaded.
  const bool dataset_ok = info.crc == res.dataset_crc && info.count == res.dataset_count;
  ojson report = v.report;
  report["dataset"] = {{"dataset_id", info.dataset_id},
                       {"count", info.count},
                       {"crc", hex32(info.crc)},
                       {"result_crc", hex32(res.dataset_crc)},
                       {"crc_checked", true},
                       {"matches_result", dataset_ok},
                       {"requests", fetched.requests}};
  const bool applied_same = applied_matches(applied, res);
  report["applied_matches_result"] = applied_same;
  report["kind"] = "on_device";
  report["replayed"] = true;
  const bool identical = v.identical && dataset_ok && applied_same;
  if (!dataset_ok) report["differences"].push_back("dataset");
  if (!applied_same) report["differences"].push_back("applied_parameters");
  report["identical"] = identical;
  report["board_status"] = enum_name(res.status);
  report["verified_utc"] = utc_now();
  return report;
}

asio::awaitable<ojson> cmd_verify(CommandContext& ctx) {
  ctx.allow({});
  auto b = ctx.online_board(true);
  const Board::Claim claim = b->claim("verification");

  // Exactly the run whose calibration the board applies.
  const AppliedRun applied = co_await applied_run(ctx.daemon.records(), *b);
  if (applied.state.state == proto::CalState::none)
    throw control::error("no_dataset",
                         "board " + b->id() + " applies no calibration: nothing to verify");
  if (applied.state.params.source == proto::CalSource::host_upload) {
    ojson report = verify_host_run(ctx, *b, applied);
    spdlog::info("board {}: verify host run {}: {}", b->id(), report.value("run_id", ""),
                 report.value("identical", false) ? "identical" : "DIFFERENT");
    co_return report;
  }
  const proto::CalResult res = co_await applied_result(*b, applied);

  ctx.event("progress", {{"phase", "download"}, {"samples", 0}, {"samples_target", res.dataset_count}});
  // Named, not a temporary: GCC 12 mishandles non-trivial temporaries in co_await expressions.
  const std::function<void(uint32_t, uint32_t)> on_chunk = [&](uint32_t n, uint32_t total) {
    if (n == total || n % 400 < 20)
      ctx.event("progress", {{"phase", "download"}, {"samples", n}, {"samples_target", total}});
  };
  FetchedDataset fetched = co_await fetch_dataset(*b, res.dataset_id, on_chunk);
  ctx.event("progress", {{"phase", "replay"}, {"generation", 0}, {"generations", res.generations}});
  const core::Dataset& data = *fetched.data;
  const proto::DatasetInfo info = fetched.info;
  const std::optional<float> sin_inclination = run_sin_inclination(applied);
  if (!sin_inclination && res.gene_mask == core::kYawVerticalGenes)
    throw control::error("failed", "board " + b->id() + ": run " + std::to_string(res.dataset_id) +
                                       " fitted its vertical axis from an inclination this daemon "
                                       "has no record of (settings.json 'vertical'): it cannot be "
                                       "replayed");
  const auto job = [&data, &info, &res, sin_inclination]() {
    return verify_run(data, info, res, sin_inclination);
  };
  const Verification v = co_await ctx.daemon.compute<Verification>(job);
  const ojson report = on_device_report(v, fetched, res, applied.state.params);
  const bool identical = report["identical"].get<bool>();

  Records& records = ctx.daemon.records();
  const RunRecord rec = record_of(records, *b, info, res, data);
  records.write_json(rec, "verification.json", report);
  RunUpdate u;
  u.verified = identical ? "identical" : "different";
  records.update(rec, u);

  spdlog::info("board {}: verify on-device run {} (board run {}): {}", b->id(), rec.run_id,
               res.dataset_id, identical ? "identical" : "DIFFERENT");
  ojson out{{"board", b->id()}, {"run_id", rec.run_id}, {"record", rec.dir},
            {"dataset_id", res.dataset_id}, {"identical", identical}};
  for (auto& [k, val] : report.items())
    if (!out.contains(k)) out[k] = val;
  co_return out;
}

}  // namespace

void register_verify_commands(CommandTable& t) { t["verify"] = cmd_verify; }

}  // namespace ahrs::ahrsd
