// A board's dataset read back over the protocol (PROTOCOL.md: dataset_info, then dataset_read
// in chunks), as steps without a transport: ahrsd's asynchronous fetch, ahrs-onboard-bench and
// the emulator's end-to-end tests each carry the frames their own way and share what is checked
// (the run, the capacity, each chunk is the one asked for, the CRC-32C over every sample) and
// how the samples are assembled. A download that passes finish() holds the exact dataset the
// board's run used, which is what makes a host replay of it mean anything.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "ahrs/core/dataset.hpp"
#include "ahrs/protocol/msg_dataset.hpp"

namespace ahrs::fastga {

// Why a download cannot go on; text() gives the one line, with the numbers, for each.
enum class DownloadError : uint8_t {
  none = 0,
  wrong_run,       // the dataset belongs to another run than the one asked for
  over_capacity,   // dataset_info counts more samples than a dataset holds
  wrong_chunk,     // a dataset_chunk is not the one its dataset_read asked for
  incomplete,      // finish() before every sample was received
  crc_mismatch,    // the samples read do not have the CRC-32C the board reported
};

class DatasetDownload {
 public:
  // Checks the board's dataset_info (expect_id: the run it must belong to) and sizes the
  // dataset. Every later step is refused after an error; the first error is kept.
  DownloadError begin(const protocol::DatasetInfo& info,
                      std::optional<uint32_t> expect_id = std::nullopt);
  // True when every sample has been received.
  [[nodiscard]] bool complete() const { return offset_ >= info_.count; }
  // The next request: up to `chunk` samples (1..kMaxChunkSamples) from the first one missing.
  [[nodiscard]] protocol::DatasetRead next(uint32_t chunk = protocol::kMaxChunkSamples) const;
  // Takes the chunk answering `asked` (as returned by next()).
  DownloadError accept(const protocol::DatasetRead& asked, const protocol::DatasetChunk& chunk);
  // After the last chunk: the CRC-32C of the samples against dataset_info's.
  DownloadError finish();

  // The error of the first step that failed, in one line (empty for none).
  [[nodiscard]] std::string text() const;
  [[nodiscard]] DownloadError error() const { return error_; }
  [[nodiscard]] const protocol::DatasetInfo& info() const { return info_; }
  [[nodiscard]] uint32_t received() const { return offset_; }
  [[nodiscard]] uint32_t crc() const { return crc_; }  // over the samples received so far
  // The samples so far; not after take().
  [[nodiscard]] const core::Dataset& data() const { return *data_; }
  // Hands the dataset over (a Dataset is large: it lives on the heap). The download is done
  // then: a begin() after it starts a new one.
  std::unique_ptr<core::Dataset> take() { return std::move(data_); }

 private:
  DownloadError fail(DownloadError e, uint32_t at);

  protocol::DatasetInfo info_{};
  std::unique_ptr<core::Dataset> data_ = std::make_unique<core::Dataset>();
  uint32_t offset_ = 0;
  uint32_t crc_ = 0;
  uint32_t expect_id_ = 0;
  uint32_t error_at_ = 0;  // the sample offset of a wrong chunk
  DownloadError error_ = DownloadError::none;
};

}  // namespace ahrs::fastga
