// The Cortex-M4F image under QEMU as a child process: scripts/run-qemu, whose first stdout line
// is the pty path. Host code for bench/onboard and tests/qemu.
#pragma once
#include <sys/types.h>

#include <csignal>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ahrs/error.hpp"

namespace onboard {

// Where things are: the run-qemu script and the firmware image (defaults from the build).
struct QemuPaths {
  std::string run_qemu;  // scripts/run-qemu
  std::string elf;       // firmware.elf of the cross build
  std::string machine = "mps2-an386";  // run-qemu --machine
};

class QemuBoard {
 public:
  // Starts run-qemu --elf <elf> plus args and waits up to 30 s for the pty path. Throws
  // ahrs::Error (io) with run-qemu's messages when it does not come up.
  QemuBoard(const QemuPaths& paths, const std::vector<std::string>& args);
  // Stops QEMU if it still runs (SIGTERM, then SIGKILL after 10 s): a failing test never leaves
  // an emulator behind.
  ~QemuBoard();
  QemuBoard(const QemuBoard&) = delete;
  QemuBoard& operator=(const QemuBoard&) = delete;

  const std::string& pty() const { return pty_; }
  pid_t pid() const { return pid_; }

  // Sends sig (SIGTERM by default) and waits up to timeout_s: run-qemu's exit status (>= 0) or
  // -signal. Kills it and throws on timeout.
  int stop(double timeout_s = 15.0, int sig = SIGTERM);
  // True while run-qemu runs.
  bool running();

  // Everything run-qemu wrote on stderr so far (QEMU's and the image's messages).
  std::string messages() const;
  // Waits up to timeout_s until messages() contains text.
  bool wait_for_message(const std::string& text, double timeout_s) const;
  // The image's last reported stack high-water mark in bytes, and the stack size
  // ("ahrs-mps2: stack high-water N of M bytes", or ahrs-stm32:), when it reported one.
  std::optional<std::pair<uint32_t, uint32_t>> stack_high_water() const;

 private:
  int reap(int status);

  pid_t pid_ = -1;
  bool exited_ = false;
  int exit_code_ = 0;
  std::string pty_;
  std::string err_path_;
};

}  // namespace onboard
