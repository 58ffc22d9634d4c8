// ARM semihosting (ARM IHI 0092, "Semihosting for AArch32 and AArch64"): the image asks the
// debugger, here QEMU with -semihosting-config enable=on,target=native, to do I/O on the host.
// A call is `bkpt 0xAB` with the operation in r0 and a pointer to its argument block in r1; the
// result comes back in r0. Only the calls the port needs: the command line QEMU was given (the
// port's boot arguments), host files (the non-volatile memory), console text and exit.
// Every call stops the guest while the host works: none is made while the GA runs.
#pragma once
#include <cstdint>

namespace ahrs::port::semihost {

// Open modes of SYS_OPEN (ISO C fopen modes, in this order).
inline constexpr uint32_t kModeReadBinary = 1;         // "rb"
inline constexpr uint32_t kModeReadWriteBinary = 3;    // "r+b"

// The command line (QEMU: -semihosting-config arg=... joined by spaces), NUL-terminated.
// False when the host has none or it does not fit in cap bytes.
[[nodiscard]] bool command_line(char* buf, uint32_t cap);

// Host files. open returns a handle >= 0, or -1.
int open(const char* path, uint32_t mode);
void close(int handle);
[[nodiscard]] bool seek(int handle, uint32_t offset);
// Whole transfers only: false unless all n bytes moved.
[[nodiscard]] bool read(int handle, uint8_t* buf, uint32_t n);
[[nodiscard]] bool write(int handle, const uint8_t* buf, uint32_t n);
// Length of the file in bytes, or -1.
int32_t length(int handle);

// Text on QEMU's console (its stderr): NUL-terminated.
void print(const char* text);

// Ends the emulation: QEMU exits with status 0 (success) or 1.
[[noreturn]] void exit(bool success);

}  // namespace ahrs::port::semihost
