#include "ahrs/hostcal/atomic_file.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "ahrs/error.hpp"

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

constexpr std::string_view kMark = ".tmp.";
constexpr size_t kMaxPidDigits = 9;

}  // namespace

std::string temporary_of(const std::string& path, long pid) {
  return path + std::string(kMark) + std::to_string(pid);
}

std::optional<Temporary> parse_temporary(std::string_view name) {
  const size_t at = name.rfind(kMark);
  if (at == std::string_view::npos || at == 0) return std::nullopt;
  const std::string_view digits = name.substr(at + kMark.size());
  if (digits.empty() || digits.size() > kMaxPidDigits ||
      digits.find_first_not_of("0123456789") != std::string_view::npos)
    return std::nullopt;
  long pid = 0;
  for (const char c : digits) pid = pid * 10 + (c - '0');
  if (pid <= 0) return std::nullopt;
  return Temporary{std::string(name.substr(0, at)), pid};
}

void write_file_atomic(const std::string& path, std::string_view content) {
  // A device or pipe (/dev/stdout, a FIFO) cannot be replaced by a rename: write it directly.
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (f == nullptr) throw Error(Fault::io, path + ": cannot write: " + std::strerror(errno));
    if (const int err = write_all(f, content, false); err != 0)
      throw Error(Fault::io, path + ": cannot write: " + std::strerror(err));
    return;
  }
  const std::string tmp = temporary_of(path, static_cast<long>(getpid()));
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) throw Error(Fault::io, path + ": cannot write: " + std::strerror(errno));
  int err = write_all(f, content, true);
  if (err == 0 && std::rename(tmp.c_str(), path.c_str()) != 0) err = errno;
  if (err != 0) {
    std::remove(tmp.c_str());
    throw Error(Fault::io, path + ": cannot write: " + std::strerror(err));
  }
}

}  // namespace ahrs::hostcal
