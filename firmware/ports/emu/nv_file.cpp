#include "nv_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace ahrs::emu {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("NV file " + path + ": " + what);
}

std::string error_text() { return std::strerror(errno); }

bool write_all(int fd, const uint8_t* p, size_t n, off_t at) {
  while (n > 0) {
    const ssize_t w = ::pwrite(fd, p, n, at);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<size_t>(w);
    at += w;
  }
  return true;
}

// Creates an erased file of `size` bytes atomically: temporary file, fsync, rename.
void create_erased(const std::string& path, uint32_t size) {
  const std::string tmp = path + ".tmp" + std::to_string(getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail(path, "cannot create: " + error_text());
  const std::vector<uint8_t> erased(size, 0xFF);
  const bool ok = write_all(fd, erased.data(), erased.size(), 0) && ::fsync(fd) == 0;
  const std::string why = error_text();
  ::close(fd);
  if (!ok || ::rename(tmp.c_str(), path.c_str()) != 0) {
    ::unlink(tmp.c_str());
    fail(path, "cannot create: " + why);
  }
}

bool uniform_fill(const uint8_t* p, uint32_t n) {
  if (n == 0) return true;
  if (p[0] != 0xFF && p[0] != 0x00) return false;
  return std::all_of(p, p + n, [&](uint8_t b) { return b == p[0]; });
}

}  // namespace

NvStore::NvStore(const std::string& path, uint32_t size) : path_(path), size_(size) {
  if (path_.empty()) {
    memory_.assign(size_, 0xFF);
    return;
  }
  struct stat st {};
  if (::stat(path_.c_str(), &st) != 0) {
    if (errno != ENOENT) fail(path_, error_text());
    create_erased(path_, size_);
  } else if (!S_ISREG(st.st_mode)) {
    fail(path_, "not a regular file");
  } else if (st.st_size != static_cast<off_t>(size_)) {
    fail(path_, "has " + std::to_string(st.st_size) + " bytes, expected " +
                    std::to_string(size_) + " (not an ahrs-emu NV file?)");
  }
  fd_ = ::open(path_.c_str(), O_RDWR | O_CLOEXEC);
  if (fd_ < 0) fail(path_, "cannot open: " + error_text());
}

NvStore::~NvStore() {
  if (fd_ >= 0) ::close(fd_);
}

bool NvStore::read(uint32_t offset, uint8_t* buf, uint32_t n) {
  if (offset > size_ || n > size_ - offset) return false;
  if (fd_ < 0) {
    std::memcpy(buf, memory_.data() + offset, n);
    return true;
  }
  size_t done = 0;
  while (done < n) {
    const ssize_t r = ::pread(fd_, buf + done, n - done, offset + done);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    done += static_cast<size_t>(r);
  }
  return true;
}

bool NvStore::put(uint32_t offset, const uint8_t* buf, uint32_t n) {
  if (fd_ < 0) {
    std::memcpy(memory_.data() + offset, buf, n);
    return true;
  }
  return write_all(fd_, buf, n, offset) && ::fdatasync(fd_) == 0;
}

bool NvStore::write(uint32_t offset, const uint8_t* buf, uint32_t n) {
  if (offset > size_ || n > size_ - offset) return false;
  if (!uniform_fill(buf, n)) {
    ++stores_;
    if (cut_at_ != 0 && stores_ == cut_at_) {
      const uint32_t part = n / 2;
      const bool ok = put(offset, buf, part);
      on_power_loss_(stores_, ok ? part : 0, n);
      return false;  // not reached: the handler ends the process
    }
  }
  return put(offset, buf, n);
}

void NvStore::cut_power_at_store(uint32_t store_number,
                                 std::function<void(uint32_t, uint32_t, uint32_t)> handler) {
  cut_at_ = store_number;
  on_power_loss_ = std::move(handler);
}

}  // namespace ahrs::emu
