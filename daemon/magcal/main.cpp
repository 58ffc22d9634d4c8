// magcal: offline magnetometer calibration with the paper's GA, and its simulator.
//   magcal simulate [options]      CSV of simulated samples (and --truth JSON)
//   magcal fit [options] FILE      one JSON result
// Exit codes: 0 success, 1 bad input or output file, 2 usage, 3 calibration failed (method
// error, mirror or degenerate solution), 4 refused by a quality gate. Every error is one line
// on standard error.
#include <iostream>
#include <string>

#include "ahrs/error.hpp"
#include "ahrs/version.hpp"
#include "commands.hpp"

namespace {

// magcal's exit code of each fault (the help's footer lists them).
int exit_code_of(ahrs::Fault f) {
  using ahrs::Fault;
  switch (f) {
    case Fault::usage: return 2;
    case Fault::failed: return 3;
    case Fault::refused: return 4;
    case Fault::input:
    case Fault::io:
    case Fault::link:
    case Fault::store:
    case Fault::interrupted:
    case Fault::internal: return 1;
  }
  return 1;
}

int fail(int code, std::string message) {
  for (char& c : message)
    if (c == '\n' || c == '\r') c = ' ';
  std::cerr << "magcal: " << message << std::endl;
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ahrs::magcal;
  CLI::App app{"magcal: offline magnetometer calibration with the genetic algorithm of "
               "Chekhov et al. (TEM Journal 9(3), 2020), and the paper's simulator."};
  app.require_subcommand(1);
  app.footer("Exit codes: 0 success, 1 bad input or output, 2 usage, 3 calibration failed, "
             "4 refused by a quality gate.\n"
             "Run magcal SUBCOMMAND --help for a subcommand's options.");
  app.set_version_flag("--version", "magcal " AHRS_VERSION, "print the version and exit");
  SimulateOptions sim;
  FitOptions fit;
  CLI::App* sim_cmd = add_simulate(app, sim);
  CLI::App* fit_cmd = add_fit(app, fit);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return fail(2, std::string(e.what()) + " (see magcal --help)");
  }
  try {
    if (sim_cmd->parsed()) run_simulate(sim);
    if (fit_cmd->parsed()) run_fit(fit);
  } catch (const ahrs::Error& e) {
    if (e.fault() == ahrs::Fault::internal)
      return fail(1, std::string("internal error: ") + e.what());
    return fail(exit_code_of(e.fault()), e.what());
  } catch (const std::exception& e) {
    return fail(1, std::string("internal error: ") + e.what());
  }
  return 0;
}
