// Conversion of recordings into the core's Dataset: integer counts, quantisation, subsampling,
// normalisation and the normalised samples.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "ahrs/core/status.hpp"
#include "ahrs/error.hpp"
#include "ahrs/hostcal/dataset.hpp"

namespace {

using namespace ahrs::hostcal;
namespace core = ahrs::core;

// n points spread over a sphere (golden spiral) of the given radius and centre.
Recording sphere(std::size_t n, double radius, Vec3d centre, bool integer) {
  Recording r;
  r.source = "s.csv";
  r.header_line = 1;
  for (std::size_t k = 0; k < n; ++k) {
    const double z = 1.0 - 2.0 * (static_cast<double>(k) + 0.5) / static_cast<double>(n);
    const double rho = std::sqrt(1.0 - z * z), a = 2.399963229728653 * static_cast<double>(k);
    Vec3d p{centre[0] + radius * rho * std::cos(a), centre[1] + radius * rho * std::sin(a),
            centre[2] + radius * z};
    if (integer)
      for (double& v : p) v = std::round(v);
    r.mag.push_back(p);
    r.line.push_back(static_cast<uint32_t>(k + 2));
  }
  return r;
}

TEST(HostcalDataset, IntegerCountsAreTakenAsTheyAre) {
  const Recording r = sphere(500, 1800.0, {400, -300, 900}, true);
  auto data = std::make_unique<core::Dataset>();
  const DatasetInfo info = to_dataset(r, *data);
  EXPECT_TRUE(info.mag_integer);
  EXPECT_EQ(info.mag_unit, 1.0);
  EXPECT_EQ(data->mag_scale, 1.0f);
  EXPECT_EQ(data->acc_scale, 0.0f);
  ASSERT_EQ(data->count, 500u);
  for (uint32_t k = 0; k < 500; ++k)
    for (int j = 0; j < 3; ++j) ASSERT_EQ(data->samples[k].mag[j], r.mag[k][j]);
}

TEST(HostcalDataset, IntegersOutsideInt16AreQuantised) {
  const Recording r = sphere(100, 30000.0, {20000, 0, 0}, true);  // x up to 50000
  auto data = std::make_unique<core::Dataset>();
  const DatasetInfo info = to_dataset(r, *data);
  EXPECT_FALSE(info.mag_integer);
  EXPECT_GT(info.mag_unit, 1.0);
}

TEST(HostcalDataset, NonIntegerValuesAreQuantisedToThirtyThousandCounts) {
  const Recording r = sphere(1000, 48.0, {10.0, -20.0, 5.0}, false);  // µT
  auto data = std::make_unique<core::Dataset>();
  const DatasetInfo info = to_dataset(r, *data);
  EXPECT_FALSE(info.mag_integer);
  double largest = 0.0;
  for (const Vec3d& p : r.mag)
    for (double v : p) largest = std::max(largest, std::fabs(v));
  // The unit is max|value|/30000 as the board's float, and Dataset holds exactly that.
  EXPECT_EQ(info.mag_unit, static_cast<double>(static_cast<float>(largest / 30000.0)));
  EXPECT_EQ(static_cast<double>(data->mag_scale), info.mag_unit);
  int largest_count = 0;
  for (uint32_t k = 0; k < data->count; ++k)
    for (int j = 0; j < 3; ++j) {
      largest_count = std::max(largest_count, std::abs(static_cast<int>(data->samples[k].mag[j])));
      // Resolution: the error is at most half a count.
      ASSERT_LE(std::fabs(data->samples[k].mag[j] * info.mag_unit - r.mag[k][j]),
                0.5 * info.mag_unit * (1 + 1e-12));
    }
  EXPECT_EQ(largest_count, 30000);
}

TEST(HostcalDataset, AccelerometerQuantisedOnItsOwnUnit) {
  Recording r = sphere(50, 0.3, {0.1, 0.2, -0.05}, false);
  r.has_acc = true;
  for (std::size_t k = 0; k < r.mag.size(); ++k) r.acc.push_back({0.01 * k, -0.5, 1.0});
  auto data = std::make_unique<core::Dataset>();
  const DatasetInfo info = to_dataset(r, *data);
  EXPECT_EQ(info.acc_unit, static_cast<double>(static_cast<float>(1.0 / 30000.0)));
  EXPECT_EQ(data->samples[10].acc[2], 30000);
  EXPECT_EQ(data->samples[10].acc[1], -15000);
}

TEST(HostcalDataset, SubsampleIndices) {
  const auto same = subsample_indices(4096);
  ASSERT_EQ(same.size(), 4096u);
  EXPECT_EQ(same.back(), 4095u);
  const auto few = subsample_indices(10);
  ASSERT_EQ(few.size(), 10u);
  for (uint32_t i = 0; i < 10; ++i) EXPECT_EQ(few[i], i);
  const std::size_t n = 22743;  // the QMC5883L recording
  const auto idx = subsample_indices(n);
  ASSERT_EQ(idx.size(), 4096u);
  EXPECT_EQ(idx.front(), 0u);
  for (uint64_t k = 0; k < 4096; ++k) ASSERT_EQ(idx[k], k * n / 4096);
  for (std::size_t k = 1; k < idx.size(); ++k) ASSERT_GT(idx[k], idx[k - 1]);
  EXPECT_LT(idx.back(), n);
  EXPECT_GE(idx.back(), n - n / 4096 - 1);  // spread to the end of the recording
}

TEST(HostcalDataset, LongRecordingsAreSubsampledDeterministically) {
  const Recording r = sphere(10000, 1000.0, {0, 0, 0}, true);
  auto a = std::make_unique<core::Dataset>(), b = std::make_unique<core::Dataset>();
  const DatasetInfo info = to_dataset(r, *a);
  to_dataset(r, *b);
  EXPECT_EQ(info.source_count, 10000u);
  ASSERT_EQ(a->count, core::kDatasetCapacity);
  for (uint32_t k = 0; k < a->count; ++k) {
    const uint32_t i = static_cast<uint32_t>(uint64_t{k} * 10000 / 4096);
    ASSERT_EQ(info.picked[k], i);
    for (int j = 0; j < 3; ++j) {
      ASSERT_EQ(a->samples[k].mag[j], r.mag[i][j]);
      ASSERT_EQ(a->samples[k].mag[j], b->samples[k].mag[j]);
    }
  }
}

TEST(HostcalDataset, SphereFitNormalisationAndNormalisedSamples) {
  const Recording r = sphere(2000, 1800.0, {400, -300, 900}, true);
  auto data = std::make_unique<core::Dataset>();
  const DatasetInfo info = to_dataset(r, *data);
  const core::Normalisation n = normalise(*data, info, std::nullopt, r);
  EXPECT_NEAR(n.centre[0], 400.0, 0.5);
  EXPECT_NEAR(n.centre[1], -300.0, 0.5);
  EXPECT_NEAR(n.centre[2], 900.0, 0.5);
  EXPECT_NEAR(n.scale, 1800.0, 0.5);
  const auto norm = normalised_samples(*data, n);
  ASSERT_EQ(norm.size(), 2000u);
  for (std::size_t k = 0; k < norm.size(); ++k) {
    ASSERT_NEAR(std::hypot(norm[k][0], norm[k][1], norm[k][2]), 1.0, 1e-3);
    const Vec3d again = normalise_input(r.mag[k], n, info.mag_unit);
    for (int j = 0; j < 3; ++j) ASSERT_DOUBLE_EQ(again[j], norm[k][j]);
  }
}

TEST(HostcalDataset, FieldStrengthInInputUnits) {
  const Recording r = sphere(2000, 48.0, {10, -20, 5}, false);
  auto data = std::make_unique<core::Dataset>();
  const DatasetInfo info = to_dataset(r, *data);
  const core::Normalisation n = normalise(*data, info, 50.0, r);
  EXPECT_FLOAT_EQ(n.scale, static_cast<float>(50.0 / info.mag_unit));
  try {
    normalise(*data, info, 1e-9, r);
    FAIL() << "no error";
  } catch (const ahrs::Error& e) {
    EXPECT_NE(std::string(e.what()).find("s.csv: field strength 1e-09"), std::string::npos)
        << e.what();
  }
}

TEST(HostcalDataset, CoplanarSamplesAreRejectedNamingTheLines) {
  Recording r;
  r.source = "flat.csv";
  for (int k = 0; k < 40; ++k) {
    r.mag.push_back({std::round(500 * std::cos(0.3 * k)), std::round(500 * std::sin(0.3 * k)), 7});
    r.line.push_back(static_cast<uint32_t>(k + 2));
  }
  auto data = std::make_unique<core::Dataset>();
  const DatasetInfo info = to_dataset(r, *data);
  try {
    normalise(*data, info, std::nullopt, r);
    FAIL() << "no error";
  } catch (const ahrs::Error& e) {
    EXPECT_EQ(std::string(e.what()),
              std::string("flat.csv:2-41: ") + core::status_text(core::Status::degenerate_data));
  }
}

}  // namespace
