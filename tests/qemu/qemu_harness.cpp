#include "qemu_harness.hpp"

#include <signal.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

namespace qemu_test {

using daemon_test::HarnessError;
using daemon_test::read_file;

namespace {
// run-qemu waits up to 20 s for QEMU's pty itself; a loaded machine gets a little more here.
constexpr double kStartTimeoutS = 30;
// run-qemu gives QEMU 10 s to quit before killing it.
constexpr double kStopTimeoutS = 20;
}  // namespace

QemuBoard::QemuBoard(const TempDir& dir, const std::string& name, const QemuOptions& o)
    : link_(dir / name) {
  std::vector<std::string> argv{AHRS_RUN_QEMU, "--machine", o.machine, "--elf", o.elf,
                                "--link", link_, "--serial", o.serial,
                                "--seed", std::to_string(o.seed)};
  if (!o.nv.empty()) argv.insert(argv.end(), {"--nv", o.nv});
  if (o.realtime) argv.push_back("--realtime");
  argv.insert(argv.end(), o.extra.begin(), o.extra.end());
  // A restarted board in the same test gets files of its own, so the first one's messages stay.
  static int n = 0;
  const std::string tag = name + ".qemu." + std::to_string(++n);
  proc_ = std::make_unique<Process>(argv, dir / (tag + ".out"), dir / (tag + ".err"));
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    const std::string out = read_file(proc_->out_path());
    const size_t nl = out.find('\n');
    if (nl != std::string::npos) {
      pty_ = out.substr(0, nl);
      break;
    }
    if (!proc_->running())
      throw HarnessError("run-qemu exited at start: " + read_file(proc_->err_path()));
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > kStartTimeoutS)
      throw HarnessError("run-qemu printed no pty path within 30 s: " + read_file(proc_->err_path()));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  // run-qemu points the link before it prints the path: a link elsewhere is a bug of run-qemu.
  std::error_code ec;
  if (std::filesystem::read_symlink(link_, ec).string() != pty_)
    throw HarnessError("run-qemu printed " + pty_ + " but " + link_ + " does not point at it");
}

int QemuBoard::stop() {
  proc_->signal(SIGTERM);
  return proc_->wait(kStopTimeoutS);
}

std::string QemuBoard::messages() const { return read_file(proc_->err_path()); }

std::optional<std::pair<uint32_t, uint32_t>> QemuBoard::stack_high_water() const {
  static const std::string kTag = ": stack high-water ";  // after either port's prefix
  const std::string text = messages();
  std::optional<std::pair<uint32_t, uint32_t>> last;
  for (size_t at = text.find(kTag); at != std::string::npos; at = text.find(kTag, at + kTag.size())) {
    unsigned used = 0, size = 0;
    if (std::sscanf(text.c_str() + at + kTag.size(), "%u of %u bytes", &used, &size) == 2)
      last = std::make_pair(uint32_t{used}, uint32_t{size});
  }
  return last;
}

}  // namespace qemu_test
