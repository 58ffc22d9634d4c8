// PCG32 (XSH-RR 64/32, M. O'Neill): the GA's own seeded generator. std:: distributions are not
// used anywhere in the GA because their output differs between standard libraries; every
// conversion below is exact, so the same seed gives the same numbers on every platform.
#pragma once
#include <cstdint>

namespace ahrs::core {

class Pcg32 {
 public:
  // Same seeding as the reference pcg32_srandom_r(initstate, initseq).
  constexpr Pcg32(uint64_t initstate, uint64_t initseq) : state_(0), inc_((initseq << 1u) | 1u) {
    next();
    state_ += initstate;
    next();
  }

  constexpr uint32_t next() {
    const uint64_t old = state_;
    state_ = old * kMultiplier + inc_;
    return output(old);
  }

  // Two numbers, exactly next() then next(). The state after them, A²·s + (A + 1)·inc, does not
  // wait for the one in between, which halves the serial chain of multiplies (the host's engine
  // draws in pairs; the board does not use this).
  constexpr void next_pair(uint32_t& first, uint32_t& second) {
    const uint64_t old = state_;
    const uint64_t mid = old * kMultiplier + inc_;
    state_ = old * (kMultiplier * kMultiplier) + inc_ * (kMultiplier + 1u);
    first = output(old);
    second = output(mid);
  }

  // Uniform integer in [0, bound), bound > 0, without bias: Lemire's multiply-and-shift with
  // rejection. The division happens only in the rare case that needs it (no divide per draw).
  constexpr uint32_t below(uint32_t bound) {
    uint64_t m = static_cast<uint64_t>(next()) * bound;
    uint32_t low = static_cast<uint32_t>(m);
    if (low < bound) {
      const uint32_t threshold = (0u - bound) % bound;
      while (low < threshold) {
        m = static_cast<uint64_t>(next()) * bound;
        low = static_cast<uint32_t>(m);
      }
    }
    return static_cast<uint32_t>(m >> 32);
  }

  // Uniform float in [0, 1) on a 2^-24 grid. The top 24 bits convert to float exactly.
  constexpr float unit() { return static_cast<float>(next() >> 8) * 0x1.0p-24f; }

  // Uniform float in [-1, 1) on a 2^-23 grid; exact for the same reason.
  constexpr float symmetric() { return symmetric_of(next()); }
  // The same from a number already drawn (the host's engine draws ahead).
  static constexpr float symmetric_of(uint32_t r) {
    return static_cast<float>(r >> 8) * 0x1.0p-23f - 1.0f;
  }

 private:
  static constexpr uint64_t kMultiplier = 6364136223846793005ULL;
  // XSH-RR: the output permutation of the state before the step.
  static constexpr uint32_t output(uint64_t old) {
    const uint32_t xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
    const uint32_t rot = static_cast<uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((0u - rot) & 31u));
  }

  uint64_t state_;
  uint64_t inc_;
};

// Uniform integer in [0, bound) from 16 random bits, 1 <= bound <= 65536, without bias: Lemire's
// multiply-and-shift on 16 bits; a rejected value is replaced by the top half of a fresh draw.
// In this header because the host's fast engine (daemon/fastga) must consume the stream exactly
// as the GA does.
constexpr uint32_t below16(Pcg32& rng, uint32_t r16, uint32_t bound) {
  uint32_t m = r16 * bound;
  uint32_t low = m & 0xFFFFu;
  if (low < bound) [[unlikely]] {
    const uint32_t threshold = (65536u - bound) % bound;
    while (low < threshold) {
      m = (rng.next() >> 16) * bound;
      low = m & 0xFFFFu;
    }
  }
  return m >> 16;
}

}  // namespace ahrs::core
