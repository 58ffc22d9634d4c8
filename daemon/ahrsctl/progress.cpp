#include "progress.hpp"

#include <algorithm>
#include <cmath>

namespace ahrs::ahrsctl {
namespace {

// Fraction done of the event's phase, 0..1, or -1 when it has no measure.
double fraction(const nlohmann::ordered_json& e) {
  const std::string phase = e.value("phase", "");
  if (phase == "fitting" || phase == "replay") {
    const double n = e.value("generations", 0.0);
    return n > 0 ? std::clamp(e.value("generation", 0.0) / n, 0.0, 1.0) : -1.0;
  }
  const double n = e.value("samples_target", 0.0);
  return n > 0 ? std::clamp(e.value("samples", 0.0) / n, 0.0, 1.0) : -1.0;
}

std::string eta_text(double s) {
  if (!(s >= 0) || !std::isfinite(s)) return "";
  char buf[32];
  if (s < 60) std::snprintf(buf, sizeof buf, "ETA %.0fs", std::ceil(s));
  else std::snprintf(buf, sizeof buf, "ETA %dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  return buf;
}

}  // namespace

std::string ProgressView::describe(const nlohmann::ordered_json& e, double eta_s) {
  const std::string phase = e.value("phase", "?");
  char buf[160];
  if (phase == "collecting" || phase == "download") {
    std::snprintf(buf, sizeof buf, "%-10s %5d/%d samples", phase.c_str(), e.value("samples", 0),
                  e.value("samples_target", 0));
    std::string s = buf;
    if (e.contains("coverage") && phase == "collecting") {
      std::snprintf(buf, sizeof buf, "  coverage %3.0f%%", e.value("coverage", 0.0) * 100.0);
      s += buf;
    }
    if (eta_s >= 0) s += "  " + eta_text(eta_s);
    return s;
  }
  if (phase == "fitting" || phase == "replay") {
    if (e.value("generations", 0) > 0) {
      std::snprintf(buf, sizeof buf, "%-10s generation %d/%d", phase.c_str(),
                    e.value("generation", 0), e.value("generations", 0));
    } else {
      std::snprintf(buf, sizeof buf, "%-10s %s", phase.c_str(), e.value("method", "").c_str());
    }
    std::string s = buf;
    if (e.contains("best_fitness") && e.value("best_fitness", 0.0) > 0) {
      std::snprintf(buf, sizeof buf, "  best fitness %.6g", e.value("best_fitness", 0.0));
      s += buf;
    }
    if (eta_s >= 0) s += "  " + eta_text(eta_s);
    return s;
  }
  return phase;
}

void ProgressView::update(const nlohmann::ordered_json& e) {
  const std::string phase = e.value("phase", "?");
  const double f = fraction(e);
  const auto now = std::chrono::steady_clock::now();
  if (phase != phase_) {
    if (terminal_ && drawn_) std::fputc('\n', out_);
    drawn_ = false;
    phase_ = phase;
    phase_start_ = now;
    phase_start_fraction_ = std::max(0.0, f);
    last_decile_ = -1;
  }
  // ETA from this phase's own pace so far (wall time, as the technician waits).
  double eta = -1;
  const double elapsed = std::chrono::duration<double>(now - phase_start_).count();
  if (f > phase_start_fraction_ && elapsed > 0.2)
    eta = elapsed * (1.0 - f) / (f - phase_start_fraction_);
  if (terminal_) {
    std::string bar;
    if (f >= 0) {
      // Clamped: a fraction above 1 (a board that collects past its target) must not ask for
      // a negative count of '-'.
      const int width = 24, full = std::clamp(static_cast<int>(f * width + 0.5), 0, width);
      bar += '[';
      bar.append(static_cast<size_t>(full), '#');
      bar.append(static_cast<size_t>(width - full), '-');
      bar += "] ";
    }
    std::fprintf(out_, "\r\x1b[K%s%s", bar.c_str(), describe(e, eta).c_str());
    std::fflush(out_);
    drawn_ = true;
    return;
  }
  const int decile = f >= 0 ? static_cast<int>(f * 10.0) : 0;
  if (decile == last_decile_) return;
  last_decile_ = decile;
  std::fprintf(out_, "%s\n", describe(e, -1).c_str());
  std::fflush(out_);
}

void ProgressView::finish() {
  if (terminal_ && drawn_) {
    std::fputc('\n', out_);
    std::fflush(out_);
  }
  drawn_ = false;
}

}  // namespace ahrs::ahrsctl
