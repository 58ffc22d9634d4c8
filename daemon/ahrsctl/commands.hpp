// ahrsctl's commands. Each file registers its subcommands (options and the function run once
// parsed); main() parses and runs the chosen one. A new command (e.g. `swing`) is one new
// cmd_*.cpp and one line in main.cpp.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "client.hpp"

namespace ahrs::ahrsctl {

struct Globals {
  std::string socket;
  std::string board;  // empty: the only board
  bool json = false;
  std::string command;  // the command word, for the failure's report
};

struct Command {
  CLI::App* app;
  std::function<int(const Globals&)> run;  // the exit code
};
using Registry = std::vector<Command>;

void add_board_commands(CLI::App& app, Registry& r);      // cmd_board.cpp
void add_stream_commands(CLI::App& app, Registry& r);     // cmd_stream.cpp
void add_calibrate_commands(CLI::App& app, Registry& r);  // cmd_calibrate.cpp
void add_swing_commands(CLI::App& app, Registry& r);      // cmd_swing.cpp

// The request's common parameters ({"board": ...} when --board was given).
ojson board_params(const Globals& g);
// Prints a JSON document on stdout.
void print_json(const ojson& j);
// A float as the shortest text that reads back as the same float.
std::string num(double v);

// How a failure reaches the user (report.cpp): one line on stderr, "ahrsctl: MESSAGE", and with
// --json one object on stdout, {"error": {code, message, exit_code, command, board,
// ...concerns}}. Returns ahrsctl's exit code for it. main() reports an error a command throws
// this way; a command whose failure concerns more (the run_id) reports it itself.
int report_failure(const Globals& g, const Error& e, const ojson& concerns = ojson::object());
// The same after the command has printed its document, which says that it failed (verify's
// report, swing's table): with --json, only the line on stderr.
int report_failure_after_document(const Globals& g, const Error& e);
// The one place that prints a failure (for main's parse errors, which precede any command).
int print_failure(int exit_code, std::string message, const std::string& code, const Globals& g,
                  const ojson& concerns = ojson::object());

}  // namespace ahrs::ahrsctl
