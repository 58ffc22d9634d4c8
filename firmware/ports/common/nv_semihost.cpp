#include "nv_semihost.hpp"

#include "semihost.hpp"

namespace ahrs::port {

SemihostNv::OpenResult SemihostNv::open(const char* path) {
  const int h = semihost::open(path, semihost::kModeReadWriteBinary);
  if (h < 0) return OpenResult::cannot_open;
  if (semihost::length(h) != static_cast<int32_t>(kNvBytes)) {
    semihost::close(h);
    return OpenResult::wrong_size;
  }
  handle_ = h;
  return OpenResult::ok;
}

bool SemihostNv::read(uint32_t offset, uint8_t* buf, uint32_t n) {
  if (!in_range(offset, n)) return false;
  if (n == 0) return true;
  return semihost::seek(handle_, offset) && semihost::read(handle_, buf, n);
}

bool SemihostNv::write(uint32_t offset, const uint8_t* buf, uint32_t n) {
  if (!in_range(offset, n)) return false;
  if (n == 0) return true;
  return semihost::seek(handle_, offset) && semihost::write(handle_, buf, n);
}

}  // namespace ahrs::port
