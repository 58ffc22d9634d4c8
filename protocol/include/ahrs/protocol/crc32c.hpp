// CRC-32C (Castagnoli), catalogue name CRC-32/ISCSI: polynomial 0x1EDC6F41 (reflected
// 0x82F63B78), init 0xFFFFFFFF, input and output reflected, xorout 0xFFFFFFFF, check value
// 0xE3069283 for the nine ASCII bytes "123456789".
//
// Chosen over CRC-16 because at the link fault rates tested (1 flip and 1 drop per 1000 bytes)
// a 16-bit check would let about two corrupted frames per million through; a 32-bit one lets
// through about one in four billion. Table-driven, one byte per step with a 1 KB table in flash:
// 7 instructions per byte, about 10 cycles on a Cortex-M4 (a 48 KB dataset in about 3 ms at
// 168 MHz, and the board extends it sample by sample while collecting); ~120 MB/s on a PC.
#pragma once
#include <cstddef>
#include <cstdint>

namespace ahrs::protocol {

inline constexpr uint32_t kCrc32cCheck = 0xE3069283u;  // crc32c("123456789")

// CRC of n bytes. To checksum data in pieces, pass the CRC of what came before as `previous`
// (0 for the first piece): crc32c(b, nb, crc32c(a, na)) == crc32c(a ++ b).
[[nodiscard]] uint32_t crc32c(const uint8_t* data, size_t n, uint32_t previous = 0);

// Extends a dataset CRC by one sample written as the protocol's 12-byte little-endian record
// int16 mag[3], acc[3] (PROTOCOL.md "Dataset"), whatever the host's byte order or struct layout.
[[nodiscard]] uint32_t crc32c_sample(uint32_t previous, const int16_t mag[3], const int16_t acc[3]);

}  // namespace ahrs::protocol
