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

namespace ahrs::ahrsd {

struct FetchedDataset {
  proto::DatasetInfo info{};
  std::unique_ptr<core::Dataset> data;
  uint32_t requests = 0;  // dataset_read requests it took
};

// The board's last dataset and settings. expect_id: the run it must belong to. progress(read,
// total) after every chunk. Rides out the board dropping offline (waits for it and goes on:
// the dataset stays on the board until the next run). Throws CommandError: no_dataset, a CRC
// mismatch ("dataset_corrupt"), a new run started meanwhile, board_offline.
asio::awaitable<FetchedDataset> fetch_dataset(
    Board& board, std::optional<uint32_t> expect_id,
    const std::function<void(uint32_t read, uint32_t total)>& progress);

// board.json: what the board said about itself, its port and link state.
ojson board_json(const Board& board);

// result.json of a run that produced parameters (hostcal's result schema; the board's own
// result under "board_result" when there is one).
ojson result_json(const std::string& method, const core::Genes& genes,
                  const core::Normalisation& norm, double unit, const core::FitnessSummary& f,
                  uint32_t samples, uint32_t generations, uint64_t seed, double elapsed_ms,
                  ojson extra);

}  // namespace ahrs::ahrsd
