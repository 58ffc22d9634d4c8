// The on-device calibration through the protocol: collection from the live sensor, the GA run
// cooperatively in slices (progress at least every 250 ms or 1 %, ping and cancel answered while
// it runs), the result, the dataset download, and the host replay bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "ahrs/core/ga.hpp"
#include "ahrs/core/normalise.hpp"
#include "host.hpp"
#include "scripts.hpp"

using namespace fw_test;
using proto::ErrorCode;

namespace {

constexpr uint64_t kCollectStepUs = 10000;  // one poll per 100 Hz sample while collecting
constexpr uint64_t kFitStepUs = 3000;       // device time one GA slice is taken to cost

struct RunOutcome {
  uint32_t dataset_id = 0;
  proto::CalResult result{};
  bool ended = false;
  uint64_t polls = 0;
};

Bench manoeuvre_bench() {
  return Bench([](uint64_t t) { return manoeuvre_reading(t, Distortion{}); });
}

proto::CalStart settings(uint16_t samples = 1024, uint32_t generations = 200, uint64_t seed = 7) {
  proto::CalStart s;  // paper preset (Table 1) but for the size and the generations
  s.dataset_size = samples;
  s.generations = generations;
  s.seed = seed;
  return s;
}

// Starts a run and polls until its cal_result event, moving device time as the board would.
RunOutcome run(Bench& b, const proto::CalStart& s, uint64_t max_polls = 200000) {
  RunOutcome out;
  out.dataset_id = expect_ack(b.request(s)).value;
  while (out.polls++ < max_polls) {
    b.clock.t_us += b.app->job().collecting() ? kCollectStepUs : kFitStepUs;
    b.poll();
    const auto results = b.events_of<proto::CalResult>();
    if (!results.empty()) {
      out.result = results.back();
      out.ended = true;
      break;
    }
  }
  return out;
}

// The same GA settings as the board derives from cal_start (written out again here, so a
// mistake in the board's conversion shows as a replay mismatch).
ahrs::core::GaSettings ga_from(const proto::CalStart& m) {
  ahrs::core::GaSettings g;
  g.population = m.population;
  g.subset = m.subset;
  g.generations = m.generations;
  g.elite = m.elite;
  g.mutation_probability = m.mutation_probability;
  g.crossover_probability = m.crossover_probability;
  g.h0 = m.h0;
  g.tolerance = m.tolerance;
  g.selection = static_cast<ahrs::core::Selection>(m.selection);
  g.tournament_size = m.tournament_size;
  g.bounds = {m.bound_bias, m.bound_gain, m.bound_misalignment};
  g.seed = m.seed;
  return g;
}

// Downloads the board's last dataset through dataset_info and dataset_read.
struct Download {
  proto::DatasetInfo info{};
  std::vector<proto::DatasetSample> samples;
  uint32_t crc = 0;
};
Download download(Bench& b) {
  Download d;
  const auto r = b.request(proto::DatasetInfoGet{});
  EXPECT_TRUE(r && r->is<proto::DatasetInfo>());
  if (!r || !r->is<proto::DatasetInfo>()) return d;
  d.info = r->as<proto::DatasetInfo>();
  for (uint32_t off = 0; off < d.info.count;) {
    proto::DatasetRead rd;
    rd.dataset_id = d.info.dataset_id;
    rd.offset = off;
    rd.count = static_cast<uint8_t>(std::min<uint32_t>(proto::kMaxChunkSamples, d.info.count - off));
    const auto c = b.request(rd);
    EXPECT_TRUE(c && c->is<proto::DatasetChunk>());
    if (!c || !c->is<proto::DatasetChunk>()) return d;
    const proto::DatasetChunk chunk = c->as<proto::DatasetChunk>();
    EXPECT_EQ(chunk.offset, off);
    for (uint32_t i = 0; i < chunk.count; ++i) {
      d.samples.push_back(chunk.samples[i]);
      d.crc = proto::crc32c_sample(d.crc, chunk.samples[i].mag, chunk.samples[i].acc);
    }
    off += chunk.count;
  }
  return d;
}

uint32_t bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

}  // namespace

TEST(FirmwareCalibration, FullDatasetRunReportsResultAndBecomesActive) {
  Bench b = manoeuvre_bench();
  b.hello();
  const RunOutcome r = run(b, settings(4096, 300, 11));
  ASSERT_TRUE(r.ended);
  const proto::CalResult& res = r.result;
  EXPECT_EQ(res.status, ErrorCode::ok) << proto::error_code_text(res.status);
  EXPECT_EQ(res.dataset_id, r.dataset_id);
  EXPECT_EQ(res.dataset_count, 4096);
  EXPECT_EQ(res.generations, 300u);
  EXPECT_EQ(res.seed, 11u);
  EXPECT_EQ(res.gene_mask, proto::kAllGenes);
  EXPECT_EQ(res.dataset_crc, b.app->job().dataset_crc());
  // Device time of the GA phase only: the slices (3 ms each), not the 41 s of collection.
  EXPECT_GT(res.elapsed_us, 0u);
  EXPECT_LT(res.elapsed_us, 5000000u);
  // The scripted distortion is mild and the noise ±2 counts of 500: a good fit.
  EXPECT_LT(res.rms, 0.02f);
  EXPECT_GT(res.scale, 400.0f);
  EXPECT_GT(res.coverage, 0.9f);
  // Applied: cal_get shows it, source on-device GA.
  const auto g = b.request(proto::CalGet{});
  ASSERT_TRUE(g);
  const proto::CalStateReply st = g->as<proto::CalStateReply>();
  EXPECT_EQ(st.state, proto::CalState::active);
  EXPECT_EQ(st.params.source, proto::CalSource::on_device_ga);
  EXPECT_EQ(st.params.method, proto::FitMethod::ga);
  EXPECT_EQ(st.params.dataset_id, r.dataset_id);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(bits(st.params.genes[i]), bits(res.genes[i]));
  EXPECT_EQ(bits(st.params.scale), bits(res.scale));
  // And cal_result_get answers the same result again.
  const auto again = b.request(proto::CalResultGet{});
  ASSERT_TRUE(again);
  EXPECT_EQ(again->payload, b.frames_of<proto::CalResult>().back()->payload);
}

TEST(FirmwareCalibration, ProgressAtLeastEvery250msOrOnePercent) {
  Bench b = manoeuvre_bench();
  b.hello();
  const proto::CalStart s = settings(1024, 400);
  const RunOutcome r = run(b, s);
  ASSERT_TRUE(r.ended);
  const auto frames = b.frames_of<proto::CalProgress>();
  ASSERT_GT(frames.size(), 10u);
  bool saw_collecting = false, saw_fitting = false;
  for (size_t i = 1; i < frames.size(); ++i) {
    const proto::CalProgress a = frames[i - 1]->as<proto::CalProgress>();
    const proto::CalProgress c = frames[i]->as<proto::CalProgress>();
    if (a.phase != c.phase) continue;  // a phase change is reported on its own
    const uint64_t dt = c.elapsed_us - a.elapsed_us;
    if (c.phase == proto::CalPhase::collecting) {
      saw_collecting = true;
      EXPECT_TRUE(dt <= 250000 + kCollectStepUs || c.samples_collected - a.samples_collected <= 1024 / 100)
          << "collect report gap " << dt << " us";
      EXPECT_GE(c.samples_collected, a.samples_collected);
    } else if (c.phase == proto::CalPhase::fitting) {
      saw_fitting = true;
      EXPECT_TRUE(dt <= 250000 + kFitStepUs || c.generation - a.generation <= s.generations / 100)
          << "fit report gap " << dt << " us, " << c.generation - a.generation << " generations";
      EXPECT_GE(c.generation, a.generation);
      EXPECT_GT(c.mutation_step, 0.0f);
    }
  }
  EXPECT_TRUE(saw_collecting && saw_fitting);
  // The last progress says done with every generation.
  const proto::CalProgress last = frames.back()->as<proto::CalProgress>();
  EXPECT_EQ(last.phase, proto::CalPhase::done);
  EXPECT_EQ(last.generation, s.generations);
  EXPECT_EQ(last.samples_collected, 1024);
}

TEST(FirmwareCalibration, GaSlicesAreBoundedAndPingIsAnsweredWhileItRuns) {
  Bench b = manoeuvre_bench();
  b.hello();
  const proto::CalStart s = settings(512, 2000);
  expect_ack(b.request(s));
  while (b.app->job().collecting()) {
    b.clock.t_us += kCollectStepUs;
    b.poll();
  }
  ASSERT_TRUE(b.app->job().fitting());
  // Each poll does one bounded slice: the GA needs many polls, and poll() says "busy".
  int polls = 0;
  uint32_t last_gen = 0;
  bool pinged = false;
  while (b.app->job().fitting()) {
    b.clock.t_us += kFitStepUs;
    const bool busy = b.app->poll();
    EXPECT_EQ(busy, b.app->job().fitting());  // "call me again at once" while the GA runs
    b.drain();
    ++polls;
    const uint32_t gen = b.app->job().progress(b.clock.t_us).generation;
    EXPECT_LE(gen - last_gen, ahrs::app::kSliceResiduals / (32 * 64));  // at most 8 per slice
    last_gen = gen;
    if (!pinged && gen > 500) {
      pinged = true;
      const auto p = b.request(proto::Ping{}, 0, 1);  // answered within one poll
      ASSERT_TRUE(p);
      EXPECT_TRUE(p->is<proto::PingReply>());
      EXPECT_TRUE(b.app->job().fitting());  // while the GA is still running
      const auto st = b.request(proto::CalStatus{}, 0, 1);
      ASSERT_TRUE(st);
      EXPECT_EQ(st->as<proto::CalProgress>().phase, proto::CalPhase::fitting);
      last_gen = b.app->job().progress(b.clock.t_us).generation;  // the requests polled too
    }
  }
  EXPECT_TRUE(pinged);
  EXPECT_GE(polls, 2000 / 8);
  EXPECT_FALSE(b.app->poll());  // nothing pending: the main loop may sleep
}

TEST(FirmwareCalibration, DownloadedDatasetIsExactlyWhatTheGaUsed) {
  Bench b = manoeuvre_bench();
  b.hello();
  const proto::CalStart s = settings(1000, 100, 5);
  const RunOutcome r = run(b, s);
  ASSERT_TRUE(r.ended);
  const Download d = download(b);
  EXPECT_EQ(d.info.dataset_id, r.dataset_id);
  EXPECT_EQ(d.info.count, 1000);
  EXPECT_EQ(d.info.capacity, 4096);
  EXPECT_FLOAT_EQ(d.info.mag_scale, 0.1f);
  EXPECT_FLOAT_EQ(d.info.acc_scale, 1.0f / 4096.0f);
  EXPECT_EQ(d.info.settings.generations, 100u);
  EXPECT_EQ(d.info.settings.seed, 5u);
  ASSERT_EQ(d.samples.size(), 1000u);
  EXPECT_EQ(d.crc, d.info.crc);
  EXPECT_EQ(d.crc, r.result.dataset_crc);
  const ahrs::core::Dataset& used = b.app->job().dataset();
  for (size_t i = 0; i < d.samples.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(d.samples[i].mag[k], used.samples[i].mag[k]) << i;
      ASSERT_EQ(d.samples[i].acc[k], used.samples[i].acc[k]) << i;
    }
  // And those are the sensor's readings, one per 100 Hz tick from the start of the run.
  uint32_t matches = 0;
  for (uint64_t k = 0; k < 4096 && matches == 0; ++k) {
    const ahrs::app::SensorReading rd = manoeuvre_reading(k * 10000, Distortion{});
    if (rd.mag[0] == d.samples[0].mag[0] && rd.mag[1] == d.samples[0].mag[1] && rd.mag[2] == d.samples[0].mag[2]) {
      matches = 1;
      for (size_t i = 1; i < d.samples.size(); ++i) {
        const ahrs::app::SensorReading ri = manoeuvre_reading((k + i) * 10000, Distortion{});
        for (int a = 0; a < 3; ++a) ASSERT_EQ(ri.mag[a], d.samples[i].mag[a]) << i;
      }
    }
  }
  EXPECT_EQ(matches, 1u);
}

TEST(FirmwareCalibration, HostReplayOfTheDownloadIsBitIdentical) {
  Bench b = manoeuvre_bench();
  b.hello();
  const RunOutcome r = run(b, settings(2048, 250, 0x0123456789abcdefull));
  ASSERT_TRUE(r.ended);
  ASSERT_EQ(r.result.status, ErrorCode::ok);
  const Download d = download(b);
  ASSERT_EQ(d.samples.size(), 2048u);
  // The host's copy, rebuilt only from what came over the link.
  static ahrs::core::Dataset data;  // 48 KB: not on the stack
  data.count = static_cast<uint32_t>(d.samples.size());
  data.mag_scale = d.info.mag_scale;
  data.acc_scale = d.info.acc_scale;
  for (size_t i = 0; i < d.samples.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      data.samples[i].mag[k] = d.samples[i].mag[k];
      data.samples[i].acc[k] = d.samples[i].acc[k];
    }
  ahrs::core::Normalisation norm;
  ASSERT_EQ(ahrs::core::normalise_sphere_fit(data, norm), ahrs::core::Status::ok);
  static ahrs::core::GaRun ga;
  ASSERT_EQ(ga.start(data, norm, ga_from(d.info.settings)), ahrs::core::Status::ok);
  while (!ga.step(97)) {
  }
  ahrs::core::GaResult host;
  ASSERT_EQ(ga.finish(host), ahrs::core::Status::ok);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(bits(host.genes.s[i]), bits(r.result.genes[i])) << "gene " << i;
  for (int i = 0; i < 3; ++i) EXPECT_EQ(bits(host.norm.centre[i]), bits(r.result.centre[i]));
  EXPECT_EQ(bits(host.norm.scale), bits(r.result.scale));
  EXPECT_EQ(bits(host.fitness.sse), bits(r.result.sse));
  EXPECT_EQ(bits(host.fitness.rms), bits(r.result.rms));
  EXPECT_EQ(bits(host.fitness.mean_abs), bits(r.result.mean_abs));
  EXPECT_EQ(host.generations, r.result.generations);
}

TEST(FirmwareCalibration, ChangedResultIsSeenByTheReplayAndBadOnesAreNotApplied) {
  // The emulator's wrong-result fault: one gene changed after the run.
  Bench b = manoeuvre_bench();
  b.hello();
  struct Ctx {
    float delta;
    int gene;
  } ctx{0.01f, ahrs::core::kK10};
  b.app->set_result_hook([](void* c, ahrs::core::GaResult& res) {
    const Ctx& x = *static_cast<Ctx*>(c);
    res.genes.s[x.gene] += x.delta;
  }, &ctx);
  const RunOutcome changed = run(b, settings(512, 100, 3));
  ASSERT_TRUE(changed.ended);
  Bench clean = manoeuvre_bench();
  clean.hello();
  const RunOutcome honest = run(clean, settings(512, 100, 3));
  ASSERT_TRUE(honest.ended);
  EXPECT_EQ(changed.result.dataset_crc, honest.result.dataset_crc);
  for (int i = 0; i < 9; ++i) {
    if (i == ahrs::core::kK10) {
      EXPECT_NE(bits(changed.result.genes[i]), bits(honest.result.genes[i]));
    } else {
      EXPECT_EQ(bits(changed.result.genes[i]), bits(honest.result.genes[i]));
    }
  }
  // A result the quality gate refuses (here: a mirrored axis) is reported but never applied.
  ctx = {1.5f, ahrs::core::kK00};
  b.events.clear();
  // Whatever is active now stays active.
  const auto prev = b.request(proto::CalGet{})->as<proto::CalStateReply>();
  const RunOutcome bad = run(b, settings(512, 100, 4));
  ASSERT_TRUE(bad.ended);
  EXPECT_EQ(bad.result.status, ErrorCode::mirror_solution);
  EXPECT_NE(bad.result.quality_reasons & proto::quality_bit(ErrorCode::mirror_solution), 0u);
  const auto now = b.request(proto::CalGet{})->as<proto::CalStateReply>();
  EXPECT_EQ(now.params.dataset_id, prev.params.dataset_id);
  EXPECT_EQ(bits(now.params.genes[0]), bits(prev.params.genes[0]));
}

TEST(FirmwareCalibration, AccelerometerTermAndCoverageChosenModelReplayBitForBit) {
  Bench b = manoeuvre_bench();
  b.hello();
  proto::CalStart s = settings(2048, 250, 77);
  s.use_accelerometer = true;
  s.accel_weight = 4.0f;
  s.gene_mask = 0;  // chosen by coverage: the scripted manoeuvre covers the whole sphere
  const RunOutcome r = run(b, s);
  ASSERT_TRUE(r.ended);
  ASSERT_EQ(r.result.status, ErrorCode::ok) << proto::error_code_text(r.result.status);
  EXPECT_EQ(r.result.gene_mask, proto::kAllGenes);
  EXPECT_NEAR(r.result.dip_deg, 70.0, 1.0);  // the script's gravity is 70° from the field
  EXPECT_LT(r.result.dip_spread_deg, 1.0f);
  const Download d = download(b);
  static ahrs::core::Dataset data;
  data.count = static_cast<uint32_t>(d.samples.size());
  data.mag_scale = d.info.mag_scale;
  data.acc_scale = d.info.acc_scale;
  for (size_t i = 0; i < d.samples.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      data.samples[i].mag[k] = d.samples[i].mag[k];
      data.samples[i].acc[k] = d.samples[i].acc[k];
    }
  ahrs::core::Normalisation norm;
  ASSERT_EQ(ahrs::core::normalise_sphere_fit(data, norm), ahrs::core::Status::ok);
  ahrs::core::GaSettings g = ga_from(d.info.settings);
  g.dip_weight = 4.0f;
  g.noise_weighted = true;  // the GA alone (method 0) minimises the term's weighted form
  g.gene_mask = r.result.gene_mask;
  static ahrs::core::GaRun ga;
  ASSERT_EQ(ga.start(data, norm, g), ahrs::core::Status::ok);
  while (!ga.step(97)) {
  }
  ahrs::core::GaResult host;
  ASSERT_EQ(ga.finish(host), ahrs::core::Status::ok);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(bits(host.genes.s[i]), bits(r.result.genes[i])) << "gene " << i;
  EXPECT_EQ(bits(host.fitness.sse), bits(r.result.sse));
  // Without the term the fit differs: the board really used it.
  g.dip_weight = 0.0f;
  ASSERT_EQ(ga.start(data, norm, g), ahrs::core::Status::ok);
  while (!ga.step(97)) {
  }
  ASSERT_EQ(ga.finish(host), ahrs::core::Status::ok);
  EXPECT_NE(bits(host.genes.s[0]), bits(r.result.genes[0]));
  // Nor with the plain form of the term: the board used the weighted one.
  g.dip_weight = 4.0f;
  g.noise_weighted = false;
  ASSERT_EQ(ga.start(data, norm, g), ahrs::core::Status::ok);
  while (!ga.step(97)) {
  }
  ASSERT_EQ(ga.finish(host), ahrs::core::Status::ok);
  EXPECT_NE(bits(host.genes.s[0]), bits(r.result.genes[0]));
}

TEST(FirmwareCalibration, ReducedGeneMaskIsFittedReportedAndStored) {
  Bench b = manoeuvre_bench();
  b.hello();
  proto::CalStart s = settings(2048, 250, 5);
  s.gene_mask = ahrs::core::kYawGenes;
  const RunOutcome r = run(b, s);
  ASSERT_TRUE(r.ended);
  ASSERT_EQ(r.result.status, ErrorCode::ok) << proto::error_code_text(r.result.status);
  EXPECT_EQ(r.result.gene_mask, ahrs::core::kYawGenes);
  for (int i = 0; i < 9; ++i)
    if ((ahrs::core::kYawGenes & (1u << i)) == 0) {
      EXPECT_EQ(r.result.genes[i], 0.0f) << i;
    }
  const auto st = b.request(proto::CalGet{})->as<proto::CalStateReply>();
  EXPECT_EQ(st.params.gene_mask, ahrs::core::kYawGenes);
  const auto stored = b.request(proto::CalStore{});
  ASSERT_TRUE(stored && stored->is<proto::CalStored>());
  const auto after = b.request(proto::CalGet{})->as<proto::CalStateReply>();
  EXPECT_EQ(after.state, proto::CalState::stored);
  EXPECT_EQ(after.params.gene_mask, ahrs::core::kYawGenes);
}

TEST(FirmwareCalibration, MinAngleKeepsOnlySamplesThatFarFromTheKeptOnes) {
  // The script's spiral puts neighbours about 3° apart; with 12° only a few hundred directions
  // fit on the sphere, so collection ends at the coverage target, not at the size.
  Bench b = manoeuvre_bench();
  b.hello();
  proto::CalStart s = settings(4096, 50, 3);
  s.min_angle_deg = 12.0f;
  s.coverage_target = 1.0f;
  const RunOutcome r = run(b, s);
  ASSERT_TRUE(r.ended);
  const ahrs::core::Dataset& d = b.app->job().dataset();
  EXPECT_LT(d.count, 600u);
  EXPECT_GT(d.count, 60u);
  EXPECT_GT(b.app->job().rejected_samples(), 1000u);
  EXPECT_FLOAT_EQ(r.result.coverage, 1.0f);
  // Around the true centre (0: no distortion) the directions kept after the first refreshes of
  // the centre are at least about 12° apart: the running centre, fitted to the cap seen so far,
  // is up to a few per cent of the radius off the true one early on (measured: 10.4° closest).
  const uint32_t first_checked = 2 * 41;  // kept before the centre settled: not compared
  double min_deg = 180;
  for (uint32_t i = first_checked; i < d.count; ++i)
    for (uint32_t j = 0; j < i; ++j) {
      const int16_t* a = d.samples[i].mag;
      const int16_t* c = d.samples[j].mag;
      const double dot = double(a[0]) * c[0] + double(a[1]) * c[1] + double(a[2]) * c[2];
      const double la = std::sqrt(double(a[0]) * a[0] + double(a[1]) * a[1] + double(a[2]) * a[2]);
      const double lc = std::sqrt(double(c[0]) * c[0] + double(c[1]) * c[1] + double(c[2]) * c[2]);
      min_deg = std::fmin(min_deg, std::acos(std::fmin(1.0, dot / (la * lc))) * 180 / kPi);
    }
  std::printf("min_angle 12: %u samples kept, closest pair %.2f deg\n", d.count, min_deg);
  EXPECT_GT(min_deg, 10.0);
}
