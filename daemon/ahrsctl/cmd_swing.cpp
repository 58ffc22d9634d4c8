// swing: the compass swing (daemon/CONTROL.md `swing`). Reads the reference table here (the
// daemon gets its rows), prints the daemon's progress on stderr, answers its prompts on a
// terminal, and prints the table as the paper's Table 4 with the summary. Exit 0 pass, 1 fail.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "ahrs/swing/swing.hpp"
#include "commands.hpp"
#include "location.hpp"
#include "out_files.hpp"

namespace ahrs::ahrsctl {
namespace {

struct SwingOptions {
  std::string reference;
  double settle_s = 2.0;
  uint64_t average = ahrs::swing::kDefaultAverage;
  std::string limits = "rms=1,max=3";
  std::optional<double> declination;
  LocationOptions place;  // --location: the declination from the World Magnetic Model
  std::string nmea;
  std::string out;
  bool manual = false;
};

std::string signed_deg(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.2f", v);
  return buf;
}

void print_table(const ojson& r) {
  std::printf("compass swing of %s: %zu headings, reference %s, moved by %s%s\n",
              r.value("board", "").c_str(), r["rows"].size(), r.value("reference_source", "").c_str(),
              r.value("moved_by", "").c_str(), r.value("calibrated", false) ? "" : " (board not calibrated)");
  std::printf("  %-3s %-10s %12s %12s %10s\n", "#", "label", "reference °", "AHRS °", "error °");
  for (const auto& row : r["rows"]) {
    std::printf("  %-3d %-10s %12.1f %12.1f %10s\n", row.value("index", 0) + 1,
                row.value("label", "").c_str(), row.value("reference", 0.0), row.value("heading", 0.0),
                signed_deg(row.value("error", 0.0)).c_str());
  }
  const ojson& c = r["coefficients"];
  std::printf("  RMS %.2f°, max |error| %.2f°, mean %s°\n", r.value("rms", 0.0), r.value("max", 0.0),
              signed_deg(r.value("mean", 0.0)).c_str());
  std::printf("  deviation A %s°, B %s°, C %s°, D %s°, E %s° "
              "(δ = A + B sin h + C cos h + D sin 2h + E cos 2h)\n",
              signed_deg(c.value("A", 0.0)).c_str(), signed_deg(c.value("B", 0.0)).c_str(),
              signed_deg(c.value("C", 0.0)).c_str(), signed_deg(c.value("D", 0.0)).c_str(),
              signed_deg(c.value("E", 0.0)).c_str());
  std::printf("  limits RMS %g°, max %g°: %s\n", r["limits"].value("rms", 0.0),
              r["limits"].value("max", 0.0), r.value("pass", false) ? "PASS" : "FAIL");
  if (r.contains("files"))
    for (const auto& f : r["files"]) std::printf("  wrote %s\n", f.get<std::string>().c_str());
  std::printf("  record %s%s\n", r.value("record", "").c_str(),
              r["calibration_run"].is_string()
                  ? (" (calibration run " + r["calibration_run"].get<std::string>() + ")").c_str()
                  : " (no recorded calibration)");
}

int cmd_swing(const Globals& g, const SwingOptions& o) {
  swing::Limits limits;
  std::vector<swing::Reference> table;
  try {
    limits = swing::parse_limits(o.limits);
    table = o.reference.empty() ? swing::default_reference() : swing::read_reference(o.reference);
  } catch (const Error& e) {
    throw Error(Fault::usage, std::string("swing: ") + e.what());
  }
  ojson p = board_params(g);
  ojson rows = ojson::array();
  for (const auto& t : table) rows.push_back({{"heading", t.heading_deg}, {"label", t.label}});
  p["reference"] = rows;
  p["settle_s"] = o.settle_s;
  p["average"] = o.average;
  p["limits"] = {{"rms", limits.rms}, {"max", limits.max}};
  if (o.declination) p["declination"] = *o.declination;
  if (const auto d = location_declination(o.place)) p["declination"] = *d;
  // The daemon runs elsewhere: paths relative to here mean nothing to it.
  if (!o.nmea.empty()) p["nmea"] = std::filesystem::absolute(o.nmea).string();
  if (!o.out.empty()) check_out_dir(o.out, "--out");
  const bool terminal = ::isatty(STDIN_FILENO) != 0;
  p["interactive"] = terminal;
  // --manual: the technician turns the board even on the emulator, whose turntable would
  // otherwise do it (and then nobody would ever see a prompt).
  p["use_turntable"] = !o.manual;

  Client c(g.socket);
  ojson r = c.call("swing", p, [&](const ojson& e) {
    const std::string ev = e.value("event", "");
    const size_t n = e.value("count", size_t{0});
    if (ev == "swing_move") {
      std::fprintf(stderr, "swing %zu/%zu: turntable to %.1f°\n", e.value("index", size_t{0}) + 1, n,
                   e.value("target", 0.0));
    } else if (ev == "swing_prompt") {
      std::fprintf(stderr, "swing %zu/%zu: %s\n", e.value("index", size_t{0}) + 1, n,
                   e.value("message", "").c_str());
      if (e.value("wait_for", "") != "swing_continue") return;
      std::string line;
      if (!std::getline(std::cin, line))
        throw Error(Fault::failed, "swing: end of input at a prompt: the swing was abandoned");
      // A second connection: this one is busy waiting for the swing's reply.
      ojson q = board_params(g);
      q["token"] = e.value("token", "");
      Client(g.socket).call("swing_continue", q);
    } else if (ev == "swing_row") {
      std::fprintf(stderr, "swing %zu/%zu: reference %.1f°, AHRS %.1f°, error %s°\n",
                   e.value("index", size_t{0}) + 1, n, e.value("reference", 0.0),
                   e.value("heading", 0.0), signed_deg(e.value("error", 0.0)).c_str());
    }
  });
  // --out: written here with the user's rights, from what the daemon recorded.
  const std::string csv = r.value("swing_csv", "");
  r.erase("swing_csv");
  if (!o.out.empty())
    r["files"] = write_out_files(o.out, {{"swing.csv", csv}, {"swing.json", r.dump(2) + "\n"}});
  if (g.json) print_json(r);
  else print_table(r);
  if (!r.value("pass", false)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "swing: FAIL: RMS %.2f° (limit %g°), max |error| %.2f° (limit %g°)",
                  r.value("rms", 0.0), limits.rms, r.value("max", 0.0), limits.max);
    return report_failure_after_document(g, Error(Fault::failed, buf, "swing_failed"));
  }
  return 0;
}

}  // namespace

void add_swing_commands(CLI::App& app, Registry& r) {
  auto o = std::make_shared<SwingOptions>();
  CLI::App* c = app.add_subcommand(
      "swing", "compass swing: the board's heading against a reference at each heading of a table "
               "(turntable of the emulator, prompts on a terminal, or a live NMEA compass); exit 1 "
               "when the limits are not met");
  c->add_option("--reference", o->reference,
                "reference table: CSV with reference_deg and optional label (default: the paper's "
                "350, 35, 80, 125, 170, 215, 260, 305)");
  c->add_option("--settle", o->settle_s, "seconds of device time the board must be still")
      ->check(CLI::Range(0.0, 600.0))->capture_default_str();
  c->add_option("--average", o->average, "headings averaged (circular mean) per entry")
      ->check(CLI::Range(1, 100000))->capture_default_str();
  c->add_option("--limits", o->limits, "pass limits in degrees")->capture_default_str();
  CLI::Option* decl = c->add_option("--declination", o->declination,
                "degrees, east positive: turns a true-heading (HDT) reference into magnetic")
      ->check(CLI::Range(-180.0, 180.0));
  add_location_options(c, o->place, false);
  c->get_option("--location")->excludes(decl);
  c->add_option("--nmea", o->nmea, "serial port of a reference compass speaking NMEA 0183 (HDG, HDM, HDT)");
  c->add_option("--out", o->out, "write swing.csv and swing.json into this directory");
  c->add_flag("--manual", o->manual,
              "the technician turns the board (a prompt per heading, Enter to go on) even when the "
              "board has a turntable; needs a terminal on stdin, or --nmea");
  r.push_back({c, [o](const Globals& g) { return cmd_swing(g, *o); }});
}

}  // namespace ahrs::ahrsctl
