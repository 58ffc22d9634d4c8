// The AVX-512 engine's operations on whole registers (engine_avx512.cpp). Include only from a
// file compiled with -mavx512f.
#pragma once
#include <immintrin.h>

#include <cstdint>

namespace ahrs::fastga::detail {

using V = __m512;
using VI = __m512i;

inline V sqrt_v(V a) { return _mm512_mask_sqrt_ps(a, static_cast<__mmask16>(0xFFFF), a); }
inline V neg_v(V a) {  // a sign flip, as the scalar unary minus
  return _mm512_castsi512_ps(_mm512_xor_si512(_mm512_castps_si512(a),
                                              _mm512_set1_epi32(static_cast<int>(0x80000000u))));
}

// GCC 12's unmasked forms of these start from an "undefined" vector that trips
// -Wmaybe-uninitialized; the masked forms with every lane set are the same instructions.
inline constexpr __mmask16 kAll = 0xFFFF;
inline V max_v(V a, V b) { return _mm512_mask_max_ps(a, kAll, a, b); }
inline V min_v(V a, V b) { return _mm512_mask_min_ps(a, kAll, a, b); }

// The largest (smallest) of the lanes in `mask` of two registers; no NaN among them. The lanes
// left out count as -inf (+inf).
template <bool Max>
float reduce(V lo, V hi, uint32_t mask) {
  const V fill = _mm512_set1_ps(Max ? -__builtin_inff() : __builtin_inff());
  lo = _mm512_mask_blend_ps(static_cast<__mmask16>(mask), fill, lo);
  hi = _mm512_mask_blend_ps(static_cast<__mmask16>(mask >> 16), fill, hi);
  V v = Max ? max_v(lo, hi) : min_v(lo, hi);
  for (int k : {8, 4, 2, 1}) {
    const VI swap = _mm512_xor_si512(
        _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15),
        _mm512_set1_epi32(k));
    const V w = _mm512_permutex2var_ps(v, swap, v);
    v = Max ? max_v(v, w) : min_v(v, w);
  }
  return _mm512_cvtss_f32(v);
}

}  // namespace ahrs::fastga::detail
