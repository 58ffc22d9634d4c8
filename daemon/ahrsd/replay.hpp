// The daemon's computations on a board's dataset, free of I/O so they can run on a worker
// thread and be unit-tested: the host replay of an on-device run (verify), and the host fits
// of `calibrate --host`.
#pragma once
#include <optional>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "ahrs/app/run_settings.hpp"
#include "ahrs/core/dataset.hpp"
#include "ahrs/core/ga.hpp"
#include "ahrs/error.hpp"
#include "ahrs/fastga/replay.hpp"
#include "ahrs/protocol/protocol.hpp"

namespace ahrs::ahrsd {

namespace proto = ahrs::protocol;
using ojson = nlohmann::ordered_json;

// cal_start as the board turns it into the GA's settings: the board's own mapping
// (ahrs/app/run_settings.hpp), with gene_mask 0 resolved on the dataset as the board does.
using ahrs::app::ga_settings_of;

// The GA fields of a cal_start from GA settings (the rest of `base` is kept).
proto::CalStart cal_start_of(const core::GaSettings& g, proto::CalStart base);

// The normalisation exactly as the board computes it for this run (fastga/replay.hpp).
using ahrs::fastga::board_normalisation;

// The dataset as received, in core form (heap: 48 KB).
std::unique_ptr<core::Dataset> make_dataset();

struct Verification {
  bool identical = false;  // every compared bit equal
  ojson report;            // what verification.json and the reply hold
};

// Replays the board's run on the host (daemon/fastga, the same code, settings and seed) and
// compares the 9 genes, the normalisation and the final fitness bit for bit with the board's
// result; also fits lm on the same data and says how far the board's fitness is from it.
// sin_inclination: the run's cal_start_vertical (nullopt for cal_start).
Verification verify_run(const core::Dataset& data, const proto::DatasetInfo& info,
                        const proto::CalResult& board,
                        std::optional<float> sin_inclination = std::nullopt);

// error (Failable): why the fit gave no result (Fault::failed).
struct HostFit : Failable {
  std::string method;  // ga, lm, rls
  core::Genes genes{};
  core::Normalisation norm{};
  core::FitnessSummary fitness{};  // of the float genes the board will apply
  uint32_t generations = 0;
  uint64_t seed = 0;
  double elapsed_ms = 0.0;
  ojson extra = ojson::object();  // method-specific fields (iterations, ...)
};

// Fits the dataset on the host with `method`; ga uses `ga` (the paper preset and the options).
HostFit host_fit(const core::Dataset& data, const std::string& method, const core::GaSettings& ga);

// The genes a host method fits: rls fits the bias and the diagonal gains only (its k10, k20,
// k21 are 0 by construction, not calibrated); ga and lm all nine.
uint16_t host_gene_mask(const std::string& method);

// The cal_set that uploads a host fit to the board (dataset_id: the run's number), exactly as
// ahrsd sends it; the board applies these floats as they are.
proto::CalSet host_upload_of(const HostFit& fit, uint32_t dataset_id);

}  // namespace ahrs::ahrsd
