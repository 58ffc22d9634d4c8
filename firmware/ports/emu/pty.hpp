// The emulator's end of the serial line: a pseudo-terminal pair whose slave is what the host
// opens (as it would /dev/ttyUSB0).
//
// The emulator keeps its own descriptor of the slave open for the pty's whole life. That way the
// host can close and reopen the slave at will: the master never sees a hang-up (EIO), and the
// raw mode set here stays in place for the next open. Bytes the board sends while no host
// listens wait in the tty buffer, as they would in a USB-serial adapter, and the host's decoder
// resynchronises on them.
#pragma once
#include <string>

namespace ahrs::emu {

class Pty {
 public:
  Pty() = default;
  ~Pty() { close(); }
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;

  // Opens a new pair: master non-blocking, slave in raw mode (8 bits, no echo, no line
  // discipline, no flow control). Throws std::runtime_error naming the failing call.
  void open();
  // Closes both ends: the host sees a hang-up.
  void close();

  bool is_open() const { return master_ >= 0; }
  int master_fd() const { return master_; }
  const std::string& slave_path() const { return path_; }

 private:
  int master_ = -1;
  int slave_ = -1;
  std::string path_;
};

// A symlink PATH -> target, replaced atomically (temporary link and rename) so a host opening
// PATH never finds it missing while it is being repointed. Throws std::runtime_error.
void point_link(const std::string& link, const std::string& target);

}  // namespace ahrs::emu
