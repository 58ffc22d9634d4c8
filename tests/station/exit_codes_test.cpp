// ahrs-station's exit codes of the errors that stop it (batch.hpp's table, `ahrs-station --help`).
#include <gtest/gtest.h>

#include "batch.hpp"

namespace {

using ahrs::Error;
using ahrs::Fault;
namespace station = ahrs::station;

TEST(StationExitCodes, ADaemonWithoutTheBoardsToTestIsExitFour) {
  // The station's own "no board online" and the daemon's two codes for a board it lacks.
  EXPECT_EQ(station::exit_code_of(Error(Fault::link, "the daemon has no board online", "no_board")),
            station::kExitNoBoard);
  EXPECT_EQ(station::exit_code_of(Error(Fault::input, "board SN9: not found", "board_not_found")),
            station::kExitNoBoard);
}

TEST(StationExitCodes, AnErrorWithoutSuchACodeExitsByItsFault) {
  EXPECT_EQ(station::exit_code_of(Error(Fault::input, "p.json: limits: unknown field")), station::kExitUsage);
  EXPECT_EQ(station::exit_code_of(Error(Fault::usage, "--scan x: cannot be read")), station::kExitUsage);
  EXPECT_EQ(station::exit_code_of(Error(Fault::link, "no daemon at S", "no_daemon")), station::kExitNoDaemon);
  EXPECT_EQ(station::exit_code_of(Error(Fault::store, "sqlite:x: cannot open")), station::kExitStore);
  EXPECT_EQ(station::exit_code_of(Error(Fault::interrupted, "interrupted")), station::kExitInterrupted);
  // A line from the daemon that is not JSON: a failure, not a missing daemon.
  EXPECT_EQ(station::exit_code_of(Error(Fault::failed, "the daemon sent a line that is not a JSON object")),
            station::kExitBoardFailed);
}

}  // namespace
