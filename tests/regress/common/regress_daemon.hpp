// What the regression tests that drive a real ahrsd share on top of tests/daemon/harness.hpp:
// an on-device run that is really running on the board, and a record file read back.
#pragma once
#include <fstream>

#include "harness.hpp"
#include "regress_util.hpp"

namespace daemon_test {

// True once the newest run in the index has its dataset id: the board is running it, not
// merely asked to (what a kill in the middle of a run needs to wait for).
inline bool wait_running_on_board(Daemon& d, double timeout_s) {
  return regress::eventually(timeout_s, [&] {
    const json runs = d.ctl({"--json", "runs"}).doc();
    return !runs["runs"].empty() && !runs["runs"][0]["dataset_id"].is_null();
  });
}

// A record file (run.json, board.json) as the daemon left it.
inline json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

}  // namespace daemon_test
