// ahrs-emu: the board's firmware application (firmware/app, unchanged) on the host, behind a
// simulated hardware layer: sensors and turntable from the portable physics (firmware/physics),
// device clock at --speed, UART over a pseudo-terminal with optional link faults, and the NV
// memory in a file. See README.md for every option, preset and fault.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/random.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "ahrs/app/app.hpp"
#include "ahrs/physics/board.hpp"
#include "link_uart.hpp"
#include "nmea_out.hpp"
#include "nv_file.hpp"
#include "options.hpp"
#include "pty.hpp"
#include "speed_clock.hpp"
#include "truth_file.hpp"

namespace {

using namespace ahrs;

constexpr int kPowerLossExit = 3;  // --fault power-loss-store: the board lost power

volatile sig_atomic_t g_stop = 0;  // the only global: a signal handler cannot take a context
void on_signal(int) { g_stop = 1; }

// Symlinks made (--link, --nmea-link), removed at exit and by the power-loss handler, which
// ends the process without unwinding.
std::vector<std::string> g_links;

void remove_links() {
  for (const std::string& l : g_links) ::unlink(l.c_str());
}

// wrong-result fault: one gene changed after the run, before the board checks, reports and
// applies it. 0.004 in normalised units is far above any replay difference (there is none: the
// replay is bit-identical) yet small enough to pass the quality gates.
void corrupt_result(void*, core::GaResult& r) { r.genes.s[core::kDx0] += 0.004f; }

// power-loss-cal-start=N: the board loses power as its N-th run starts, checked after each
// App::poll and before the UART is serviced again, so the ack of that cal_start is still queued.
class CalStartPowerLoss {
 public:
  CalStartPowerLoss(uint32_t at, const app::App& app) : at_(at), last_(app.job().dataset_id()) {}
  void check(const app::App& app) {
    if (at_ == 0 || !app.job().active() || app.job().dataset_id() == last_) return;
    last_ = app.job().dataset_id();
    if (++started_ != at_) return;
    std::fprintf(stderr, "ahrs-emu: power lost at the start of run %u\n", started_);
    remove_links();
    std::_Exit(kPowerLossExit);
  }

 private:
  uint32_t at_;  // 0: never
  uint32_t last_;
  uint32_t started_ = 0;
};

// The exit summary on stderr: device time, link bytes, the faults injected, the clock's slip.
void print_summary(const emu::LinkUart& uart, emu::SpeedClock& clock) {
  const auto& lc = uart.counters();
  const auto& rx = uart.rx_faults();
  const auto& tx = uart.tx_faults();
  std::fprintf(stderr,
               "ahrs-emu: stopped at device time %.3f s; link rx %llu tx %llu bytes; faults rx "
               "flip %llu drop %llu garbage %llu delay %llu, tx flip %llu drop %llu garbage %llu "
               "delay %llu; hang-ups %u; clock slipped %.3f s\n",
               clock.now_us() * 1e-6, (unsigned long long)lc.rx_bytes,
               (unsigned long long)lc.tx_bytes, (unsigned long long)rx.flipped,
               (unsigned long long)rx.dropped, (unsigned long long)rx.garbage,
               (unsigned long long)rx.delays, (unsigned long long)tx.flipped,
               (unsigned long long)tx.dropped, (unsigned long long)tx.garbage,
               (unsigned long long)tx.delays, lc.hangups, clock.slipped_us() * 1e-6);
}

uint32_t random_boot_id() {
  uint32_t id = 0;
  while (id == 0)
    if (getrandom(&id, sizeof id, 0) != static_cast<ssize_t>(sizeof id)) id = ::getpid();
  return id;
}

// The main loop until SIGINT or SIGTERM: the device clock, the UART, the firmware's turn, the
// NMEA compass; then a wait for the host, the pty or the next sample.
void serve(const emu::EmuOptions& o, app::App& firmware, const physics::SimulatedBoard& board,
           emu::SpeedClock& clock, emu::LinkUart& uart, emu::NmeaCompass* compass) {
  // SIGINT/SIGTERM are blocked except inside ppoll(), so a signal can never slip in between the
  // check of g_stop and the wait.
  sigset_t block, during_wait;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  sigaddset(&block, SIGTERM);
  sigprocmask(SIG_BLOCK, &block, &during_wait);
  sigdelset(&during_wait, SIGINT);
  sigdelset(&during_wait, SIGTERM);

  CalStartPowerLoss cal_start_power_loss(o.faults.power_loss_cal_start, firmware);
  while (!g_stop) {
    clock.tick();
    uart.service(clock.wall_s());
    const bool busy = firmware.poll();
    cal_start_power_loss.check(firmware);
    uart.service(clock.wall_s());
    if (compass != nullptr) {
      // The mount's heading at the last sample (the compass does not move the physics' clock).
      const physics::BoardTruth& t = board.last_truth();
      compass->service(t.t_us, t.mount.heading * physics::kDegPerRad);
    }
    // Wait for the host, the pty draining, or the next sample (at most 2 ms of wall time):
    // the firmware takes every sample due at its scheduled device time, so waking late never
    // loses one. While calibration work is pending, only look (timeout 0).
    double wait_s = 0.0;
    if (!busy) {
      const double period = 1.0 / (firmware.sampler().rate_hz() * clock.speed());
      wait_s = std::fmin(period, 0.002);
      wait_s = std::fmin(wait_s, std::fmax(0.0, uart.next_deadline() - clock.wall_s()));
    }
    pollfd fd{uart.fd(), static_cast<short>(POLLIN | (uart.wants_write() ? POLLOUT : 0)), 0};
    const timespec ts{0, static_cast<long>(wait_s * 1e9)};
    ::ppoll(&fd, fd.fd >= 0 ? 1 : 0, &ts, &during_wait);
  }
}

int run(emu::EmuOptions& o) {
  emu::NvStore nv(o.nv);
  emu::Pty pty;
  pty.open();
  if (!o.link.empty()) {
    emu::point_link(o.link, pty.slave_path());
    g_links.push_back(o.link);
  }
  if (!o.truth.empty()) {
    const emu::BoardIdentity id{o.serial, o.rate_hz, o.speed};
    emu::write_atomic(o.truth, emu::truth_json(o.physics, o.seed, id).dump(2) + "\n");
  }

  // The App holds ~75 KB: heap here on the host, static storage on the board.
  auto board = std::make_unique<physics::SimulatedBoard>(o.physics, o.seed);
  emu::SpeedClock clock(o.speed);
  emu::LinkUart uart(pty, o.faults, o.seed, [&](const std::string& path) {
    if (!o.link.empty()) emu::point_link(o.link, path);
    std::fprintf(stderr, "ahrs-emu: link back up on %s\n", path.c_str());
  });
  if (o.faults.power_loss_store != 0) {
    nv.cut_power_at_store(o.faults.power_loss_store, [](uint32_t n, uint32_t wrote, uint32_t of) {
      std::fprintf(stderr, "ahrs-emu: power lost during store %u (%u of %u bytes written)\n", n,
                   wrote, of);
      remove_links();
      std::_Exit(kPowerLossExit);
    });
  }
  auto firmware = std::make_unique<app::App>(*board, clock, uart, nv, board.get(),
                                             o.serial.c_str(), random_boot_id());
  if (o.faults.wrong_result) firmware->set_result_hook(corrupt_result, nullptr);
  firmware->boot();
  if (!firmware->set_sample_rate(o.rate_hz))
    throw std::runtime_error("--rate " + std::to_string(o.rate_hz) + ": refused by the firmware");

  std::unique_ptr<emu::NmeaCompass> compass;
  if (!o.nmea_link.empty()) {
    const emu::NmeaSentence type = o.nmea_sentence == "HDG"   ? emu::NmeaSentence::hdg
                                   : o.nmea_sentence == "HDT" ? emu::NmeaSentence::hdt
                                                              : emu::NmeaSentence::hdm;
    compass = std::make_unique<emu::NmeaCompass>(o.nmea_link, type, o.nmea_rate_hz,
                                                 o.declination_deg);
    g_links.push_back(o.nmea_link);
  }

  // Ready: the path is the first line on stdout, once everything it leads to exists.
  std::printf("%s\n", pty.slave_path().c_str());
  std::fflush(stdout);

  serve(o, *firmware, *board, clock, uart, compass.get());
  print_summary(uart, clock);
  remove_links();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  emu::EmuOptions o;
  const int code = emu::parse_options(argc, argv, o);
  if (code >= 0) return code;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ahrs-emu: %s\n", e.what());
    remove_links();
    return 1;
  }
}
