// magcal: offline magnetometer calibration with the paper's GA, and its simulator.
//   magcal simulate [options]      CSV of simulated samples (and --truth JSON)
//   magcal fit [options] FILE      one JSON result
// Exit codes: 0 success, 1 bad input or output file, 2 usage, 3 calibration failed (method
// error, mirror or degenerate solution), 4 refused by a quality gate. Every error is one line
// on standard error.
#include <iostream>
#include <string>

#include "ahrs/hostcal/error.hpp"
#include "commands.hpp"

namespace {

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
  app.set_version_flag("--version", std::string("magcal ") + AHRS_VERSION);
  app.footer("Exit codes: 0 success, 1 bad input or output, 2 usage, 3 calibration failed, "
             "4 refused by a quality gate.\n"
             "Run magcal SUBCOMMAND --help for a subcommand's options.");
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
  } catch (const ahrs::hostcal::UserError& e) {
    return fail(1, e.what());
  } catch (const UsageError& e) {
    return fail(2, e.what());
  } catch (const CalibrationFailed& e) {
    return fail(3, e.what());
  } catch (const GateFailed& e) {
    return fail(4, e.what());
  } catch (const std::exception& e) {
    return fail(1, std::string("internal error: ") + e.what());
  }
  return 0;
}
