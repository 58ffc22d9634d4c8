// calibrate (on the device or on the host) and verify.
#include <signal.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "ahrs/core/ga.hpp"
#include "ahrs/core/model.hpp"
#include "ahrs/core/refine.hpp"
#include "commands.hpp"
#include "location.hpp"
#include "progress.hpp"

namespace ahrs::ahrsctl {
namespace {

struct CalibrateOptions {
  bool on_device = false, on_host = false, detach = false;
  std::string method = "ga";
  bool method_given = false;
  std::optional<std::string> preset;
  std::optional<uint32_t> refine;
  std::optional<uint64_t> seed;
  std::optional<uint32_t> generations, samples, divider, population, subset, elite, timeout_s;
  std::optional<double> field_ut;
  // For a vehicle that cannot tumble: the accelerometer term, the fitted genes, sample
  // acceptance, coverage target.
  std::optional<double> accel_weight, min_angle_deg, coverage_target;
  std::optional<std::string> gene_mask;
  LocationOptions place;
};

// --genes: all, auto (chosen by coverage), yaw (the reduced yaw-only model) or a mask (0x1ff).
uint32_t gene_mask_of(const std::string& v) {
  if (v == "all") return core::kAllGenes;
  if (v == "auto") return 0;
  if (v == "yaw") return core::kYawGenes;
  try {
    size_t used = 0;
    const unsigned long m = std::stoul(v, &used, 0);
    if (used == v.size() && m <= core::kAllGenes) return static_cast<uint32_t>(m);
  } catch (const std::exception&) {
  }
  throw Error(Fault::usage,
              "calibrate: --genes '" + v + "' is not all, auto, yaw or a mask up to 0x1ff");
}

// The genes a gene_mask fits, by name ("all nine" for 0x1ff).
std::string genes_text(uint32_t mask) {
  if (mask == core::kAllGenes) return "all nine";
  std::string s;
  for (int i = 0; i < core::kGeneCount; ++i)
    if (mask & (1u << i)) s += (s.empty() ? "" : " ") + std::string(core::kGeneNames[i]);
  return s + " (the others 0: not calibrated)";
}

std::string vec_text(const ojson& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? " " : "") + num(v[i].get<double>());
  return s + "]";
}

void print_result(const ojson& r) {
  const ojson& res = r["result"];
  std::printf("calibration ok on %s (%s", r.value("board", "").c_str(),
              r.value("mode", "") == "host" ? ("host " + r.value("method", "")).c_str()
                                            : "on the device");
  std::printf(", run %s)\n", r.value("run_id", "").c_str());
  std::printf("  %-13s %s (normalised units)\n", "genes", vec_text(res["solution"]).c_str());
  const ojson& f = res["fitness"];
  std::printf("  %-13s rms %s, sse %s over %s samples\n", "fitness", num(f.value("rms", 0.0)).c_str(),
              num(f.value("sse", 0.0)).c_str(), std::to_string(res.value("samples", 0)).c_str());
  if (res.value("generations", 0) > 0)
    std::printf("  %-13s %d generations, seed %llu, %.2f s\n", "ga", res.value("generations", 0),
                res.value("seed", 0ull), res.value("elapsed_ms", 0.0) / 1000.0);
  if (res.contains("physical")) {
    // In physical terms, sensor axes: B = W·(D − hard iron), |B| the fitted field strength.
    const ojson& ph = res["physical"];
    char buf[160];
    std::snprintf(buf, sizeof buf, "[%.2f %.2f %.2f] uT", ph["hard_iron_ut"][0].get<double>(),
                  ph["hard_iron_ut"][1].get<double>(), ph["hard_iron_ut"][2].get<double>());
    std::printf("  %-13s %s (sensor axes)\n", "hard iron", buf);
    const ojson& w = ph["soft_iron"];
    for (int i = 0; i < 3; ++i)
      std::printf("  %-13s [%8.5f %8.5f %8.5f]\n", i == 0 ? "soft iron W" : "", w[i][0].get<double>(),
                  w[i][1].get<double>(), w[i][2].get<double>());
    std::printf("  %-13s %.2f uT\n", "field", ph.value("field_ut", 0.0));
    std::printf("  %-13s %.3f uT rms (%.2f %% of the field)\n", "residual",
                ph.value("residual_rms_ut", 0.0), ph.value("residual_rms_percent", 0.0));
  }
  if (res.contains("gene_mask"))
    std::printf("  %-13s %s\n", "genes fitted", genes_text(res.value("gene_mask", static_cast<unsigned>(core::kAllGenes))).c_str());
  if (res.contains("coverage"))
    std::printf("  %-13s %.0f %% of the sphere of field directions\n", "coverage",
                100.0 * res.value("coverage", 0.0));
  if (res.value("accelerometer_term", false)) std::printf("  %-13s used\n", "accelerometer");
  if (r.contains("read_back")) std::printf("  %-13s %s\n", "read back", r.value("read_back", "").c_str());
  std::printf("  %-13s %s\n", "record", r.value("record", "").c_str());
}

// Raised by SIGINT or SIGTERM while a calibration runs: the board's run is then cancelled.
volatile int g_interrupted = 0;
extern "C" void on_interrupt(int) { g_interrupted = 1; }

// Installs the handler without SA_RESTART, so the blocked read returns EINTR at once; restores
// the previous handlers at the end (a second Ctrl-C while cancelling then ends ahrsctl).
class InterruptGuard {
 public:
  InterruptGuard() {
    struct sigaction sa {};
    sa.sa_handler = on_interrupt;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;
    ::sigaction(SIGINT, &sa, &old_int_);
    ::sigaction(SIGTERM, &sa, &old_term_);
  }
  ~InterruptGuard() { restore(); }
  void restore() {
    if (restored_) return;
    restored_ = true;
    ::sigaction(SIGINT, &old_int_, nullptr);
    ::sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ {}, old_term_ {};
  bool restored_ = false;
};

ojson calibrate_params(const Globals& g, const CalibrateOptions& o) {
  if (o.on_device == o.on_host)
    throw Error(Fault::usage, "calibrate: give exactly one of --on-device and --host");
  if (o.on_device && o.method_given)
    throw Error(Fault::usage,
                "calibrate: --method is for --host (on the device the board always "
                "runs the GA)");
  location_declination(o.place);  // a bad --location fails before the board is busy
  ojson p = board_params(g);
  p["mode"] = o.on_host ? "host" : "device";
  if (o.on_host) p["method"] = o.method;
  if (o.preset) p["preset"] = *o.preset;
  if (o.refine) {
    if (o.on_host) throw Error(Fault::usage, "calibrate: --refine is for --on-device");
    p["refine_iterations"] = *o.refine;
  }
  if (o.seed) p["seed"] = *o.seed;
  if (o.generations) p["generations"] = *o.generations;
  if (o.samples) p["samples"] = *o.samples;
  if (o.divider) p["divider"] = *o.divider;
  if (o.population) p["population"] = *o.population;
  if (o.subset) p["subset"] = *o.subset;
  if (o.elite) p["elite"] = *o.elite;
  if (o.timeout_s) p["timeout_s"] = *o.timeout_s;
  if (o.field_ut) {
    if (o.on_host) throw Error(Fault::usage, "calibrate: --field is for --on-device");
    p["field_ut"] = *o.field_ut;
  }
  if (o.accel_weight) p["accel_weight"] = *o.accel_weight;
  const bool device_only = o.gene_mask || o.min_angle_deg || o.coverage_target;
  if (device_only && o.on_host)
    throw Error(Fault::usage, "calibrate: --genes, --min-angle and --coverage are for --on-device");
  if (o.gene_mask) p["gene_mask"] = gene_mask_of(*o.gene_mask);
  if (o.min_angle_deg) p["min_angle_deg"] = *o.min_angle_deg;
  if (o.coverage_target) p["coverage_target"] = *o.coverage_target;
  if (o.detach) p["detach"] = true;
  add_place_params(o.place, p);
  return p;
}

// Thrown out of the event callback once a detached run has started.
struct StartedDetached {
  ojson event;
};

// Ctrl-C: cancel the run on a second connection, then wait on the first for how it ended.
int cancel_after_interrupt(const Globals& g, Client& c, long id, const ojson& started) {
  const std::string board = started.value("board", g.board);
  const std::string run = started.value("run_id", "");
  ojson concerns{{"run_id", run.empty() ? ojson(nullptr) : ojson(run)}};
  if (run.empty()) {
    // Not started yet: closing the connection lets the daemon cancel it as it starts.
    throw Error(Fault::interrupted,
                "calibrate: interrupted before the run started: it is cancelled "
                "(nothing is applied)",
                "interrupted");
  }
  std::fprintf(stderr, "ahrsctl: interrupted: cancelling run %s on %s\n", run.c_str(), board.c_str());
  ojson q = ojson::object();
  if (!board.empty()) q["board"] = board;
  q["reason"] = "interrupted (Ctrl-C or SIGTERM) on ahrsctl calibrate";
  try {
    Client(g.socket).call("cancel", q);
  } catch (const Error& e) {
    std::fprintf(stderr, "ahrsctl: cancel: %s\n", e.what());
  }
  try {
    const ojson r = c.wait(id);
    // The run ended before the cancel reached it.
    if (g.json) print_json(r);
    else print_result(r);
    std::fprintf(stderr, "ahrsctl: the run had already ended before the cancel: its result is applied\n");
    return 0;
  } catch (const Error& e) {
    if (e.code() != "cancelled") return report_failure(g, e, concerns);
    return report_failure(
        g, Error(Fault::interrupted, std::string("calibrate: ") + e.what(), "interrupted"),
        concerns);
  }
}

int cmd_calibrate(const Globals& g, const CalibrateOptions& o) {
  const ojson p = calibrate_params(g, o);
  Client c(g.socket);
  ProgressView view(stderr, ::isatty(STDERR_FILENO) != 0);
  ojson started = ojson::object();
  InterruptGuard guard;
  g_interrupted = 0;
  c.set_interrupt_flag(&g_interrupted);
  const long id = c.send("calibrate", p);
  ojson r;
  try {
    r = c.wait(id, [&](const ojson& e) {
      const std::string ev = e.value("event", "");
      if (ev == "started") {
        started = e;
        if (o.detach) throw StartedDetached{e};
      }
      if (ev == "progress") view.update(e);
    });
  } catch (const StartedDetached& d) {
    view.finish();
    if (g.json) print_json({{"board", d.event.value("board", "")}, {"run_id", d.event.value("run_id", "")},
                            {"record", d.event.value("record", "")}, {"detached", true}});
    else std::printf("run %s started on %s, detached: it goes on without this client (ahrsctl runs, "
                     "ahrsctl verify, ahrsctl cancel)\n", d.event.value("run_id", "").c_str(),
                     d.event.value("board", "").c_str());
    if (!o.place.location.empty())
      std::fprintf(stderr, "ahrsctl: the daemon checks the result at %s when the run ends: "
                           "ahrsctl runs shows it ok or implausible\n", o.place.location.c_str());
    return 0;
  } catch (const Interrupted&) {
    view.finish();
    c.set_interrupt_flag(nullptr);
    guard.restore();
    return cancel_after_interrupt(g, c, id, started);
  } catch (const Error& e) {
    view.finish();
    ojson concerns = ojson::object();
    if (started.contains("run_id")) concerns["run_id"] = started["run_id"];
    if (started.contains("board")) concerns["board"] = started["board"];
    return report_failure(g, e, concerns);
  }
  view.finish();
  if (g.json) print_json(r);
  else print_result(r);
  print_place_checks(r);
  return 0;
}

void print_host_verification(const ojson& r) {
  const bool ok = r.value("identical", false);
  std::printf("verify %s: the board applies HOST run %s (%s): nothing ran on the board to replay\n",
              r.value("board", "").c_str(), r.value("run_id", "").c_str(),
              r.value("method", ojson("?")).is_string() ? r.value("method", "?").c_str() : "?");
  std::printf("  checked  the host quality gate: %s (run status %s)\n", r.value("host_gate", "").c_str(),
              r.value("run_status", "").c_str());
  std::printf("  checked  the parameters the board applies against those uploaded, bit for bit: %s\n",
              r.value("applied_matches_upload", false) ? "identical" : "DIFFERENT");
  for (const auto& v : r.value("parameters", ojson::array()))
    std::printf("    %-10s %-16s %s\n", v.value("name", "").c_str(), num(v.value("board", 0.0)).c_str(),
                v.value("identical", false) ? "=" : "DIFFERS");
  std::printf("  %s\n", ok ? "OK: what the board applies is the host run that passed its gates"
                           : "DIFFERENT: what the board applies is not what this host run uploaded");
  std::printf("  record   %s\n", r.value("record", "").c_str());
}

void print_device_verification(const ojson& r) {
  const bool identical = r.value("identical", false);
  const ojson& d = r["dataset"];
  std::printf("verify %s on-device run %s (board run %s): %s\n", r.value("board", "").c_str(),
              r.value("run_id", "").c_str(), std::to_string(r.value("dataset_id", 0ull)).c_str(),
              identical ? "IDENTICAL: the host replay matches the board bit for bit"
                        : "DIFFERENT: the host replay does not match the board");
  std::printf("  dataset  %s samples, CRC-32C %s checked%s\n",
              std::to_string(d.value("count", 0)).c_str(), d.value("crc", "").c_str(),
              d.value("matches_result", false) ? "" : " (NOT the dataset of the result)");
  if (!r.value("applied_matches_result", true))
    std::printf("  applied  the parameters the board applies are NOT its reported result\n");
  std::printf("  %-9s %-16s %-11s %-16s %-11s\n", "", "board", "bits", "host", "bits");
  for (const char* group : {"genes", "normalisation", "fitness"}) {
    if (!r.contains(group)) continue;
    for (const auto& v : r[group])
      std::printf("  %-9s %-16s %-11s %-16s %-11s %s\n", v.value("name", "").c_str(),
                  num(v.value("board", 0.0)).c_str(), v.value("board_bits", "").c_str(),
                  num(v.value("host", 0.0)).c_str(), v.value("host_bits", "").c_str(),
                  v.value("identical", false) ? "=" : "DIFFERS");
  }
  if (r.contains("reference")) {
    const ojson& ref = r["reference"];
    if (ref.contains("sse"))
      std::printf("  lm optimum sse %s, board %s: board %+.3f %% from it (max gene difference %s)\n",
                  num(ref.value("sse", 0.0)).c_str(), num(ref.value("board_sse", 0.0)).c_str(),
                  ref.value("sse_excess_percent", 0.0), num(ref.value("max_gene_difference", 0.0)).c_str());
    else
      std::printf("  lm reference: %s\n", ref.value("error", "").c_str());
  }
  std::printf("  record   %s\n", r.value("record", "").c_str());
}

int cmd_verify(const Globals& g) {
  Client c(g.socket);
  ProgressView view(stderr, ::isatty(STDERR_FILENO) != 0);
  const ojson r = [&] {
    try {
      return c.call("verify", board_params(g), [&](const ojson& e) {
        if (e.value("event", "") == "progress") view.update(e);
      });
    } catch (...) {
      view.finish();
      throw;
    }
  }();
  view.finish();
  const bool identical = r.value("identical", false);
  const bool host = r.value("kind", "") == "host";
  std::string message;
  if (!identical) {
    std::string diffs;
    for (const auto& d : r.value("differences", ojson::array()))
      diffs += (diffs.empty() ? "" : ", ") + d.get<std::string>();
    message = host ? "verify: host run " + r.value("run_id", "") +
                         ": the board does not apply what it uploaded, or it did not pass its gates"
                   : "verify: the host replay differs from the board in " + diffs;
  }
  if (g.json) {
    ojson out = r;
    if (!identical)
      out["error"] = {{"code", "different"}, {"message", message}, {"exit_code", kExitDifferent},
                      {"command", "verify"}, {"board", r.value("board", "")}, {"run_id", r.value("run_id", "")}};
    print_json(out);
  } else if (host) {
    print_host_verification(r);
  } else {
    print_device_verification(r);
  }
  if (!identical)
    return report_failure_after_document(g, Error(Fault::refused, message, "different"));
  return 0;
}

}  // namespace

void add_calibrate_commands(CLI::App& app, Registry& r) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* c = app.add_subcommand(
      "calibrate", "calibrate the board: --on-device (the board collects and runs the GA) or "
                   "--host (the host collects by streaming, fits, uploads)");
  c->add_flag("--on-device", o->on_device, "the board collects its dataset and runs the GA");
  c->add_flag("--host", o->on_host, "the host collects, fits and uploads (cal_set)");
  c->add_option("--method", o->method, "host fit: ga, lm or rls (--host only)")
      ->check(CLI::IsMember({"ga", "lm", "rls"}))
      ->each([o](const std::string&) { o->method_given = true; })
      ->capture_default_str();
  c->add_flag("--detach", o->detach,
              "return once the run has started; it goes on without this client (otherwise Ctrl-C, "
              "or this client going away, cancels it)");
  c->add_option("--preset", o->preset,
                "on the device: refined (default: the GA with 100 generations, then the board's "
                "Levenberg-Marquardt refinement) or paper (the paper's GA alone, Table 1); "
                "on the host: paper")
      ->check(CLI::IsMember({"refined", "paper"}));
  c->add_option("--refine", o->refine, "on the device, preset refined: refinement trials at most "
                                       "(default 20)")->check(CLI::Range(1u, core::kMaxRefineIterations));
  c->add_option("--seed", o->seed, "GA seed (default: random, recorded)");
  c->add_option("--generations", o->generations, "GA generations (paper: 7500)")
      ->check(CLI::Range(1u, core::kMaxGenerations));
  c->add_option("--samples", o->samples, "dataset size (default 4096)")
      ->check(CLI::Range(static_cast<uint32_t>(core::kGeneCount), core::kDatasetCapacity));
  c->add_option("--divider", o->divider, "keep one sensor sample in this many")->check(CLI::Range(1, 65535));
  c->add_option("--population", o->population, "GA population (paper: 32)")
      ->check(CLI::Range(core::kMinPopulation, core::kMaxPopulation));
  c->add_option("--subset", o->subset, "samples per generation (paper: 64)")
      ->check(CLI::Range(core::kMinSubset, core::kMaxSubset));
  c->add_option("--elite", o->elite, "individuals kept unchanged (paper: 2)")
      ->check(CLI::Range(0u, core::kMaxElite));
  c->add_option("--timeout", o->timeout_s,
                "on the device: collection time limit in device seconds (0 none); on the host: "
                "seconds without a sample before giving up")->check(CLI::Range(0, 65535));
  c->add_option("--field", o->field_ut, "normalise by this field strength in uT instead of a sphere fit")
      ->check(CLI::Range(1.0, 10000.0));
  c->add_option("--accelerometer", o->accel_weight,
                "add the accelerometer term (constancy of the dip) to the GA's fitness with this "
                "weight, e.g. 4 (for a vehicle that cannot tumble)")->check(CLI::Range(0.0, 100.0));
  c->add_option("--genes", o->gene_mask,
                "on the device: genes to fit: all (default), auto (the model the coverage "
                "determines), yaw (horizontal hard iron and 2x2 soft iron) or a mask such as 0x3b");
  c->add_option("--min-angle", o->min_angle_deg,
                "on the device: keep a sample only this many degrees from those kept")
      ->check(CLI::Range(0.0, 60.0));
  c->add_option("--coverage", o->coverage_target,
                "on the device: stop collecting once this share of the sphere of field directions "
                "is covered (0..1)")->check(CLI::Range(0.0, 1.0));
  add_location_options(c, o->place, true);
  r.push_back({c, [o](const Globals& g) { return cmd_calibrate(g, *o); }});
  r.push_back({app.add_subcommand("verify", "check the run the board applies: an on-device run is "
                                            "replayed on the host and compared bit for bit; a host "
                                            "run is checked against what it uploaded (exit 8 on any "
                                            "difference)"),
               cmd_verify});
}

}  // namespace ahrs::ahrsctl
