// The station's console: one line per fixture (board, step, progress, verdict), readable from
// across a bench. On a terminal the lines are redrawn in place; otherwise (a log, a pipe)
// plain lines at each step and verdict; with --json the same as JSON events, one per line, for
// a line controller. Thread-safe: every board's flow reports from its own thread.
#pragma once
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ahrs/station/result.hpp"

namespace ahrs::station {

class Console {
 public:
  enum class Mode { tty, plain, json };
  Console(Mode mode, std::FILE* out) : mode_(mode), out_(out) {}

  // A board starts a step (progress text optional).
  void step(const std::string& board, Step s, const std::string& text = "");
  // Progress within the current step: fraction 0..1 (negative: unknown) and a short text.
  void progress(const std::string& board, double fraction, const std::string& text);
  // The board's verdict (its StationResult).
  void verdict(const StationResult& r);
  // A message of the batch (not of one board): the operator must act, a store failed ...
  void note(const std::string& kind, const std::string& text, const std::string& board = "");
  // A whole JSON event of the batch (batch_started, batch_finished): printed as it is with
  // --json, as its "text" otherwise.
  void event(const nlohmann::ordered_json& e);

 private:
  struct Line {
    std::string step, text, verdict;
    double fraction = -1;
    std::chrono::steady_clock::time_point last_emit{};
  };
  std::string render(const std::string& board, const Line& l) const;
  void redraw();  // tty: every line again, in place
  void emit_json(const nlohmann::ordered_json& e);

  Mode mode_;
  std::FILE* out_;
  std::mutex mutex_;
  std::vector<std::string> order_;  // boards in the order they appeared
  std::map<std::string, Line> lines_;
  size_t drawn_ = 0;  // lines drawn at the last redraw (tty)
  std::chrono::steady_clock::time_point last_redraw_{};
};

}  // namespace ahrs::station
