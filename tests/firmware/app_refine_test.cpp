// The on-device method "GA, then refinement" through the protocol: the board's cal_result holds
// the refined genes and the GA's beside them, the host replays both bit for bit from the
// downloaded dataset, the refinement is cancellable, and cal_start's method fields are checked.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <vector>

#include "ahrs/core/ga.hpp"
#include "ahrs/core/normalise.hpp"
#include "ahrs/app/run_settings.hpp"
#include "ahrs/core/refine.hpp"
#include "ahrs/protocol/codec.hpp"
#include "host.hpp"
#include "scripts.hpp"

using namespace fw_test;
using proto::ErrorCode;

namespace {

constexpr uint64_t kCollectStepUs = 10000;
constexpr uint64_t kFitStepUs = 3000;

uint32_t bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

Bench manoeuvre_bench() {
  return Bench([](uint64_t t) { return manoeuvre_reading(t, Distortion{}); });
}

proto::CalStart refined(uint16_t samples, uint32_t generations, uint16_t trials) {
  proto::CalStart s;
  s.dataset_size = samples;
  s.generations = generations;
  s.seed = 11;
  s.method = proto::CalMethod::on_device_ga_lm;
  s.refine_iterations = trials;
  return s;
}

struct Outcome {
  proto::CalResult result{};
  bool ended = false;
  bool saw_refining = false;
};

// Polls until the run's cal_result; `cancel_when_refining` sends cal_cancel once it refines.
Outcome run(Bench& b, const proto::CalStart& s, bool cancel_when_refining = false) {
  Outcome out;
  (void)expect_ack(b.request(s));
  for (int polls = 0; polls < 400000; ++polls) {
    b.clock.t_us += b.app->job().collecting() ? kCollectStepUs : kFitStepUs;
    b.poll();
    if (b.app->job().phase() == ahrs::app::CalPhase::refining) {
      out.saw_refining = true;
      if (cancel_when_refining) {
        (void)expect_ack(b.request(proto::CalCancel{}));
        cancel_when_refining = false;
      }
    }
    const auto results = b.events_of<proto::CalResult>();
    if (!results.empty()) {
      out.result = results.back();
      out.ended = true;
      break;
    }
  }
  return out;
}

// The host's copy of the board's last dataset, from dataset_info and dataset_read alone.
proto::DatasetInfo download(Bench& b, ahrs::core::Dataset& data) {
  const auto r = b.request(proto::DatasetInfoGet{});
  EXPECT_TRUE(r && r->is<proto::DatasetInfo>());
  if (!r || !r->is<proto::DatasetInfo>()) return {};
  const proto::DatasetInfo info = r->as<proto::DatasetInfo>();
  data.count = info.count;
  data.mag_scale = info.mag_scale;
  data.acc_scale = info.acc_scale;
  for (uint32_t off = 0; off < info.count;) {
    proto::DatasetRead rd;
    rd.dataset_id = info.dataset_id;
    rd.offset = off;
    rd.count = static_cast<uint8_t>(std::min<uint32_t>(proto::kMaxChunkSamples, info.count - off));
    const auto c = b.request(rd);
    EXPECT_TRUE(c && c->is<proto::DatasetChunk>());
    if (!c || !c->is<proto::DatasetChunk>()) return info;
    const proto::DatasetChunk chunk = c->as<proto::DatasetChunk>();
    for (uint32_t i = 0; i < chunk.count; ++i)
      for (int k = 0; k < 3; ++k) {
        data.samples[off + i].mag[k] = chunk.samples[i].mag[k];
        data.samples[off + i].acc[k] = chunk.samples[i].acc[k];
      }
    off += chunk.count;
  }
  return info;
}

}  // namespace

TEST(FirmwareRefinement, ResultIsRefinedAndReplayedBitForBit) {
  Bench b = manoeuvre_bench();
  b.hello();
  const Outcome o = run(b, refined(2048, 100, 20));
  ASSERT_TRUE(o.ended);
  ASSERT_EQ(o.result.status, ErrorCode::ok);
  EXPECT_TRUE(o.saw_refining);
  EXPECT_EQ(o.result.method, proto::CalMethod::on_device_ga_lm);
  EXPECT_GT(o.result.refine_trials, 0u);
  EXPECT_LE(o.result.refine_trials, 20u);
  EXPECT_LT(o.result.objective, o.result.ga_objective);

  static ahrs::core::Dataset data;  // 48 KB: not on the stack
  const proto::DatasetInfo info = download(b, data);
  EXPECT_EQ(info.settings.method, proto::CalMethod::on_device_ga_lm);
  ahrs::core::Normalisation norm;
  ASSERT_EQ(ahrs::core::normalise_sphere_fit(data, norm), ahrs::core::Status::ok);
  const ahrs::core::GaSettings s = ahrs::app::ga_settings_of(info.settings, data, norm);
  static ahrs::core::GaRun ga;
  ASSERT_EQ(ga.start(data, norm, s), ahrs::core::Status::ok);
  while (!ga.step(97)) {
  }
  ahrs::core::GaResult host;
  const ahrs::core::Status gs = ga.finish(host);
  ahrs::core::RefineResult r;
  ASSERT_EQ(ahrs::core::refine_ga_result(data, s, ahrs::app::refine_iterations_of(info.settings), gs,
                                         host, r),
            ahrs::core::Status::ok);
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(bits(host.genes.s[i]), bits(o.result.genes[i])) << "gene " << i;
    EXPECT_EQ(bits(r.start_genes.s[i]), bits(o.result.ga_genes[i])) << "GA gene " << i;
  }
  EXPECT_EQ(bits(host.fitness.sse), bits(o.result.sse));
  EXPECT_EQ(bits(host.fitness.rms), bits(o.result.rms));
  EXPECT_EQ(bits(r.objective), bits(o.result.objective));
  EXPECT_EQ(bits(r.start_objective), bits(o.result.ga_objective));
  EXPECT_EQ(r.iterations, o.result.refine_trials);
  // The refinement moved the genes: the GA alone is not what was reported.
  bool moved = false;
  for (int i = 0; i < 9; ++i) moved = moved || bits(o.result.ga_genes[i]) != bits(o.result.genes[i]);
  EXPECT_TRUE(moved);

  // The active calibration is the refined one.
  const auto st = b.request(proto::CalGet{});
  ASSERT_TRUE(st && st->is<proto::CalStateReply>());
  for (int i = 0; i < 9; ++i)
    EXPECT_EQ(bits(st->as<proto::CalStateReply>().params.genes[i]), bits(o.result.genes[i]));
}

TEST(FirmwareRefinement, TheGaAloneReportsItsGenesTwiceAndNoTrial) {
  Bench b = manoeuvre_bench();
  b.hello();
  proto::CalStart s = refined(2048, 100, 0);
  s.method = proto::CalMethod::on_device_ga;
  const Outcome o = run(b, s);
  ASSERT_TRUE(o.ended);
  ASSERT_EQ(o.result.status, ErrorCode::ok);
  EXPECT_FALSE(o.saw_refining);
  EXPECT_EQ(o.result.method, proto::CalMethod::on_device_ga);
  EXPECT_EQ(o.result.refine_trials, 0u);
  EXPECT_EQ(o.result.objective, 0.0f);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(bits(o.result.ga_genes[i]), bits(o.result.genes[i]));
}

TEST(FirmwareRefinement, CancelDuringTheRefinementEndsTheRun) {
  Bench b = manoeuvre_bench();
  b.hello();
  const Outcome o = run(b, refined(1024, 50, 100), true);
  ASSERT_TRUE(o.ended);
  EXPECT_TRUE(o.saw_refining);
  EXPECT_EQ(o.result.status, ErrorCode::cancelled);
  EXPECT_FALSE(b.app->job().active());
}

TEST(FirmwareRefinement, MethodFieldsOutOfRangeAreRefusedWithTheirOffset) {
  Bench b = manoeuvre_bench();
  b.hello();
  proto::CalStart s = refined(512, 100, 0);  // method 1 needs 1..100 trials
  proto::Nack n = expect_nack(b.request(s), ErrorCode::bad_value);
  EXPECT_EQ(n.offset, proto::payload_offset(s, &s.refine_iterations));
  s.refine_iterations = 101;
  n = expect_nack(b.request(s), ErrorCode::bad_value);
  EXPECT_EQ(n.offset, proto::payload_offset(s, &s.refine_iterations));
  s.method = proto::CalMethod::on_device_ga;  // the GA alone takes no trials
  s.refine_iterations = 5;
  n = expect_nack(b.request(s), ErrorCode::bad_value);
  EXPECT_EQ(n.offset, proto::payload_offset(s, &s.refine_iterations));
  EXPECT_FALSE(b.app->job().active());
}
