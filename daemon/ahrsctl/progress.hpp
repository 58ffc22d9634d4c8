// The progress of a long command (calibrate, verify) from the daemon's "progress" events: on a
// terminal a live bar on stderr (phase, samples or generation, best fitness, ETA), redrawn in
// place; otherwise plain lines, one per phase and per 10 %.
#pragma once
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

namespace ahrs::ahrsctl {

class ProgressView {
 public:
  ProgressView(std::FILE* out, bool terminal) : out_(out), terminal_(terminal) {}
  ~ProgressView() { finish(); }

  void update(const nlohmann::ordered_json& event);
  // Ends the bar's line (on a terminal).
  void finish();

  // One line of text for a progress event, without the bar (for tests and plain output).
  static std::string describe(const nlohmann::ordered_json& event, double eta_s);

 private:
  std::FILE* out_;
  bool terminal_;
  bool drawn_ = false;
  std::string phase_;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point phase_start_{};
  double phase_start_fraction_ = 0.0;
};

}  // namespace ahrs::ahrsctl
