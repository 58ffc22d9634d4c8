// ahrsctl: the command-line client of ahrsd (daemon/CONTROL.md).
//   ahrsctl [--socket PATH] [--board ID] [--json] COMMAND [options]
// Human-readable output by default, one JSON document on stdout with --json (on a failure one
// JSON error object). Exit codes: client.hpp's table, listed in --help and daemon/CONTROL.md; the
// reason is one line on stderr.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "ahrs/version.hpp"
#include "commands.hpp"

namespace ahrs::ahrsctl {

ojson board_params(const Globals& g) {
  ojson p = ojson::object();
  if (!g.board.empty()) p["board"] = g.board;
  return p;
}

void print_json(const ojson& j) { std::cout << j.dump(2) << std::endl; }

std::string num(double v) {
  // Values that are floats on the board (most are) print as the shortest text that reads back
  // as the same float: 0.015, not 0.0149999997.
  char buf[32];
  const float f = static_cast<float>(v);
  const auto r = static_cast<double>(f) == v ? std::to_chars(buf, buf + sizeof buf, f)
                                             : std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace ahrs::ahrsctl

namespace {

using ahrs::ahrsctl::ojson;

constexpr const char* kExitCodes =
    "Exit codes: 0 ok, 1 the command failed, 2 usage (bad options or parameters, or several\n"
    "boards and no --board), 3 no daemon (or it went away), 4 board not found (or the daemon\n"
    "has none), 5 board offline, 6 board busy, 7 quality gate refused the calibration,\n"
    "8 verification DIFFERENT or store refused (not verified), 130 interrupted (Ctrl-C:\n"
    "the board's run is cancelled).\n"
    "With --json a failure prints one object on stdout: {\"error\": {\"code\", \"message\",\n"
    "\"exit_code\", \"command\", \"board\", ...}}.\n"
    "Run ahrsctl COMMAND --help for a command's options.";

// The first word that is neither an option nor an option's value: the command asked for.
std::string command_word(const CLI::App& app, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("-", 0) != 0) return a;
    if (a.find('=') != std::string::npos) continue;
    const CLI::Option* o = app.get_option_no_throw(a);
    if (o != nullptr && o->get_type_size() != 0) ++i;  // its value
  }
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ahrs::ahrsctl;
  CLI::App app{"ahrsctl: control the AHRS boards through ahrsd (daemon/CONTROL.md)."};
  app.require_subcommand(1);
  app.fallthrough();
  app.footer(kExitCodes);
  Globals g;
  std::string data_dir;
  auto* socket_opt =
      app.add_option("--socket", g.socket,
                     "ahrsd's control socket (default $AHRSD_SOCKET, else as ahrsd chooses it: "
                     "$XDG_RUNTIME_DIR/ahrsd.sock, else DATA-DIR/ahrsd.sock; when that holds no daemon "
                     "and the system service's /run/ahrsd/ahrsd.sock does, that one)");
  app.add_option("--data-dir", data_dir,
                 "the daemon's --data-dir, to find its socket there the way ahrsd does "
                 "(when XDG_RUNTIME_DIR is unset)")
      ->excludes(socket_opt);
  app.add_option("--board", g.board, "the board: serial number or port (default: the only one)");
  app.add_flag("--json", g.json, "one JSON document on stdout");
  app.set_version_flag("--version", "ahrsctl " AHRS_VERSION, "print the version and exit");
  Registry registry;
  add_board_commands(app, registry);
  add_stream_commands(app, registry);
  add_calibrate_commands(app, registry);
  add_swing_commands(app, registry);
  const bool json = [&] {
    for (int i = 1; i < argc; ++i)
      if (std::string(argv[i]) == "--json") return true;
    return false;
  }();
  std::string word = command_word(app, argc, argv);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    g.json = json;  // the parse stopped before it set the flag
    g.command = word;
    bool known = word.empty();
    for (const Command& c : registry) known = known || c.app->get_name() == word;
    if (!known)
      return print_failure(kExitUsage,
                           "unknown command '" + word + "' (see ahrsctl --help for the commands)",
                           "usage", g);
    return print_failure(kExitUsage, std::string(e.what()) + " (see ahrsctl --help)", "usage", g);
  }
  for (const Command& c : registry)
    if (c.app->parsed()) word = c.app->get_name();
  g.command = word;
  if (g.socket.empty()) g.socket = find_socket(data_dir);
  try {
    for (const Command& c : registry)
      if (c.app->parsed()) return c.run(g);
  } catch (const ahrs::Error& e) {
    return report_failure(g, e);
  } catch (const std::exception& e) {
    return report_failure(g, ahrs::Error(ahrs::Fault::internal, e.what()));
  }
  return print_failure(kExitUsage, "no command (see ahrsctl --help)", "usage", g);
}
