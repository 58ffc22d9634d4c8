// The on-device method "GA, then refinement" through the protocol: the board's cal_result holds
// the refined genes and the GA's beside them, the host replays both bit for bit from the
// downloaded dataset, the refinement is cancellable, and cal_start's method fields are checked.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "ahrs/core/ga.hpp"
#include "ahrs/core/normalise.hpp"
#include "ahrs/app/run_settings.hpp"
#include "ahrs/core/refine.hpp"
#include "ahrs/core/vertical.hpp"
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
  bool saw_vertical = false;
};

// Polls until the run's cal_result; `cancel_when_refining` sends cal_cancel once it refines.
template <class Start>
Outcome run(Bench& b, const Start& s, bool cancel_when_refining = false) {
  Outcome out;
  (void)expect_ack(b.request(s));
  for (int polls = 0; polls < 400000; ++polls) {
    b.clock.t_us += b.app->job().collecting() ? kCollectStepUs : kFitStepUs;
    b.poll();
    if (b.app->job().phase() == ahrs::app::CalPhase::vertical) out.saw_vertical = true;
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

// A vehicle that can only yaw: a turn of heading every 10 s, a ±2° wobble in pitch
// and roll, the field of scripts.hpp at 70° through the distortion d.
ahrs::app::SensorReading yaw_reading(uint64_t t_us, const Distortion& d) {
  const double t = static_cast<double>(t_us) * 1e-6;
  ahrs::app::SensorReading r =
      attitude_reading(t * 36.0, 2.0 * std::sin(t * 1.3), 2.0 * std::cos(t * 2.9));
  for (int a = 2; a >= 0; --a) {  // (I + K)·x + ΔX in counts, from the last row up
    double v = r.mag[a] + d.bias[a];
    for (int c = 0; c <= a; ++c) v += d.k[a][c] * r.mag[c];
    r.mag[a] = clamp16(v);
  }
  return r;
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

// The host's replay of a refined run from its downloaded dataset: the board's normalisation (the
// sphere fit), its GA stepped in slices as the board steps it, then its refinement.
struct HostReplay {
  ahrs::core::GaSettings settings;
  ahrs::core::GaResult result;
  ahrs::core::RefineResult refine;
};

void replay_refined(const ahrs::core::Dataset& data, const proto::DatasetInfo& info,
                    HostReplay& out) {
  ahrs::core::Normalisation norm;
  ASSERT_EQ(ahrs::core::normalise_sphere_fit(data, norm), ahrs::core::Status::ok);
  out.settings = ahrs::app::ga_settings_of(info.settings, data, norm);
  static ahrs::core::GaRun ga;  // large: not on the stack
  ASSERT_EQ(ga.start(data, norm, out.settings), ahrs::core::Status::ok);
  while (!ga.step(97)) {
  }
  const ahrs::core::Status gs = ga.finish(out.result);
  ASSERT_EQ(ahrs::core::refine_ga_result(data, out.settings,
                                         ahrs::app::refine_iterations_of(info.settings), gs,
                                         out.result, out.refine),
            ahrs::core::Status::ok);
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
  HostReplay replay;
  ASSERT_NO_FATAL_FAILURE(replay_refined(data, info, replay));
  const ahrs::core::GaResult& host = replay.result;
  const ahrs::core::RefineResult& r = replay.refine;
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

// cal_start_vertical on a board that can only yaw: the board fits the vertical axis from the dip
// at the inclination sent (after the GA and the refinement of the reduced model), reports the
// model with the vertical genes, the dip at the inclination, and the host replays every step
// bit for bit from the downloaded dataset; the same run without the inclination leaves the dip
// degrees off.
TEST(FirmwareVertical, AYawOnlyRunFitsTheVerticalAxisAndReplaysBitForBit) {
  Bench b([](uint64_t t) { return yaw_reading(t, Distortion{}); });
  const proto::Info info = b.hello();
  EXPECT_NE(info.capabilities & proto::capability::vertical_fit, 0u);
  proto::CalStartVertical m;
  m.start = refined(2048, 100, 20);
  m.start.gene_mask = ahrs::core::kYawGenes;
  m.sin_inclination = static_cast<float>(std::sin(kInclinationDeg * kPi / 180.0));
  const Outcome o = run(b, m);
  ASSERT_TRUE(o.ended);
  ASSERT_EQ(o.result.status, ErrorCode::ok) << static_cast<int>(o.result.status);
  EXPECT_TRUE(o.saw_vertical);
  EXPECT_EQ(o.result.gene_mask, ahrs::core::kYawVerticalGenes);
  EXPECT_NEAR(o.result.dip_deg, kInclinationDeg, 0.5);
  EXPECT_NE(o.result.genes[ahrs::core::kDx2], 0.0f);
  EXPECT_EQ(o.result.genes[ahrs::core::kK22], 0.0f);

  static ahrs::core::Dataset data;  // 48 KB: not on the stack
  const proto::DatasetInfo di = download(b, data);
  HostReplay replay;
  ASSERT_NO_FATAL_FAILURE(replay_refined(data, di, replay));
  const ahrs::core::GaSettings& s = replay.settings;
  ahrs::core::GaResult& host = replay.result;
  const ahrs::core::RefineResult& r = replay.refine;
  ahrs::core::VerticalSettings vs;
  vs.sin_inclination = m.sin_inclination;
  vs.accel_tolerance = s.accel_tolerance;
  ahrs::core::VerticalResult v;
  ASSERT_EQ(ahrs::core::fit_vertical(data, host.norm, host.genes, vs, v), ahrs::core::Status::ok);
  ASSERT_EQ(ahrs::core::vertical_result(data, s, v, host), ahrs::core::Status::ok);
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(bits(host.genes.s[i]), bits(o.result.genes[i])) << "gene " << i;
    EXPECT_EQ(bits(r.start_genes.s[i]), bits(o.result.ga_genes[i])) << "GA gene " << i;
  }
  EXPECT_EQ(bits(host.norm.scale), bits(o.result.scale));
  EXPECT_EQ(bits(host.fitness.sse), bits(o.result.sse));

  // Without the inclination, the reduced model leaves the vertical axis, and the dip, wrong.
  Bench plain([](uint64_t t) { return yaw_reading(t, Distortion{}); });
  plain.hello();
  const Outcome p = run(plain, m.start);
  ASSERT_TRUE(p.ended);
  ASSERT_EQ(p.result.status, ErrorCode::ok);
  EXPECT_FALSE(p.saw_vertical);
  EXPECT_EQ(p.result.gene_mask, ahrs::core::kYawGenes);
  EXPECT_GT(std::fabs(p.result.dip_deg - kInclinationDeg), 2.0);
}

TEST(FirmwareVertical, AnInclinationOutOfRangeIsRefusedWithItsOffset) {
  Bench b([](uint64_t t) { return yaw_reading(t, Distortion{}); });
  b.hello();
  proto::CalStartVertical m;
  m.start = refined(512, 100, 20);
  for (float bad : {1.0f, -1.0f, 2.5f}) {  // (the codec sends no NaN)
    m.sin_inclination = bad;
    const proto::Nack n = expect_nack(b.request(m), ErrorCode::bad_value);
    EXPECT_EQ(n.offset, proto::payload_offset(m, &m.sin_inclination));
  }
  m.sin_inclination = 0.5f;
  m.start.population = 3;  // a cal_start field: the same offset as in cal_start
  const proto::Nack n = expect_nack(b.request(m), ErrorCode::bad_value);
  EXPECT_EQ(n.offset, proto::payload_offset(m.start, &m.start.population));
  EXPECT_FALSE(b.app->job().active());
}

TEST(FirmwareVertical, ABoardWithoutAnAccelerometerDoesNotTakeTheRequest) {
  Bench b([](uint64_t t) { return yaw_reading(t, Distortion{}); });
  b.sensors.acc_scale = 0.0f;
  b.reboot();
  const proto::Info info = b.hello();
  EXPECT_EQ(info.capabilities & proto::capability::vertical_fit, 0u);
  proto::CalStartVertical m;
  m.start = refined(512, 100, 20);
  m.sin_inclination = 0.9f;
  (void)expect_nack(b.request(m), ErrorCode::unknown_message);
  EXPECT_FALSE(b.app->job().active());  // nothing collects only to fail at the end
}
