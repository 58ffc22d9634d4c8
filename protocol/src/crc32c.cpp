#include "ahrs/protocol/crc32c.hpp"

namespace ahrs::protocol {
namespace {

constexpr uint32_t kPolyReflected = 0x82F63B78u;

struct Table {
  uint32_t v[256];
};

// Built by the compiler: the table is const data in flash on the board, no start-up cost.
constexpr Table make_table() {
  Table t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) != 0 ? (c >> 1) ^ kPolyReflected : c >> 1;
    t.v[i] = c;
  }
  return t;
}

constexpr Table kTable = make_table();

}  // namespace

uint32_t crc32c(const uint8_t* data, size_t n, uint32_t previous) {
  uint32_t c = ~previous;
  for (size_t i = 0; i < n; ++i) c = kTable.v[(c ^ data[i]) & 0xffu] ^ (c >> 8);
  return ~c;
}

uint32_t crc32c_sample(uint32_t previous, const int16_t mag[3], const int16_t acc[3]) {
  uint8_t b[12];
  for (int i = 0; i < 3; ++i) {
    const uint16_t m = static_cast<uint16_t>(mag[i]);
    const uint16_t a = static_cast<uint16_t>(acc[i]);
    b[2 * i] = static_cast<uint8_t>(m);
    b[2 * i + 1] = static_cast<uint8_t>(m >> 8);
    b[6 + 2 * i] = static_cast<uint8_t>(a);
    b[6 + 2 * i + 1] = static_cast<uint8_t>(a >> 8);
  }
  return crc32c(b, sizeof b, previous);
}

}  // namespace ahrs::protocol
