// DatasetDownload (daemon/fastga download.hpp), the steps every host takes to read a board's
// dataset back: the samples assembled in order whatever the chunk size, and each way the board's
// answers can be wrong refused with the first error kept and named.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "ahrs/fastga/download.hpp"
#include "ahrs/protocol/protocol.hpp"

using namespace ahrs;
namespace proto = ahrs::protocol;
using fastga::DatasetDownload;
using fastga::DownloadError;

namespace {

// A board's dataset of n samples and its dataset_info, as the board reports them.
struct Board {
  explicit Board(uint16_t n) {
    info.dataset_id = 12;
    info.count = n;
    info.mag_scale = 0.15f;
    info.acc_scale = 0.001f;
    for (uint16_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) {
        mag[i][k] = static_cast<int16_t>(i * 3 + k - 700);
        acc[i][k] = static_cast<int16_t>(1000 - i - k);
      }
      info.crc = proto::crc32c_sample(info.crc, mag[i], acc[i]);
    }
  }
  proto::DatasetChunk answer(const proto::DatasetRead& rq) const {
    proto::DatasetChunk ch;
    ch.dataset_id = rq.dataset_id;
    ch.offset = rq.offset;
    ch.count = rq.count;
    for (uint32_t i = 0; i < rq.count; ++i)
      for (int k = 0; k < 3; ++k) {
        ch.samples[i].mag[k] = mag[rq.offset + i][k];
        ch.samples[i].acc[k] = acc[rq.offset + i][k];
      }
    return ch;
  }
  proto::DatasetInfo info{};
  int16_t mag[100][3] = {};
  int16_t acc[100][3] = {};
};

TEST(DatasetDownload, AssemblesEverySampleInOrderWhateverTheChunk) {
  const Board b(97);
  for (uint32_t chunk : {1u, 7u, 20u, 200u}) {
    DatasetDownload dl;
    ASSERT_EQ(dl.begin(b.info, 12u), DownloadError::none);
    int requests = 0;
    while (!dl.complete()) {
      const proto::DatasetRead rq = dl.next(chunk);
      EXPECT_LE(rq.count, proto::kMaxChunkSamples);
      ASSERT_EQ(dl.accept(rq, b.answer(rq)), DownloadError::none) << dl.text();
      ++requests;
    }
    EXPECT_EQ(requests, (97 + std::min(chunk, 20u) - 1) / std::min(chunk, 20u));
    ASSERT_EQ(dl.finish(), DownloadError::none) << dl.text();
    EXPECT_EQ(dl.crc(), b.info.crc);
    const std::unique_ptr<core::Dataset> d = dl.take();
    EXPECT_EQ(d->count, 97u);
    EXPECT_EQ(d->mag_scale, 0.15f);
    EXPECT_EQ(d->acc_scale, 0.001f);
    for (int i = 0; i < 97; ++i)
      for (int k = 0; k < 3; ++k) {
        ASSERT_EQ(d->samples[i].mag[k], b.mag[i][k]) << "sample " << i;
        ASSERT_EQ(d->samples[i].acc[k], b.acc[i][k]) << "sample " << i;
      }
  }
}

TEST(DatasetDownload, ADatasetOfAnotherRunIsRefused) {
  DatasetDownload dl;
  EXPECT_EQ(dl.begin(Board(5).info, 11u), DownloadError::wrong_run);
  EXPECT_EQ(dl.text(), "the dataset is of run 12, not of run 11");
}

TEST(DatasetDownload, ACountAboveTheCapacityIsRefused) {
  Board b(5);
  b.info.count = static_cast<uint16_t>(core::kDatasetCapacity + 1);
  DatasetDownload dl;
  EXPECT_EQ(dl.begin(b.info), DownloadError::over_capacity);
  EXPECT_NE(dl.text().find(std::to_string(core::kDatasetCapacity + 1) + " samples"),
            std::string::npos) << dl.text();
}

TEST(DatasetDownload, AChunkNotTheOneAskedForIsRefusedAndTheFirstErrorKept) {
  const Board b(50);
  DatasetDownload dl;
  ASSERT_EQ(dl.begin(b.info), DownloadError::none);
  proto::DatasetRead rq = dl.next();
  ASSERT_EQ(dl.accept(rq, b.answer(rq)), DownloadError::none);
  rq = dl.next();
  proto::DatasetRead other = rq;
  other.offset = 0;  // a stale answer: the first chunk again
  EXPECT_EQ(dl.accept(rq, b.answer(other)), DownloadError::wrong_chunk);
  EXPECT_EQ(dl.text(), "dataset 12: the dataset_chunk at sample 20 is not the one asked for");
  EXPECT_EQ(dl.received(), 20u);
  EXPECT_EQ(dl.accept(rq, b.answer(rq)), DownloadError::wrong_chunk);  // the first error stays
  EXPECT_EQ(dl.finish(), DownloadError::wrong_chunk);
}

TEST(DatasetDownload, SamplesThatDoNotMatchTheBoardsCrcAreRefused) {
  const Board b(30);
  DatasetDownload dl;
  ASSERT_EQ(dl.begin(b.info), DownloadError::none);
  while (!dl.complete()) {
    const proto::DatasetRead rq = dl.next();
    proto::DatasetChunk ch = b.answer(rq);
    if (rq.offset == 20) ch.samples[3].mag[1] ^= 1;  // one bit the frame's CRC did not catch
    ASSERT_EQ(dl.accept(rq, ch), DownloadError::none);
  }
  EXPECT_EQ(dl.finish(), DownloadError::crc_mismatch);
  EXPECT_NE(dl.text().find("the board says 0x"), std::string::npos) << dl.text();
}

TEST(DatasetDownload, FinishingEarlyIsRefused) {
  const Board b(30);
  DatasetDownload dl;
  ASSERT_EQ(dl.begin(b.info), DownloadError::none);
  const proto::DatasetRead rq = dl.next();
  ASSERT_EQ(dl.accept(rq, b.answer(rq)), DownloadError::none);
  EXPECT_EQ(dl.finish(), DownloadError::incomplete);
  EXPECT_EQ(dl.text(), "dataset 12: 20 of its 30 samples read");
}

}  // namespace
