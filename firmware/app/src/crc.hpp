// CRC-32C (Castagnoli), the protocol's CRC, for NV slots and the dataset checksum.
// TEMPORARY: replaced by the protocol library's implementation as soon as it is committed.
#pragma once
#include <cstddef>
#include <cstdint>

namespace ahrs::app {

// Continues a CRC-32C: start with crc = 0, feed chunks in order.
inline uint32_t crc32c(uint32_t crc, const uint8_t* p, size_t n) {
  crc = ~crc;
  for (size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0x82F63B78u & (0u - (crc & 1u)));
  }
  return ~crc;
}

}  // namespace ahrs::app
