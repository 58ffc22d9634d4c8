#include "replay.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "ahrs/app/run_settings.hpp"
#include "ahrs/fastga/download.hpp"
#include "ahrs/fastga/fastga.hpp"
#include "ahrs/physics/config.hpp"

namespace onboard {

namespace core = ahrs::core;

ahrs::link::LinkOptions qemu_link_options(const std::string& pty) {
  ahrs::link::LinkOptions o;
  o.path = pty;
  o.reply_timeout = std::chrono::milliseconds(500);
  o.min_reply_timeout = std::chrono::milliseconds(100);
  o.retries = 10;
  return o;
}

std::string preset_list() {
  std::string out;
  for (const char* n : kPresetNames) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

proto::CalStart cal_start_preset(const std::string& name, uint32_t generations) {
  proto::CalStart m;  // the defaults are the paper's Table 1
  m.preset = proto::Preset::paper;
  if (name == "paper") {
  } else if (name == "paper+accel") {  // method 0 with the term: its noise-weighted form
    m.use_accelerometer = true;
    m.accel_weight = 64.0f;
  } else if (name == "fast") {
    m.preset = proto::Preset::custom;
    m.generations = 1500;
  } else if (name == "small") {
    m.preset = proto::Preset::custom;
    m.population = 16;
    m.subset = 32;
  } else if (name == "refined" || name == "refined+accel" || name == "refined+vert") {
    m.preset = proto::Preset::custom;
    m.generations = core::kOnboardGenerations;
    m.method = proto::CalMethod::on_device_ga_lm;
    m.refine_iterations = core::kOnboardRefineIterations;
    if (name == "refined+accel") {
      m.use_accelerometer = true;
      m.accel_weight = 64.0f;
    }
    if (name == "refined+vert") m.gene_mask = core::kYawGenes;
  } else {
    throw ahrs::Error(ahrs::Fault::usage, "unknown preset '" + name + "' (" + preset_list() + ")");
  }
  if (generations > 0) {
    m.generations = generations;
    if (generations != 7500) m.preset = proto::Preset::custom;
  }
  m.seed = 42;
  return m;
}

std::optional<float> preset_sin_inclination(const std::string& name) {
  if (name != "refined+vert") return std::nullopt;
  constexpr float kDegToRad = 0.0174532925f;
  return std::sin(ahrs::physics::EarthField{}.inclination_deg * kDegToRad);
}

// The board's own mapping (firmware/app run_settings.hpp), so the replay runs what the board ran.
core::GaSettings ga_settings(const proto::CalStart& m) { return ahrs::app::ga_settings_of(m); }

proto::CalResult calibrate(Client& link, const proto::CalStart& start,
                           std::optional<float> sin_inclination, double timeout_s) {
  proto::CalStartVertical vertical;
  vertical.start = start;
  if (sin_inclination) vertical.sin_inclination = *sin_inclination;
  const uint32_t id = sin_inclination ? link.command(vertical) : link.command(start);
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    const double left =
        timeout_s - std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (left <= 0)
      throw ahrs::Error(ahrs::Fault::link,
                        "no cal_result for run " + std::to_string(id) + " in time");
    proto::CalResult r;
    if (link.wait_event(r, std::min(left, 1.0))) {
      if (r.dataset_id == id) return r;
      continue;
    }
    link.take_events();  // progress and other events are not needed here
    // The result event is lost if the host did not read in time (the board drops events when
    // the link backs up): once the run has ended, ask for the result.
    const auto p = link.get<proto::CalStatus, proto::CalProgress>(proto::CalStatus{});
    if (p.dataset_id == id && (p.phase == proto::CalPhase::done ||
                               p.phase == proto::CalPhase::failed ||
                               p.phase == proto::CalPhase::cancelled)) {
      r = link.get<proto::CalResultGet, proto::CalResult>(proto::CalResultGet{});
      if (r.dataset_id == id) return r;
    }
  }
}

Download download(Client& link) {
  Download d;
  d.info = link.get<proto::DatasetInfoGet, proto::DatasetInfo>(proto::DatasetInfoGet{});
  ahrs::fastga::DatasetDownload dl;
  auto check = [&](ahrs::fastga::DownloadError e) {
    if (e != ahrs::fastga::DownloadError::none) throw ahrs::Error(ahrs::Fault::link, dl.text());
  };
  check(dl.begin(d.info));
  while (!dl.complete()) {
    const proto::DatasetRead rq = dl.next();
    check(dl.accept(rq, link.get<proto::DatasetRead, proto::DatasetChunk>(rq)));
  }
  check(dl.finish());
  d.crc = dl.crc();
  d.data = dl.take();
  return d;
}

Replay replay(const Download& d, std::optional<float> sin_inclination) {
  return ahrs::fastga::replay_run(*d.data, d.info.settings, sin_inclination);
}

namespace {

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

std::string compare(const proto::CalResult& board, const Replay& host) {
  std::ostringstream out;
  out.precision(9);
  if (host.status != core::Status::ok) {
    out << "host replay failed: " << core::status_text(host.status);
    return out.str();
  }
  auto check = [&](const char* what, float b, float h) {
    if (out.tellp() == 0 && !same_bits(b, h)) out << what << ": board " << b << ", host " << h;
  };
  for (int i = 0; i < 9; ++i) check(("gene " + std::to_string(i)).c_str(), board.genes[i],
                                    host.result.genes.s[i]);
  // The result's normalisation: the vertical fit rescales it (core::vertical_result).
  for (int i = 0; i < 3; ++i) check(("centre " + std::to_string(i)).c_str(), board.centre[i],
                                    host.result.norm.centre[i]);
  check("scale", board.scale, host.result.norm.scale);
  check("sse", board.sse, host.result.fitness.sse);
  check("rms", board.rms, host.result.fitness.rms);
  check("mean_abs", board.mean_abs, host.result.fitness.mean_abs);
  for (int i = 0; i < 9; ++i) check(("GA gene " + std::to_string(i)).c_str(), board.ga_genes[i],
                                    host.refine.start_genes.s[i]);
  const bool refined = board.method == proto::CalMethod::on_device_ga_lm;
  check("objective", board.objective, refined ? host.refine.objective : 0.0f);
  check("ga_objective", board.ga_objective, refined ? host.refine.start_objective : 0.0f);
  if (out.tellp() == 0 && board.refine_trials != host.refine.iterations)
    out << "refinement trials: board " << board.refine_trials << ", host " << host.refine.iterations;
  if (out.tellp() == 0 && board.gene_mask != host.gene_mask)
    out << "gene mask: board 0x" << std::hex << board.gene_mask << ", host 0x" << host.gene_mask
        << std::dec;
  if (out.tellp() == 0 && board.generations != host.result.generations)
    out << "generations: board " << board.generations << ", host " << host.result.generations;
  if (out.tellp() == 0 && board.seed != host.result.seed)
    out << "seed: board " << board.seed << ", host " << host.result.seed;
  return out.str();
}

}  // namespace onboard
