// Steps shared by calibrate and verify: downloading a board's dataset (checked against its
// CRC-32C) and the JSON of a run's files.
#pragma once
#include <utility>  // before Asio: Boost 1.74's awaitable.hpp needs std::exchange

#include <boost/asio/awaitable.hpp>
#include <functional>
#include <memory>
#include <optional>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/fitness.hpp"
#include "ahrs/core/model.hpp"
#include "ahrs/core/normalise.hpp"
#include "ahrs/protocol/protocol.hpp"
#include "board.hpp"
#include "records.hpp"

namespace ahrs::ahrsd {

struct FetchedDataset {
  proto::DatasetInfo info{};
  std::unique_ptr<core::Dataset> data;
  uint32_t requests = 0;  // dataset_read requests it took
};

// The board's last dataset and settings. expect_id: the run it must belong to. progress(read,
// total) after every chunk. Rides out the board dropping offline (waits for it and goes on:
// the dataset stays on the board until the next run). Throws ahrs::Error: no_dataset, a CRC
// mismatch ("dataset_corrupt"), a new run started meanwhile, board_offline.
asio::awaitable<FetchedDataset> fetch_dataset(
    Board& board, std::optional<uint32_t> expect_id,
    const std::function<void(uint32_t read, uint32_t total)>& progress);

// A run's record (calibration, swing, verification of a run the daemon did not follow) from its
// start to its end. Every way a run ends (a result, a gate, the link lost, a reboot, a cancel)
// goes through finish(): run.json and the index get the final status and its reason, so no run
// that ended is left "running". Only a daemon that stops while
// the board goes on leaves it "running" (the run did not end; verify fetches it later), until
// the next start ends it "interrupted" (Records::close_unfinished).
class RunLog {
 public:
  // started_utc: when the run began (a swing is recorded at its end); now by default.
  RunLog(Records& records, RunRecord rec, const Board& board, std::string started_utc = {});
  const RunRecord& rec() const { return rec_; }
  const std::string& started() const { return started_; }
  // run.json now (status "running" at the start, with `more`).
  void write(const std::string& status, ojson more = ojson::object());
  // The end, once (later calls do nothing): status, reason (empty for a success), more fields
  // for run.json, and `index`'s other fields for the index row (method, dataset, linked run).
  void finish(const std::string& status, const std::string& reason, ojson more = ojson::object(),
              RunUpdate index = {});
  bool finished() const { return finished_; }

 private:
  Records& records_;
  RunRecord rec_;
  const Board& board_;
  std::string started_;
  bool finished_ = false;
};

// The calibration the board applies now (cal_get) and the run it came from, when this daemon
// recorded it: an on-device run by (boot, dataset id), a host upload by its run number. `row`
// is the run's index row (status, verified, ...), empty when there is no record.
struct AppliedRun {
  proto::CalStateReply state{};
  std::optional<RunRecord> run;
  ojson row = ojson::object();
};
asio::awaitable<AppliedRun> applied_run(Records& records, Board& board);

// A JSON file of the applied run's record (settings.json, result.json); null when the daemon has
// no record of the run, or the file is missing or not JSON.
ojson run_json(const AppliedRun& a, const char* name);

// The sine of the inclination the run's cal_start_vertical carried (settings.json "vertical"),
// for the replay; nullopt for a run started by cal_start. ahrs::Error, code failed, when the record
// is there but malformed.
std::optional<float> run_sin_inclination(const AppliedRun& a);

// board.json: what the board said about itself, its port and link state.
ojson board_json(const Board& board);

// The calibration in physical terms: the hard iron in µT in sensor axes (where the field's
// centre really is, the normalisation centre included), the soft-iron matrix W with
// B = W·(D − hard iron), the fitted field strength |B| and the residual in µT and in %.
// dip_deg: the accelerometer's dip with this correction (result_dip_deg), null without one.
ojson physical_json(const core::Genes& genes, const core::Normalisation& norm, double unit,
                    const core::FitnessSummary& f, std::optional<double> dip_deg);

// The dip the accelerometer sees through the fitted correction (hostcal::accelerometer_dip_deg),
// when it means something: a full model, or the reduced one with the vertical axis from the dip
// (the reduced one alone leaves the vertical axis uncalibrated), and a dataset with accelerometer
// readings near 1 g. nullopt otherwise, or without a dataset.
std::optional<double> result_dip_deg(const core::Genes& genes, const core::Normalisation& norm,
                                     const core::Dataset* data, uint16_t gene_mask);

// result.json of a run that produced parameters: hostcal's result schema, "physical" (as
// physical_json), the board's own result under "board_result" when there is one.
ojson result_json(const std::string& method, const core::Genes& genes,
                  const core::Normalisation& norm, double unit, const core::FitnessSummary& f,
                  uint32_t samples, uint32_t generations, uint64_t seed, double elapsed_ms,
                  std::optional<double> dip_deg, ojson extra);

}  // namespace ahrs::ahrsd
