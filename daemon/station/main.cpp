// ahrs-station: the production calibration station. A program of its own rather than an
// ahrsctl subcommand: it is the line's tool (its own profile, store, console and exit codes)
// and holds no board itself; it drives ahrsd through the control socket, with ahrsctl's client.
// One function per subcommand below, so that adding one is one function and one line.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "ahrs/station/report.hpp"
#include "ahrs/version.hpp"
#include "batch.hpp"
#include "client.hpp"
#include "history.hpp"

namespace {

using namespace ahrs::station;

const char* kExitCodes =
    "Exit codes: 0 every board PASSED; 1 a board FAILED; 2 bad options or profile; 3 no daemon;\n"
    "4 no board; 5 a result could not be recorded; 130 interrupted (Ctrl-C): the runs in flight are\n"
    "recorded FAIL \"interrupted\".";

struct Common {
  std::string socket, data_dir, db;
  bool json = false;
};

std::function<int()> add_run(CLI::App& app, const Common& g) {
  auto* cmd = app.add_subcommand("run", "test a batch of boards under a station profile");
  auto o = std::make_shared<RunOptions>();
  cmd->add_option("--profile", o->profile, "the station profile (JSON)")->required();
  cmd->add_option("--board", o->boards, "a fixture's board (serial or port), repeatable; default every board online");
  cmd->add_flag("--watch", o->watch, "go on testing boards as they are plugged in, until Ctrl-C");
  cmd->add_option("--count", o->count, "with --watch: stop after this many boards");
  cmd->add_option("--batch-dir", o->batch_dir, "the batch folder (default DATA-DIR/batches/BATCH-ID)");
  cmd->add_option("--station", o->station, "the station's name in the records (default the host name)");
  cmd->add_option("--scan", o->scan_file, "operator scans: a file of lines 'SERIAL LABEL'");
  cmd->add_option("--reset-cmd", o->reset_cmd,
                  "the fixture's power cycle of a board before its read-back: run as sh -c CMD with the "
                  "serial as $1 (default: read back without a reset)");
  cmd->add_option("--nmea", o->nmea,
                  "SERIAL=PORT: the reference compass (NMEA 0183, 4800 baud) on that board's fixture, "
                  "repeatable; its swing is then measured against what the compass reads")
      ->check([](const std::string& v) {
        const size_t eq = v.find('=');
        return eq == std::string::npos || eq == 0 || eq + 1 == v.size()
                   ? "--nmea '" + v + "': expected SERIAL=PORT"
                   : std::string();
      });
  cmd->add_option("--reset-timeout", o->reset_timeout_s, "seconds for a board to come back after its reset")
      ->capture_default_str();
  return [cmd, o, &g]() {
    if (!cmd->parsed()) return -1;
    o->socket = g.socket.empty() ? ahrs::ahrsctl::find_socket() : g.socket;
    o->data_dir = g.data_dir;
    o->db = g.db;
    o->json = g.json;
    return run_batch(*o);
  };
}

std::function<int()> add_history(CLI::App& app, const Common& g) {
  auto* cmd = app.add_subcommand("history", "every recorded run of one unit, from any station");
  auto o = std::make_shared<HistoryOptions>();
  cmd->add_option("SERIAL", o->serial, "the unit's serial number")->required();
  return [cmd, o, &g]() {
    if (!cmd->parsed()) return -1;
    o->data_dir = g.data_dir;
    o->db = g.db;
    o->json = g.json;
    return show_history(*o);
  };
}

// The batch report (ahrs/station/report.hpp) from a batch folder; exit 2 when the folder
// cannot be read, 1 when the report could not be written.
std::function<int()> add_report(CLI::App& app) {
  auto* cmd = app.add_subcommand("report", "the batch report: report.html, report.csv and plots");
  auto batch = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("BATCH-DIR", *batch, "the batch folder (ahrs-station run's)")->required();
  cmd->add_option("OUT-DIR", *out, "where the report goes (default BATCH-DIR/report)");
  return [cmd, batch, out]() {
    if (!cmd->parsed()) return -1;
    try {
      write_report(*batch, out->empty() ? *batch + "/report" : *out);
      return 0;
    } catch (const ahrs::Error& e) {
      std::fprintf(stderr, "%s\n", e.what());  // the script's message names the file
      return exit_code_of(e);
    }
  };
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ahrs-station: the production calibration station (drives ahrsd)"};
  app.footer(kExitCodes);
  app.require_subcommand(1);
  app.set_version_flag("--version", "ahrs-station " AHRS_VERSION, "print the version and exit");
  Common g;
  app.add_option("--socket", g.socket, "ahrsd's control socket (default as ahrsctl finds it)");
  app.add_option("--data-dir", g.data_dir, "the station's data directory (default ~/.local/share/ahrs-station)");
  app.add_option("--db", g.db, "the results store: an SQLite file or postgresql://... (default DATA-DIR/station.sqlite)");
  app.add_flag("--json", g.json, "JSON on stdout: events one per line (run), one document (history)");
  std::vector<std::function<int()>> commands{add_run(app, g), add_history(app, g), add_report(app)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitUsage;
  }
  try {
    for (auto& c : commands)
      if (const int code = c(); code >= 0) return code;
  } catch (const ahrs::Error& e) {
    std::fprintf(stderr, "ahrs-station: %s\n", e.what());
    if (g.json)
      std::printf("%s\n",
                  nlohmann::ordered_json{
                      {"event", "error"}, {"message", e.what()}, {"exit_code", exit_code_of(e)}}
                      .dump()
                      .c_str());
    return exit_code_of(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ahrs-station: %s\n", e.what());
    return 1;
  }
  return kExitUsage;
}
