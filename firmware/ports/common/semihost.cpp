#include "semihost.hpp"

#include <string.h>

namespace ahrs::port::semihost {
namespace {

// Operation numbers (ARM IHI 0092, table 5-1).
constexpr uint32_t kSysOpen = 0x01;
constexpr uint32_t kSysClose = 0x02;
constexpr uint32_t kSysWrite0 = 0x04;
constexpr uint32_t kSysWrite = 0x05;
constexpr uint32_t kSysRead = 0x06;
constexpr uint32_t kSysSeek = 0x0A;
constexpr uint32_t kSysFlen = 0x0C;
constexpr uint32_t kSysGetCmdline = 0x15;
constexpr uint32_t kSysExit = 0x18;
// SYS_EXIT reasons: QEMU exits 0 for ApplicationExit and 1 for any other.
constexpr uint32_t kAdpStoppedApplicationExit = 0x20026;
constexpr uint32_t kAdpStoppedRunTimeErrorUnknown = 0x20023;

// The host reads and writes memory through the pointer in r1, hence the "memory" clobber.
int32_t call(uint32_t op, const void* args) {
  register uint32_t r0 asm("r0") = op;
  register const void* r1 asm("r1") = args;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return static_cast<int32_t>(r0);
}

}  // namespace

bool command_line(char* buf, uint32_t cap) {
  if (cap < 2) return false;
  uint32_t block[2] = {reinterpret_cast<uint32_t>(buf), cap};
  if (call(kSysGetCmdline, block) != 0) return false;
  // On success block[1] holds the length without the terminator the host wrote.
  if (block[1] >= cap) return false;
  buf[block[1]] = '\0';
  return true;
}

int open(const char* path, uint32_t mode) {
  const uint32_t block[3] = {reinterpret_cast<uint32_t>(path), mode,
                             static_cast<uint32_t>(strlen(path))};
  return call(kSysOpen, block);
}

void close(int handle) {
  const uint32_t block[1] = {static_cast<uint32_t>(handle)};
  (void)call(kSysClose, block);
}

bool seek(int handle, uint32_t offset) {
  const uint32_t block[2] = {static_cast<uint32_t>(handle), offset};
  return call(kSysSeek, block) == 0;
}

// SYS_READ and SYS_WRITE return the number of bytes NOT transferred.
bool read(int handle, uint8_t* buf, uint32_t n) {
  const uint32_t block[3] = {static_cast<uint32_t>(handle), reinterpret_cast<uint32_t>(buf), n};
  return call(kSysRead, block) == 0;
}

bool write(int handle, const uint8_t* buf, uint32_t n) {
  const uint32_t block[3] = {static_cast<uint32_t>(handle), reinterpret_cast<uint32_t>(buf), n};
  return call(kSysWrite, block) == 0;
}

int32_t length(int handle) {
  const uint32_t block[1] = {static_cast<uint32_t>(handle)};
  return call(kSysFlen, block);
}

void print(const char* text) { (void)call(kSysWrite0, text); }

void exit(bool success) {
  // AArch32 SYS_EXIT takes the reason itself in r1, not a block.
  const uint32_t reason = success ? kAdpStoppedApplicationExit : kAdpStoppedRunTimeErrorUnknown;
  (void)call(kSysExit, reinterpret_cast<const void*>(reason));
  for (;;) {
  }
}

}  // namespace ahrs::port::semihost
