// ahrsd's parts without processes: the host replay of a board run (verify), the run records and
// the protocol-to-JSON conversion.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>

#include "ahrs/app/quality.hpp"
#include "ahrs/core/ga.hpp"
#include "ahrs/core/quality.hpp"
#include "ahrs/protocol/crc32c.hpp"
#include "ahrs/sim/mag_sim.hpp"
#include "gates.hpp"
#include "json_msg.hpp"
#include "records.hpp"
#include "counts_dataset.hpp"
#include "replay.hpp"

namespace {

namespace fs = std::filesystem;
namespace core = ahrs::core;
namespace proto = ahrs::protocol;
using namespace ahrs::ahrsd;
using daemon_test::counts_dataset;

// A run as the board does it (calibration core, sliced GA), reported as its cal_result.
proto::CalResult board_run(const core::Dataset& d, const proto::CalStart& start) {
  core::Normalisation norm{};
  EXPECT_EQ(board_normalisation(d, start, norm), core::Status::ok);
  auto ga = std::make_unique<core::GaRun>();
  EXPECT_EQ(ga->start(d, norm, ga_settings_of(start)), core::Status::ok);
  while (!ga->step(8)) {
  }
  core::GaResult res{};
  EXPECT_EQ(ga->finish(res), core::Status::ok);
  proto::CalResult r;
  for (int i = 0; i < 9; ++i) r.genes[i] = r.ga_genes[i] = res.genes.s[i];  // the GA alone
  for (int i = 0; i < 3; ++i) r.centre[i] = res.norm.centre[i];
  r.scale = res.norm.scale;
  r.sse = res.fitness.sse;
  r.rms = res.fitness.rms;
  r.mean_abs = res.fitness.mean_abs;
  r.generations = res.generations;
  r.seed = res.seed;
  r.dataset_count = static_cast<uint16_t>(d.count);
  return r;
}

proto::CalStart small_start(uint16_t samples, uint64_t seed) {
  core::GaSettings g = core::preset_paper();
  g.generations = 200;
  g.seed = seed;
  proto::CalStart s;
  s.dataset_size = samples;
  return cal_start_of(g, s);
}

TEST(Replay, SettingsSurviveTheTripThroughCalStart) {
  core::GaSettings g = core::preset_paper();
  g.seed = 0x123456789abcull;
  g.selection = core::Selection::tournament;
  g.tournament_size = 3;
  const core::GaSettings back = ga_settings_of(cal_start_of(g, proto::CalStart{}));
  EXPECT_EQ(back.population, g.population);
  EXPECT_EQ(back.subset, g.subset);
  EXPECT_EQ(back.generations, g.generations);
  EXPECT_EQ(back.elite, g.elite);
  EXPECT_EQ(std::bit_cast<uint32_t>(back.mutation_probability), std::bit_cast<uint32_t>(g.mutation_probability));
  EXPECT_EQ(std::bit_cast<uint32_t>(back.tolerance), std::bit_cast<uint32_t>(g.tolerance));
  EXPECT_EQ(back.selection, core::Selection::tournament);
  EXPECT_EQ(back.tournament_size, 3u);
  EXPECT_EQ(back.seed, g.seed);
  EXPECT_EQ(back.archive_interval, g.archive_interval);
}

TEST(Replay, ABoardRunReplaysBitIdenticalAndOneChangedBitIsFound) {
  const auto d = counts_dataset(800, 3);
  const proto::CalStart start = small_start(800, 17);
  proto::CalResult r = board_run(*d, start);
  proto::DatasetInfo info;
  info.count = static_cast<uint16_t>(d->count);
  info.mag_scale = d->mag_scale;
  info.settings = start;
  const Verification ok = verify_run(*d, info, r);
  EXPECT_TRUE(ok.identical) << ok.report.dump(2);
  EXPECT_TRUE(ok.report["differences"].empty());
  // lm on the same data is the optimum: the GA's fitness is at or above it.
  EXPECT_GE(ok.report["reference"]["sse_excess_percent"].get<double>(), -1e-3);

  proto::CalResult off = r;
  off.genes[3] = std::nextafter(off.genes[3], 1.0f);  // one ulp on k00
  const Verification bad = verify_run(*d, info, off);
  EXPECT_FALSE(bad.identical);
  EXPECT_EQ(bad.report["differences"], ojson::array({"k00"}));

  proto::CalResult other_seed = r;
  other_seed.seed = r.seed + 1;
  EXPECT_FALSE(verify_run(*d, info, other_seed).identical);

  // A field strength instead of the sphere fit changes the normalisation the replay uses.
  proto::DatasetInfo with_field = info;
  with_field.settings.field_ut = 45.0f;
  const Verification f = verify_run(*d, with_field, r);
  EXPECT_FALSE(f.identical);
  EXPECT_EQ(f.report["normalisation"][3]["identical"], false);  // the scale
}

// (That the board applies these floats as they are is host_upload_test.cpp's.)
TEST(Replay, HostFitsFindThePapersHardIron) {
  const auto d = counts_dataset(1000, 8);
  for (const char* method : {"ga", "lm", "rls"}) {
    core::GaSettings g = core::preset_paper();
    g.generations = 300;
    const HostFit f = host_fit(*d, method, g);
    ASSERT_TRUE(f.why().empty()) << method << ": " << f.why();
    // The paper's distortion (isotropic K = 0.2·I, which the sphere fit's scale takes up, and
    // 0.5 of the field as hard iron: 1500 counts): the corrected samples are on the unit
    // sphere up to the noise (0.024 / 1.2 = 0.02), and the zero of the correction is the hard
    // iron: centre + scale·(I - K)⁻¹·ΔX, with I - K close to I here.
    EXPECT_LT(f.fitness.rms, 0.025) << method;
    const int diagonal[3] = {core::kK00, core::kK11, core::kK22};
    for (int i = 0; i < 3; ++i) {
      const double zero =
          f.norm.centre[i] + f.norm.scale * f.genes.s[i] / (1.0 - f.genes.s[diagonal[i]]);
      EXPECT_NEAR(zero, 1500.0, 20.0) << method << " axis " << i;
    }
  }
  EXPECT_FALSE(host_fit(*d, "lm", core::preset_paper()).why().size() > 0);
  auto flat = make_dataset();
  flat->count = 50;  // every sample identical: no sphere to fit
  EXPECT_FALSE(host_fit(*flat, "lm", core::preset_paper()).why().empty());
}

TEST(Records, RunsAreFoldersPerBoardWithAnIndex) {
  const fs::path dir = fs::temp_directory_path() / ("ahrsd-records-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  {
    Records rec(dir.string());
    const RunRecord a = rec.begin_run("EMU/1 x", "on_device");
    EXPECT_EQ(fs::path(a.dir).parent_path().filename(), "EMU_1_x");
    EXPECT_TRUE(fs::is_directory(a.dir));
    rec.write_json(a, "result.json", {{"status", "ok"}, {"value", 0.25}});
    std::ifstream in(a.dir + "/result.json");
    EXPECT_EQ(ojson::parse(in)["value"], 0.25);
    RunUpdate u;
    u.dataset_id = 7;
    u.boot_id = 0xdeadbeef;
    u.status = "ok";
    u.finished = true;
    rec.update(a, u);
    const auto found = rec.find("EMU/1 x", 0xdeadbeef, 7, "on_device");
    ASSERT_TRUE(found.has_value());
    EXPECT_EQ(found->run_id, a.run_id);
    EXPECT_EQ(found->dir, a.dir);
    EXPECT_FALSE(rec.find("EMU/1 x", 0xdeadbeef, 8, "on_device").has_value());
    EXPECT_FALSE(rec.find("EMU/1 x", 1, 7, "on_device").has_value());
    EXPECT_FALSE(rec.find("EMU/1 x", 0xdeadbeef, 7, "host").has_value());
    const RunRecord b = rec.begin_run("EMU2", "host");
    EXPECT_NE(b.number, a.number);
    EXPECT_EQ(rec.find_number("EMU2", b.number)->run_id, b.run_id);
    EXPECT_FALSE(rec.find_number("EMU/1 x", b.number).has_value());
    const ojson all = rec.list("", 10);
    ASSERT_EQ(all.size(), 2u);
    EXPECT_EQ(all[0]["run_id"], b.run_id);  // newest first
    EXPECT_EQ(all[1]["status"], "ok");
    EXPECT_EQ(all[1]["dataset_id"], 7);
    EXPECT_EQ(rec.list("EMU2", 10).size(), 1u);
    for (const auto& e : fs::recursive_directory_iterator(dir))
      EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  }
  {
    Records again(dir.string());  // the index survives a restart
    EXPECT_EQ(again.list("", 10).size(), 2u);
  }
  fs::remove_all(dir);
}

// ahrsd killed between a run's two final writes (the soak's kill -9 found it): the next start
// leaves the index and run.json agreeing. A run whose run.json has its final status keeps it;
// one still "running" in both ends interrupted in both.
TEST(Records, ARestartCompletesTheIndexFromAFinishedRunJson) {
  const fs::path dir = fs::temp_directory_path() / ("ahrsd-restart-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  std::string ended_id, open_id;
  {
    Records rec(dir.string());
    const RunRecord ended = rec.begin_run("EMU1", "on_device");
    const RunRecord open = rec.begin_run("EMU1", "on_device");
    ended_id = ended.run_id;
    open_id = open.run_id;
    // RunLog::finish wrote run.json, and ahrsd stopped before the index update.
    rec.write_json(ended, "run.json",
                   {{"run_id", ended.run_id}, {"status", "coverage"}, {"reason", "too little"}});
    rec.write_json(open, "run.json", {{"run_id", open.run_id}, {"status", "running"}});
  }
  Records again(dir.string());
  EXPECT_EQ(again.close_unfinished("ahrsd stopped"), 2);
  const auto status_of = [&](const std::string& id) {
    for (const auto& r : again.list("", 10))
      if (r["run_id"] == id) return std::make_pair(r["status"].get<std::string>(), r["reason"]);
    return std::make_pair(std::string("missing"), ojson());
  };
  const auto json_of = [&](const std::string& id) {
    std::ifstream in((dir / "boards" / "EMU1" / id / "run.json").string());
    return ojson::parse(in);
  };
  EXPECT_EQ(status_of(ended_id).first, "coverage");
  EXPECT_EQ(status_of(ended_id).second, "too little");
  EXPECT_EQ(json_of(ended_id)["status"], "coverage");  // the run's own record, kept
  EXPECT_EQ(status_of(open_id).first, "interrupted");
  EXPECT_EQ(json_of(open_id)["status"], "interrupted");
  EXPECT_EQ(again.close_unfinished("again"), 0);
  fs::remove_all(dir);
}

TEST(Records, DatasetCsvIsCountsMagcalReads) {
  auto d = make_dataset();
  d->count = 2;
  d->samples[0] = {{-6720, 1985, -1012}, {102, -1180, 3905}};
  d->samples[1] = {{1, 2, 3}, {0, 0, 8192}};
  d->mag_scale = 0.015f;
  d->acc_scale = 0.000244140625f;
  // The preamble says what a count is (magcal fit reads the units from it).
  EXPECT_EQ(dataset_csv(*d),
            "# ahrsbench dataset: the board's samples in counts\n"
            "# mag: counts of 0.0149999997 uT\n# acc: counts of 0.000244140625 g\n"
            "mx,my,mz,ax,ay,az\n-6720,1985,-1012,102,-1180,3905\n1,2,3,0,0,8192\n");
  d->acc_scale = 0.0f;  // a board without an accelerometer
  EXPECT_NE(dataset_csv(*d).find("# acc: none\nmx,my,mz,ax,ay,az\n"), std::string::npos);
}

TEST(JsonMsg, EveryFieldUnderItsWireNameEnumsByName) {
  proto::Info info;
  std::snprintf(info.serial, sizeof info.serial, "%s", "EMU-9");
  info.mag_scale = 0.015f;
  info.cal_state = proto::CalState::stored;
  info.slots[1].state = proto::SlotState::valid;
  info.slots[1].sequence = 4;
  const ojson j = to_json(info);
  EXPECT_EQ(j["serial"], "EMU-9");
  EXPECT_EQ(j["cal_state"], "stored");
  EXPECT_EQ(j["slots"][1]["state"], "valid");
  EXPECT_EQ(j["slots"][1]["sequence"], 4);
  EXPECT_EQ(j["mag_scale"].get<double>(), static_cast<double>(0.015f));  // exact
  proto::CalResult r;
  r.status = proto::ErrorCode::mirror_solution;
  r.quality_reasons = proto::quality_bit(proto::ErrorCode::mirror_solution) |
                      proto::quality_bit(proto::ErrorCode::coverage);
  EXPECT_EQ(to_json(r)["status"], "mirror_solution");
  EXPECT_EQ(quality_reason_names(r.quality_reasons), ojson::array({"coverage", "mirror_solution"}));
  proto::DatasetChunk c;
  c.count = 1;
  c.samples[0].mag[2] = -5;
  EXPECT_EQ(to_json(c)["samples"].size(), 1u);
  EXPECT_EQ(to_json(c)["samples"][0]["mag"][2], -5);
}

}  // namespace

// The stream command writes its sample events without a JSON tree: the bytes must be those the
// tree would dump, at the extremes of every field and for string and number request ids.
TEST(JsonMsg, SampleEventLineIsTheJsonTreesDump) {
  proto::RawSample s;
  s.device_time_us = UINT64_MAX;
  s.sequence = UINT32_MAX;
  s.mag[0] = INT16_MIN, s.mag[1] = 0, s.mag[2] = INT16_MAX;
  s.acc[0] = -1, s.acc[1] = 12, s.acc[2] = -345;
  s.gyro[0] = 7, s.gyro[1] = INT16_MIN, s.gyro[2] = 9;
  s.temperature_centi = -2730;
  for (const ojson& id : {ojson(3), ojson("r-\"7\"\n"), ojson(nullptr), ojson(-1.5)}) {
    const ojson tree{{"id", id},          {"event", "sample"}, {"t_us", s.device_time_us},
                     {"seq", s.sequence}, {"mag", s.mag},      {"acc", s.acc},
                     {"gyro", s.gyro},    {"temp_centi", s.temperature_centi}};
    EXPECT_EQ(raw_sample_event_line(id.dump(), s), tree.dump()) << id.dump();
  }
  s = proto::RawSample{};
  const ojson zero{{"id", 1},        {"event", "sample"}, {"t_us", 0},   {"seq", 0}, {"mag", s.mag},
                   {"acc", s.acc}, {"gyro", s.gyro},    {"temp_centi", 0}};
  EXPECT_EQ(raw_sample_event_line("1", s), zero.dump());
}

// ahrsd's refusal of a gate is the core's sentence for it (one wording on the board's side, in
// magcal and in ahrsd), followed by what the host adds: the limits, the likely cause, what to do.
TEST(GateSentence, EveryQualityGateStartsWithTheCoresSentence) {
  for (uint8_t g = 0; g < core::kGateCount; ++g) {
    const auto gate = static_cast<core::Gate>(g);
    const std::string s = gate_sentence(ahrs::app::gate_code(gate));
    EXPECT_TRUE(s.starts_with(core::gate_text(gate))) << s;
  }
  EXPECT_NE(gate_sentence(proto::ErrorCode::residual).find("times the noise"), std::string::npos);
  EXPECT_EQ(gate_sentence(proto::ErrorCode::cancelled), "the run was cancelled");
}
