// The Cortex-M4F image as a board for the daemon end-to-end harness (tests/daemon/harness.hpp):
// scripts/run-qemu --link as a child process, in the place ahrs-emu takes there, so ahrsd and
// ahrsctl are driven on the QEMU board exactly as on the emulator or a USB board.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "harness.hpp"

namespace qemu_test {

using daemon_test::Process;
using daemon_test::TempDir;

struct QemuOptions {
  std::string machine = "mps2-an386";  // run-qemu --machine
  std::string elf = AHRS_FIRMWARE_ELF;
  std::string serial = "MPS2-E2E";
  std::string nv;         // empty: a fresh erased memory, deleted by run-qemu at exit
  bool realtime = false;  // --realtime: idle device time follows the wall clock
  uint64_t seed = 1;      // sensor noise
  std::vector<std::string> extra;
};

// run-qemu on dir/<name> (the --link symlink); returns once the pty path is printed and the link
// points at it. Throws daemon_test::HarnessError, with run-qemu's messages, when it fails to boot.
class QemuBoard {
 public:
  QemuBoard(const TempDir& dir, const std::string& name, const QemuOptions& o);
  const std::string& link() const { return link_; }
  const std::string& pty() const { return pty_; }
  // SIGTERM (run-qemu quits QEMU through its monitor and removes the link) and wait: exit code.
  int stop();
  // Everything run-qemu wrote to stderr so far: its own errors and the image's console lines
  // ("ahrs-mps2: ..." or "ahrs-stm32: ...").
  std::string messages() const;
  // The last "stack high-water USED of SIZE bytes" line of the image, if any.
  std::optional<std::pair<uint32_t, uint32_t>> stack_high_water() const;

 private:
  std::string link_, pty_;
  std::unique_ptr<Process> proc_;
};

}  // namespace qemu_test
