#include "ahrs/fastga/download.hpp"

#include <algorithm>
#include <cstdio>

#include "ahrs/protocol/protocol.hpp"

namespace ahrs::fastga {

namespace proto = ahrs::protocol;

DownloadError DatasetDownload::fail(DownloadError e, uint32_t at) {
  if (error_ == DownloadError::none) {
    error_ = e;
    error_at_ = at;
  }
  return error_;
}

DownloadError DatasetDownload::begin(const proto::DatasetInfo& info,
                                     std::optional<uint32_t> expect_id) {
  if (error_ != DownloadError::none) return error_;
  if (!data_) data_ = std::make_unique<core::Dataset>();
  info_ = info;
  offset_ = 0;
  crc_ = 0;
  if (expect_id && info.dataset_id != *expect_id) {
    expect_id_ = *expect_id;
    return fail(DownloadError::wrong_run, 0);
  }
  if (info.count > core::kDatasetCapacity) return fail(DownloadError::over_capacity, 0);
  data_->count = info.count;
  data_->mag_scale = info.mag_scale;
  data_->acc_scale = info.acc_scale;
  return DownloadError::none;
}

proto::DatasetRead DatasetDownload::next(uint32_t chunk) const {
  chunk = std::clamp<uint32_t>(chunk, 1, proto::kMaxChunkSamples);
  proto::DatasetRead rq;
  rq.dataset_id = info_.dataset_id;
  rq.offset = offset_;
  const uint32_t total = info_.count;
  rq.count = static_cast<uint8_t>(std::min(chunk, total - std::min(offset_, total)));
  return rq;
}

DownloadError DatasetDownload::accept(const proto::DatasetRead& asked,
                                      const proto::DatasetChunk& ch) {
  if (error_ != DownloadError::none) return error_;
  if (ch.dataset_id != asked.dataset_id || ch.offset != asked.offset || ch.count != asked.count ||
      ch.offset != offset_ || ch.count == 0 || ch.count > uint32_t{info_.count} - offset_)
    return fail(DownloadError::wrong_chunk, asked.offset);
  for (uint32_t i = 0; i < ch.count; ++i) {
    core::RawSample& s = data_->samples[offset_ + i];
    std::copy(ch.samples[i].mag, ch.samples[i].mag + 3, s.mag);
    std::copy(ch.samples[i].acc, ch.samples[i].acc + 3, s.acc);
    crc_ = proto::crc32c_sample(crc_, s.mag, s.acc);
  }
  offset_ += ch.count;
  return DownloadError::none;
}

DownloadError DatasetDownload::finish() {
  if (error_ != DownloadError::none) return error_;
  if (!complete()) return fail(DownloadError::incomplete, offset_);
  if (crc_ != info_.crc) return fail(DownloadError::crc_mismatch, 0);
  return DownloadError::none;
}

std::string DatasetDownload::text() const {
  char buf[160];
  switch (error_) {
    case DownloadError::none:
      return {};
    case DownloadError::wrong_run:
      std::snprintf(buf, sizeof buf, "the dataset is of run %u, not of run %u",
                    static_cast<unsigned>(info_.dataset_id), static_cast<unsigned>(expect_id_));
      break;
    case DownloadError::over_capacity:
      std::snprintf(buf, sizeof buf, "dataset_info counts %u samples, above the capacity of %u",
                    static_cast<unsigned>(info_.count),
                    static_cast<unsigned>(core::kDatasetCapacity));
      break;
    case DownloadError::wrong_chunk:
      std::snprintf(buf, sizeof buf,
                    "dataset %u: the dataset_chunk at sample %u is not the one asked for",
                    static_cast<unsigned>(info_.dataset_id), static_cast<unsigned>(error_at_));
      break;
    case DownloadError::incomplete:
      std::snprintf(buf, sizeof buf, "dataset %u: %u of its %u samples read",
                    static_cast<unsigned>(info_.dataset_id), static_cast<unsigned>(offset_),
                    static_cast<unsigned>(info_.count));
      break;
    case DownloadError::crc_mismatch:
      std::snprintf(buf, sizeof buf,
                    "dataset %u: CRC-32C 0x%08x of the samples read, the board says 0x%08x",
                    static_cast<unsigned>(info_.dataset_id), static_cast<unsigned>(crc_),
                    static_cast<unsigned>(info_.crc));
      break;
  }
  return buf;
}

}  // namespace ahrs::fastga
