#include "ahrs/hostcal/atomic_file.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "ahrs/hostcal/error.hpp"

namespace ahrs::hostcal {
namespace {

// Writes, flushes and closes f; returns 0 or the first errno.
int write_all(std::FILE* f, std::string_view content, bool sync) {
  int err = 0;
  if (std::fwrite(content.data(), 1, content.size(), f) != content.size() || std::fflush(f) != 0)
    err = errno != 0 ? errno : EIO;
  if (err == 0 && sync && fsync(fileno(f)) != 0) err = errno;
  if (std::fclose(f) != 0 && err == 0) err = errno;
  return err;
}

}  // namespace

void write_file_atomic(const std::string& path, std::string_view content) {
  // A device or pipe (/dev/stdout, a FIFO) cannot be replaced by a rename: write it directly.
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (f == nullptr) throw UserError(path + ": cannot write: " + std::strerror(errno));
    if (const int err = write_all(f, content, false); err != 0)
      throw UserError(path + ": cannot write: " + std::strerror(err));
    return;
  }
  // Same directory as the target, so rename() is atomic (never across file systems); the pid
  // keeps two writers of the same file from sharing a temporary.
  const std::string tmp = path + ".tmp." + std::to_string(static_cast<long>(getpid()));
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) throw UserError(path + ": cannot write: " + std::strerror(errno));
  int err = write_all(f, content, true);
  if (err == 0 && std::rename(tmp.c_str(), path.c_str()) != 0) err = errno;
  if (err != 0) {
    std::remove(tmp.c_str());
    throw UserError(path + ": cannot write: " + std::strerror(err));
  }
}

}  // namespace ahrs::hostcal
