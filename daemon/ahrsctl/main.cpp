// ahrsctl: the command-line client of ahrsd (daemon/CONTROL.md).
//   ahrsctl [--socket PATH] [--board ID] [--json] COMMAND [options]
// Human-readable output by default, one JSON document on stdout with --json. Exit codes: 0 ok,
// 1 the command failed, 2 usage, 3 no daemon (or it went away); the reason is one line on stderr.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>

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

int fail(int code, std::string message) {
  for (char& c : message)
    if (c == '\n' || c == '\r') c = ' ';
  std::cout.flush();
  std::fprintf(stderr, "ahrsctl: %s\n", message.c_str());
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ahrs::ahrsctl;
  CLI::App app{"ahrsctl: control the AHRS boards through ahrsd (daemon/CONTROL.md)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("ahrsctl ") + AHRS_VERSION);
  app.fallthrough();
  app.footer("Exit codes: 0 ok, 1 the command failed, 2 usage, 3 no daemon.\n"
             "Run ahrsctl COMMAND --help for a command's options.");
  Globals g;
  g.socket = default_socket();
  app.add_option("--socket", g.socket, "ahrsd's control socket")->capture_default_str();
  app.add_option("--board", g.board, "the board: serial number or port (default: the only one)");
  app.add_flag("--json", g.json, "one JSON document on stdout");
  Registry registry;
  add_board_commands(app, registry);
  add_stream_commands(app, registry);
  add_calibrate_commands(app, registry);
  add_swing_commands(app, registry);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return fail(kExitUsage, std::string(e.what()) + " (see ahrsctl --help)");
  }
  try {
    for (const Command& c : registry)
      if (c.app->parsed()) return c.run(g);
  } catch (const CtlError& e) {
    return fail(e.exit_code(), e.what());
  } catch (const std::exception& e) {
    return fail(kExitFailed, std::string("internal error: ") + e.what());
  }
  return fail(kExitUsage, "no command (see ahrsctl --help)");
}
