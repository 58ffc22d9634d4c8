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

}  // namespace ahrs::ahrsctl
