#include "console.hpp"

#include "verdict.hpp"

namespace ahrs::station {
namespace {

using ojson = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

// How often progress is shown at most: a terminal redraw, a JSON progress event per board.
constexpr auto kRedrawEvery = std::chrono::milliseconds(200);
constexpr auto kJsonProgressEvery = std::chrono::milliseconds(500);

std::string bar(double f) {
  if (f < 0) return std::string(12, ' ');
  const int n = static_cast<int>(f * 10 + 0.5);
  std::string s = "[";
  for (int i = 0; i < 10; ++i) s += i < n ? '#' : '.';
  return s + "]";
}

}  // namespace

std::string Console::render(const std::string& board, const Line& l) const {
  char buf[512];
  if (!l.verdict.empty())
    std::snprintf(buf, sizeof buf, "%-14s %-10s %-4s %s", board.c_str(), l.step.c_str(),
                  l.verdict.c_str(), l.text.c_str());
  else
    std::snprintf(buf, sizeof buf, "%-14s %-10s %s %s", board.c_str(), l.step.c_str(),
                  bar(l.fraction).c_str(), l.text.c_str());
  return buf;
}

void Console::redraw() {
  if (drawn_ > 0) std::fprintf(out_, "\x1b[%zuA", drawn_);
  for (const auto& b : order_) {
    const Line& l = lines_[b];
    const char* colour = l.verdict == "PASS" ? "\x1b[1;32m" : l.verdict == "FAIL" ? "\x1b[1;31m" : "";
    std::fprintf(out_, "\r\x1b[K%s%s%s\n", colour, render(b, l).c_str(), *colour ? "\x1b[0m" : "");
  }
  drawn_ = order_.size();
  std::fflush(out_);
  last_redraw_ = Clock::now();
}

void Console::emit_json(const ojson& e) {
  std::fprintf(out_, "%s\n", e.dump().c_str());
  std::fflush(out_);
}

void Console::step(const std::string& board, Step s, const std::string& text) {
  std::lock_guard lock(mutex_);
  if (lines_.count(board) == 0) order_.push_back(board);
  Line& l = lines_[board];
  l = Line{step_name(s), text, "", -1, Clock::now()};
  switch (mode_) {
    case Mode::json:
      emit_json({{"event", "step"}, {"board", board}, {"step", l.step}, {"text", text}});
      break;
    case Mode::plain:
      std::fprintf(out_, "%s\n", render(board, l).c_str());
      std::fflush(out_);
      break;
    case Mode::tty: redraw(); break;
  }
}

void Console::progress(const std::string& board, double fraction, const std::string& text) {
  std::lock_guard lock(mutex_);
  if (lines_.count(board) == 0) return;
  Line& l = lines_[board];
  l.fraction = fraction;
  l.text = text;
  const auto now = Clock::now();
  if (mode_ == Mode::tty && now - last_redraw_ >= kRedrawEvery) redraw();
  if (mode_ == Mode::json && now - l.last_emit >= kJsonProgressEvery) {
    l.last_emit = now;
    ojson e{{"event", "progress"}, {"board", board}, {"step", l.step}, {"text", text}};
    e["fraction"] = fraction < 0 ? ojson(nullptr) : ojson(fraction);
    emit_json(e);
  }
}

void Console::verdict(const StationResult& r) {
  std::lock_guard lock(mutex_);
  if (lines_.count(r.serial) == 0) order_.push_back(r.serial);
  Line& l = lines_[r.serial];
  l.verdict = r.verdict;
  l.step = r.verdict == "PASS" ? "done" : r.failed_step;
  l.text = r.verdict == "PASS" ? "all steps passed" : r.reason;
  switch (mode_) {
    case Mode::json:
      emit_json({{"event", "verdict"}, {"board", r.serial}, {"run_id", r.run_id}, {"verdict", r.verdict},
                 {"failed_step", r.failed_step}, {"reason", r.reason}});
      break;
    case Mode::plain:
      std::fprintf(out_, "%s\n", render(r.serial, l).c_str());
      std::fflush(out_);
      break;
    case Mode::tty: redraw(); break;
  }
}

void Console::note(const std::string& kind, const std::string& text, const std::string& board) {
  std::lock_guard lock(mutex_);
  if (mode_ == Mode::json) {
    ojson e{{"event", kind}, {"text", text}};
    if (!board.empty()) e["board"] = board;
    emit_json(e);
    return;
  }
  // Above the fixture lines on a terminal: the note is printed, then the lines again below it.
  if (mode_ == Mode::tty && drawn_ > 0) std::fprintf(out_, "\x1b[%zuA\r\x1b[J", drawn_);
  std::fprintf(out_, "%s%s%s\n", board.empty() ? "" : board.c_str(), board.empty() ? "" : ": ", text.c_str());
  drawn_ = 0;
  if (mode_ == Mode::tty) redraw();
  std::fflush(out_);
}

void Console::event(const ojson& e) {
  if (mode_ == Mode::json) {
    std::lock_guard lock(mutex_);
    emit_json(e);
    return;
  }
  note(e.value("event", "event"), e.value("text", e.dump()));
}

}  // namespace ahrs::station
