#include "run_files.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "ahrs/control_codes.hpp"
#include "ahrs/core/ga.hpp"
#include "ahrs/core/vertical.hpp"
#include "ahrs/fastga/download.hpp"
#include "ahrs/hostcal/correction.hpp"
#include "ahrs/hostcal/result.hpp"
#include "json_msg.hpp"

namespace ahrs::ahrsd {

namespace {
constexpr Millis kPatience{15000};

// The chunk that moves the most samples per second at the link's measured loss: a chunk of n
// samples is one attempt of (overhead + 12 n) bytes, lost with the link's q(bytes), and each
// lost attempt costs a reply timeout. Long chunks on a clean link, short ones on a bad one.
uint32_t best_chunk(const link::BoardLink& l) {
  constexpr size_t kOverhead = 60;  // dataset_read and the chunk's header, both frames
  const double rtt = std::max(1.0, l.stats().srtt_ms);
  const double rto = static_cast<double>(l.reply_timeout_now().count());
  uint32_t best = proto::kMaxChunkSamples;
  double best_cost = 1e300;
  for (uint32_t n = 1; n <= proto::kMaxChunkSamples; ++n) {
    const double q = l.attempt_loss(kOverhead + 12 * n);
    if (q >= 0.999) break;
    const double cost = (rtt + q / (1.0 - q) * rto) / n;
    if (cost < best_cost) best_cost = cost, best = n;
  }
  return best;
}
}

namespace {
// The control API's code for a download step that failed (CONTROL.md's error table).
const char* download_code(fastga::DownloadError e) {
  switch (e) {
    case fastga::DownloadError::wrong_run:
      return "no_dataset";
    case fastga::DownloadError::crc_mismatch:
      return "dataset_corrupt";
    default:
      return "internal";
  }
}
}  // namespace

asio::awaitable<FetchedDataset> fetch_dataset(
    Board& b, std::optional<uint32_t> expect_id,
    const std::function<void(uint32_t, uint32_t)>& progress) {
  FetchedDataset out;
  const link::Response r = co_await b.call_patiently(proto::DatasetInfoGet{}, kPatience);
  if (r.outcome == link::Outcome::nack && r.nack.code == proto::ErrorCode::no_dataset)
    throw control::error("no_dataset",
                         "board " + b.id() + " has no dataset: run a calibration first");
  if (!r.ok())
    throw control::error("board_offline", "board " + b.id() + ": dataset_info: " + r.error);
  std::string why;
  if (!r.decode(out.info, &why)) throw control::error("internal", "board " + b.id() + ": " + why);
  fastga::DatasetDownload dl;
  auto check = [&](fastga::DownloadError e) {
    if (e != fastga::DownloadError::none)
      throw control::error(download_code(e), "board " + b.id() + ": " + dl.text());
  };
  check(dl.begin(out.info, expect_id));
  while (!dl.complete()) {
    const proto::DatasetRead req = dl.next(best_chunk(b.link()));
    const link::Response c = co_await b.call_patiently(req, kPatience);
    ++out.requests;
    if (c.outcome == link::Outcome::nack && c.nack.code == proto::ErrorCode::no_dataset)
      throw control::error("no_dataset", "board " + b.id() + ": a new run replaced dataset " +
                                             std::to_string(req.dataset_id) +
                                             " during the download");
    if (!c.ok())
      throw control::error(c.outcome == link::Outcome::nack ? "nack" : "board_offline",
                           "board " + b.id() + ": dataset_read at sample " +
                               std::to_string(req.offset) + ": " + c.error);
    proto::DatasetChunk ch;
    if (!c.decode(ch, &why))
      throw control::error("internal", "board " + b.id() + ": bad dataset_chunk at sample " +
                                           std::to_string(req.offset) + ": " + why);
    check(dl.accept(req, ch));
    if (progress) progress(dl.received(), out.info.count);
  }
  check(dl.finish());
  out.data = dl.take();
  co_return out;
}

RunLog::RunLog(Records& records, RunRecord rec, const Board& board, std::string started_utc)
    : records_(records),
      rec_(std::move(rec)),
      board_(board),
      started_(started_utc.empty() ? utc_now() : std::move(started_utc)) {}

void RunLog::write(const std::string& status, ojson more) {
  ojson o{{"run_id", rec_.run_id}, {"kind", rec_.kind},          {"board", rec_.serial},
          {"port", board_.port()}, {"started_utc", started_}, {"status", status}};
  for (auto& [k, v] : more.items()) o[k] = v;
  records_.write_json(rec_, "run.json", o);
}

void RunLog::finish(const std::string& status, const std::string& reason, ojson more,
                    RunUpdate u) {
  if (finished_) return;
  finished_ = true;
  u.status = status;
  if (!reason.empty()) u.reason = reason;
  u.finished = true;
  more["finished_utc"] = utc_now();
  more["reason"] = reason.empty() ? ojson(nullptr) : ojson(reason);
  // run.json first, then the index: ahrsd stopped between the two leaves an index row still
  // "running", which the next start completes from this run.json (Records::close_unfinished).
  // The other order left the index "ok" beside a run.json "running" that nothing repairs.
  write(status, std::move(more));
  records_.update(rec_, u);
  if (reason.empty())
    spdlog::info("board {}: {} run {} ended: {}", rec_.serial, rec_.kind, rec_.run_id, status);
  else
    spdlog::info("board {}: {} run {} ended: {}: {}", rec_.serial, rec_.kind, rec_.run_id, status, reason);
}

ojson run_json(const AppliedRun& a, const char* name) {
  const std::string dir = a.row.value("dir", std::string());
  if (dir.empty()) return nullptr;
  std::ifstream in(dir + "/" + name);
  if (!in) return nullptr;
  ojson j = ojson::parse(in, nullptr, false);
  return j.is_discarded() ? ojson(nullptr) : j;
}

std::optional<float> run_sin_inclination(const AppliedRun& a) {
  const ojson settings = run_json(a, "settings.json");
  if (!settings.is_object()) return std::nullopt;
  const auto v = settings.find("vertical");
  if (v == settings.end()) return std::nullopt;
  const auto s = v->is_object() ? v->find("sin_inclination") : v->end();
  if (!v->is_object() || s == v->end() || !s->is_number())
    throw control::error("failed",
                         "run " + a.row.value("run_id", std::string("?")) +
                             ": settings.json's 'vertical' has no sin_inclination number: "
                             "the run cannot be replayed");
  return static_cast<float>(s->get<double>());  // written from the float: exact
}

asio::awaitable<AppliedRun> applied_run(Records& records, Board& b) {
  AppliedRun a;
  const link::Response r = co_await b.call_patiently(proto::CalGet{}, kPatience);
  if (!r.ok()) throw control::error("board_offline", "board " + b.id() + ": cal_get: " + r.error);
  std::string why;
  if (!r.decode(a.state, &why)) throw control::error("internal", "board " + b.id() + ": " + why);
  if (a.state.state == proto::CalState::none) co_return a;
  const std::string serial = b.info().serial;
  const proto::CalParams& p = a.state.params;
  if (p.source == proto::CalSource::on_device_ga) {
    a.run = records.find(serial, b.info().boot_id, p.dataset_id, "on_device");
    if (!a.run) a.run = records.find(serial, b.info().boot_id, p.dataset_id, "verify");
  } else if (p.source == proto::CalSource::host_upload) {
    a.run = records.find_number(serial, p.dataset_id);
  }
  if (a.run) a.row = records.row(*a.run);
  co_return a;
}

ojson board_json(const Board& b) {
  ojson o = b.describe();
  if (b.has_info()) o["info"] = to_json(b.info());
  return o;
}

std::optional<double> result_dip_deg(const core::Genes& genes, const core::Normalisation& norm,
                                     const core::Dataset* data, uint16_t gene_mask) {
  // The reduced model leaves the vertical axis, so the dip, uncalibrated; with the vertical axis
  // from the dip (cal_start_vertical) the dip is what it was fitted to, shown all the same.
  if (data == nullptr || (gene_mask != core::kAllGenes && gene_mask != core::kYawVerticalGenes))
    return std::nullopt;
  hostcal::GeneVector g{};
  for (int i = 0; i < 9; ++i) g[i] = genes.s[i];
  return hostcal::accelerometer_dip_deg(g, *data, norm, core::GaSettings{}.accel_tolerance);
}

ojson physical_json(const core::Genes& genes, const core::Normalisation& norm, double unit,
                    const core::FitnessSummary& f, std::optional<double> dip_deg) {
  hostcal::GeneVector g{};
  for (int i = 0; i < 9; ++i) g[i] = genes.s[i];
  const hostcal::Correction c = hostcal::genes_to_correction(g);  // normalised units
  // A = I - K (lower-triangular); the sample that corrects to zero is n = A⁻¹·Δx, by forward
  // substitution, and in µT the hard iron is u·(c + s·n).
  hostcal::Mat3d a{};
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) a[r][k] = (r == k ? 1.0 : 0.0) - c.K[r][k];
  hostcal::Vec3d n{};
  for (int r = 0; r < 3; ++r) {
    double v = c.bias[r];
    for (int k = 0; k < r; ++k) v -= a[r][k] * n[k];
    n[r] = v / a[r][r];
  }
  const double field = static_cast<double>(norm.scale) * unit;
  // The field the sensor measures, the fitted ellipsoid's mean radius: field over det(A)^(1/3).
  // A calibration cannot tell a gain error from the field's strength (the soft iron absorbs
  // either), so this is the earth field through the sensor's gain and the vehicle's soft iron.
  const double measured = field / std::cbrt(a[0][0] * a[1][1] * a[2][2]);
  ojson hard = ojson::array(), soft = ojson::array();
  for (int r = 0; r < 3; ++r) {
    hard.push_back(unit * (static_cast<double>(norm.centre[r]) + static_cast<double>(norm.scale) * n[r]));
    soft.push_back(ojson::array({a[r][0], a[r][1], a[r][2]}));
  }
  return ojson{{"unit", "uT"},
               {"hard_iron_ut", hard},
               {"soft_iron", soft},
               {"field_ut", field},
               {"measured_field_ut", std::isfinite(measured) ? ojson(measured) : ojson(nullptr)},
               {"residual_rms_ut", static_cast<double>(f.rms) * field},
               {"residual_rms_percent", 100.0 * static_cast<double>(f.rms)},
               {"dip_deg", dip_deg ? ojson(*dip_deg) : ojson(nullptr)},
               {"model", "B = soft_iron * (D - hard_iron_ut), |B| = field_ut; D the reading in uT, sensor axes"}};
}

ojson result_json(const std::string& method, const core::Genes& genes,
                  const core::Normalisation& norm, double unit, const core::FitnessSummary& f,
                  uint32_t samples, uint32_t generations, uint64_t seed, double elapsed_ms,
                  std::optional<double> dip_deg, ojson extra) {
  hostcal::FitReport r;
  r.method = method;
  for (int i = 0; i < 9; ++i) r.genes[i] = genes.s[i];
  r.norm = norm;
  r.unit = unit;
  r.fitness = f;
  r.samples = samples;
  r.input_samples = samples;
  r.generations = generations;
  r.seed = seed;
  r.elapsed_ms = elapsed_ms;
  ojson all = extra;
  all["physical"] = physical_json(genes, norm, unit, f, dip_deg);
  r.extra = nlohmann::json(all);
  return hostcal::fit_result_json(r);
}

}  // namespace ahrs::ahrsd
