// verify: the host replay of the board's last on-device run. Downloads the dataset (checked
// against its CRC) and the settings, replays the GA with the same code and seed (daemon/fastga,
// on the worker pool) and compares the 9 float32 genes, the normalisation and the final fitness
// bit for bit; fits lm on the same data for reference. The report goes into the run's record.
#include <cstdio>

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

asio::awaitable<ojson> cmd_verify(CommandContext& ctx) {
  ctx.allow({});
  auto b = ctx.online_board(true);
  struct Busy {
    Board& b;
    ~Busy() { b.set_busy(""); }
  } busy{*b};
  b->set_busy("verification");

  const link::Response r = co_await b->call_patiently(proto::CalResultGet{}, kPatience);
  if (r.outcome == link::Outcome::nack && r.nack.code == proto::ErrorCode::no_dataset)
    throw CommandError("no_dataset", "board " + b->id() + " has no calibration run to verify");
  require_reply(*b, "cal_result_get", r);
  proto::CalResult res;
  std::string why;
  if (!r.decode(res, &why)) throw CommandError("internal", "board " + b->id() + ": " + why);
  if (!(res.scale > 0.0f))
    throw CommandError("failed", "board " + b->id() + ": run " + std::to_string(res.dataset_id) +
                                     " ended with " + enum_name(res.status) +
                                     " before the GA produced a result: nothing to verify");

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
  const auto job = [&data, &info, &res]() { return verify_run(data, info, res); };
  Verification v = co_await ctx.daemon.compute<Verification>(job);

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
  const bool identical = v.identical && dataset_ok;
  if (!dataset_ok) report["differences"].push_back("dataset");
  report["identical"] = identical;
  report["board_status"] = enum_name(res.status);
  report["verified_utc"] = utc_now();

  Records& records = ctx.daemon.records();
  const std::string serial = b->info().serial;
  std::optional<RunRecord> rec = records.find(serial, b->info().boot_id, res.dataset_id, "on_device");
  if (!rec) {
    // A run this daemon did not follow (another host started it, or the daemon restarted):
    // recorded on its own, with everything needed to replay it again.
    rec = records.begin_run(serial, "verify");
    records.write_json(*rec, "board.json", board_json(*b));
    records.write_json(*rec, "settings.json", to_json(info.settings));
    records.write_text(*rec, "dataset.csv", dataset_csv(data));
    const char* method = res.method == proto::CalMethod::on_device_ga_lm ? "ga+lm" : "ga";
    records.write_json(*rec, "result.json", {{"method", method}, {"board_result", to_json(res)}});
    RunUpdate u;
    u.dataset_id = res.dataset_id;
    u.boot_id = b->info().boot_id;
    u.seed = static_cast<int64_t>(res.seed);
    u.method = method;
    u.status = enum_name(res.status);
    u.finished = true;
    records.update(*rec, u);
    records.write_json(*rec, "run.json", {{"run_id", rec->run_id}, {"kind", "verify"},
                                          {"board", serial}, {"port", b->port()},
                                          {"dataset_id", res.dataset_id}, {"status", enum_name(res.status)}});
  }
  records.write_json(*rec, "verification.json", report);
  RunUpdate u;
  u.verified = identical ? "identical" : "different";
  records.update(*rec, u);

  ojson out{{"board", b->id()}, {"run_id", rec->run_id}, {"record", rec->dir},
            {"dataset_id", res.dataset_id}, {"identical", identical}};
  for (auto& [k, val] : report.items())
    if (!out.contains(k)) out[k] = val;
  co_return out;
}

}  // namespace

void register_verify_commands(CommandTable& t) { t["verify"] = cmd_verify; }

}  // namespace ahrs::ahrsd
