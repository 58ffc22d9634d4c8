// A host fit reaches the board as the floats the host computed: ahrsd's own upload message
// (host_upload_of, what `calibrate --host` sends) goes through the firmware application's cal_set
// handler, and the calibration the board then applies (App::active_calibration, corrected with
// the board's apply_calibration) gives the host's corrected field and fitness, bit for bit.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <memory>

#include "ahrs/app/calibration.hpp"
#include "ahrs/core/fitness.hpp"
#include "ahrs/sim/mag_sim.hpp"
#include "counts_dataset.hpp"
#include "host.hpp"  // tests/firmware: the App on fake hardware, spoken to over its UART
#include "replay.hpp"

namespace {

namespace core = ahrs::core;
namespace proto = ahrs::protocol;
using namespace ahrs::ahrsd;
using daemon_test::counts_dataset;

uint32_t bits(float f) { return std::bit_cast<uint32_t>(f); }

TEST(HostUpload, TheBoardAppliesTheHostsFloatsBitForBit) {
  const auto d = counts_dataset(1000, 8);
  for (const char* method : {"ga", "lm", "rls"}) {
    SCOPED_TRACE(method);
    core::GaSettings g = core::preset_paper();
    g.generations = 300;
    const HostFit fit = host_fit(*d, method, g);
    ASSERT_TRUE(fit.why().empty()) << fit.why();
    const proto::CalSet set = host_upload_of(fit, 42);

    fw_test::Bench board([](uint64_t) { return ahrs::app::SensorReading{}; });
    board.hello();
    const auto ack = board.request(set);
    ASSERT_TRUE(ack.has_value());
    ASSERT_TRUE(ack->is<proto::Ack>()) << "the board refused the upload";
    const ahrs::app::CalibrationRecord& active = board.app->active_calibration();
    EXPECT_EQ(active.source, proto::CalSource::host_upload);
    EXPECT_EQ(active.gene_mask, set.params.gene_mask);
    EXPECT_EQ(active.dataset_id, 42u);

    // Every sample corrected by the board's apply path equals the host's correction of it.
    const float inv = 1.0f / fit.norm.scale;
    for (uint32_t i = 0; i < d->count; ++i) {
      const core::Vec3f host = core::correct(fit.genes, core::normalised(fit.norm, inv, d->samples[i]));
      const core::Vec3f dev = ahrs::app::apply_calibration(active, d->samples[i].mag);
      ASSERT_EQ(bits(host.x), bits(dev.x)) << "sample " << i;
      ASSERT_EQ(bits(host.y), bits(dev.y)) << "sample " << i;
      ASSERT_EQ(bits(host.z), bits(dev.z)) << "sample " << i;
    }
    // And so the fitness the host reports is the one of what the board applies.
    const core::FitnessSummary on_board = core::dataset_fitness(active.genes, *d, active.norm);
    EXPECT_EQ(bits(on_board.rms), bits(fit.fitness.rms));
    EXPECT_EQ(bits(active.fitness_rms), bits(fit.fitness.rms));

    // What cal_get reports back is the upload, field for field (ahrsd's read-back check).
    const auto got = board.request(proto::CalGet{});
    ASSERT_TRUE(got.has_value());
    const proto::CalStateReply back = got->as<proto::CalStateReply>();
    for (int i = 0; i < 9; ++i) EXPECT_EQ(bits(back.params.genes[i]), bits(set.params.genes[i])) << i;
    for (int i = 0; i < 3; ++i) EXPECT_EQ(bits(back.params.centre[i]), bits(set.params.centre[i])) << i;
    EXPECT_EQ(bits(back.params.scale), bits(set.params.scale));
  }
}

// rls fits six coefficients: its upload says so, and the board keeps the other three at 0.
TEST(HostUpload, RlsUploadsItsSixGenesOnly) {
  const auto d = counts_dataset(1000, 9);
  const HostFit fit = host_fit(*d, "rls", core::preset_paper());
  ASSERT_TRUE(fit.why().empty()) << fit.why();
  const proto::CalSet set = host_upload_of(fit, 1);
  EXPECT_EQ(set.params.gene_mask, 0x12f);
  for (int gene : {core::kK10, core::kK20, core::kK21}) EXPECT_EQ(set.params.genes[gene], 0.0f);
}

}  // namespace
