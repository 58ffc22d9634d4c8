// calibrate (on the device or on the host) and verify.
#include <unistd.h>

#include <cstdio>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "location.hpp"
#include "progress.hpp"

namespace ahrs::ahrsctl {
namespace {

struct CalibrateOptions {
  bool on_device = false, on_host = false;
  std::string method = "ga";
  std::string preset = "paper";
  std::optional<uint64_t> seed;
  std::optional<uint32_t> generations, samples, divider, population, subset, elite, timeout_s;
  std::optional<double> field_ut;
  // Issue 9: the accelerometer term, the fitted genes, sample acceptance, coverage target.
  std::optional<double> accel_weight, min_angle_deg, coverage_target;
  std::optional<std::string> gene_mask;
  LocationOptions place;
};

// --genes: all, auto (chosen by coverage), yaw (the reduced yaw-only model) or a mask (0x1ff).
uint32_t gene_mask_of(const std::string& v) {
  if (v == "all") return 0x1ff;
  if (v == "auto") return 0;
  if (v == "yaw") return 0x3b;  // dx0 dx1 k00 k10 k11
  try {
    size_t used = 0;
    const unsigned long m = std::stoul(v, &used, 0);
    if (used == v.size() && m <= 0x1ff) return static_cast<uint32_t>(m);
  } catch (const std::exception&) {
  }
  throw CtlError(kExitUsage, "calibrate: --genes '" + v + "' is not all, auto, yaw or a mask up to 0x1ff");
}

// The genes a gene_mask fits, by name ("all nine" for 0x1ff).
std::string genes_text(uint32_t mask) {
  if (mask == 0x1ff) return "all nine";
  static const char* names[9] = {"dx0", "dx1", "dx2", "k00", "k10", "k11", "k20", "k21", "k22"};
  std::string s;
  for (int i = 0; i < 9; ++i)
    if (mask & (1u << i)) s += (s.empty() ? "" : " ") + std::string(names[i]);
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
  std::printf("  %-13s %s\n", "genes", vec_text(res["solution"]).c_str());
  const ojson& f = res["fitness"];
  std::printf("  %-13s rms %s, sse %s over %s samples\n", "fitness", num(f.value("rms", 0.0)).c_str(),
              num(f.value("sse", 0.0)).c_str(), std::to_string(res.value("samples", 0)).c_str());
  if (res.value("generations", 0) > 0)
    std::printf("  %-13s %d generations, seed %llu, %.2f s\n", "ga", res.value("generations", 0),
                res.value("seed", 0ull), res.value("elapsed_ms", 0.0) / 1000.0);
  std::printf("  %-13s %s uT\n", "bias", vec_text(res["bias"]).c_str());
  std::printf("  %-13s %s %s %s\n", "K", vec_text(res["K"][0]).c_str(), vec_text(res["K"][1]).c_str(),
              vec_text(res["K"][2]).c_str());
  if (res.contains("gene_mask"))
    std::printf("  %-13s %s\n", "genes fitted", genes_text(res.value("gene_mask", 0x1ffu)).c_str());
  if (res.contains("coverage"))
    std::printf("  %-13s %.0f %% of the sphere of field directions\n", "coverage",
                100.0 * res.value("coverage", 0.0));
  if (res.value("accelerometer_term", false)) std::printf("  %-13s used\n", "accelerometer");
  if (r.contains("read_back")) std::printf("  %-13s %s\n", "read back", r.value("read_back", "").c_str());
  std::printf("  %-13s %s\n", "record", r.value("record", "").c_str());
}

int cmd_calibrate(const Globals& g, const CalibrateOptions& o) {
  if (o.on_device == o.on_host)
    throw CtlError(kExitUsage, "calibrate: give exactly one of --on-device and --host");
  location_declination(o.place);  // a bad --location fails before the board is busy
  ojson p = board_params(g);
  p["mode"] = o.on_host ? "host" : "device";
  if (o.on_host) p["method"] = o.method;
  p["preset"] = o.preset;
  if (o.seed) p["seed"] = *o.seed;
  if (o.generations) p["generations"] = *o.generations;
  if (o.samples) p["samples"] = *o.samples;
  if (o.divider) p["divider"] = *o.divider;
  if (o.population) p["population"] = *o.population;
  if (o.subset) p["subset"] = *o.subset;
  if (o.elite) p["elite"] = *o.elite;
  if (o.timeout_s) p["timeout_s"] = *o.timeout_s;
  if (o.field_ut) {
    if (o.on_host) throw CtlError(kExitUsage, "calibrate: --field is for --on-device");
    p["field_ut"] = *o.field_ut;
  }
  if (o.accel_weight) p["accel_weight"] = *o.accel_weight;
  const bool device_only = o.gene_mask || o.min_angle_deg || o.coverage_target;
  if (device_only && o.on_host)
    throw CtlError(kExitUsage, "calibrate: --genes, --min-angle and --coverage are for --on-device");
  if (o.gene_mask) p["gene_mask"] = gene_mask_of(*o.gene_mask);
  if (o.min_angle_deg) p["min_angle_deg"] = *o.min_angle_deg;
  if (o.coverage_target) p["coverage_target"] = *o.coverage_target;
  Client c(g.socket);
  ProgressView view(stderr, ::isatty(STDERR_FILENO) != 0);
  const ojson r = [&] {
    try {
      return c.call("calibrate", p, [&](const ojson& e) {
        if (e.value("event", "") == "progress") view.update(e);
      });
    } catch (...) {
      view.finish();
      throw;
    }
  }();
  view.finish();
  if (g.json) print_json(r);
  else print_result(r);
  check_calibration(r, o.place);
  return 0;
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
  if (g.json) {
    print_json(r);
  } else {
    const ojson& d = r["dataset"];
    std::printf("verify %s run %s: %s\n", r.value("board", "").c_str(),
                std::to_string(r.value("dataset_id", 0ull)).c_str(),
                identical ? "IDENTICAL: the host replay matches the board bit for bit"
                          : "DIFFERENT: the host replay does not match the board");
    std::printf("  dataset  %s samples, CRC-32C %s checked%s\n",
                std::to_string(d.value("count", 0)).c_str(), d.value("crc", "").c_str(),
                d.value("matches_result", false) ? "" : " (NOT the dataset of the result)");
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
  if (!identical) {
    std::string diffs;
    for (const auto& d : r.value("differences", ojson::array()))
      diffs += (diffs.empty() ? "" : ", ") + d.get<std::string>();
    throw CtlError(kExitFailed, "verify: the host replay differs from the board in " + diffs);
  }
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
  c->add_option("--method", o->method, "host fit: ga, lm or rls")
      ->check(CLI::IsMember({"ga", "lm", "rls"}))->capture_default_str();
  c->add_option("--preset", o->preset, "GA preset")->check(CLI::IsMember({"paper"}))->capture_default_str();
  c->add_option("--seed", o->seed, "GA seed (default: random, recorded)");
  c->add_option("--generations", o->generations, "GA generations (paper: 7500)")->check(CLI::Range(1, 10000000));
  c->add_option("--samples", o->samples, "dataset size (default 4096)")->check(CLI::Range(9, 4096));
  c->add_option("--divider", o->divider, "keep one sensor sample in this many")->check(CLI::Range(1, 65535));
  c->add_option("--population", o->population, "GA population (paper: 32)")->check(CLI::Range(4, 64));
  c->add_option("--subset", o->subset, "samples per generation (paper: 64)")->check(CLI::Range(9, 256));
  c->add_option("--elite", o->elite, "individuals kept unchanged (paper: 2)")->check(CLI::Range(0, 62));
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
  r.push_back({app.add_subcommand("verify", "replay the board's last on-device run on the host and "
                                            "compare genes, normalisation and fitness bit for bit "
                                            "(exit 1 on any difference)"),
               cmd_verify});
}

}  // namespace ahrs::ahrsctl
