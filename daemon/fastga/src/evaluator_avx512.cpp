// Compiled with -mavx512f; called only after a runtime check (fastga.cpp).
#include <immintrin.h>

#include "lanes.hpp"

namespace ahrs::fastga::detail {
namespace {
struct Avx512 {
  using V = __m512;
  static constexpr int N = 16;
  static V broadcast(float x) { return _mm512_set1_ps(x); }
  static V load(const float* p) { return _mm512_loadu_ps(p); }
  static void store(float* p, V v) { _mm512_storeu_ps(p, v); }
  static V mul(V a, V b) { return _mm512_mul_ps(a, b); }
  static V sub(V a, V b) { return _mm512_sub_ps(a, b); }
  static V add(V a, V b) { return _mm512_add_ps(a, b); }
  static V div(V a, V b) { return _mm512_div_ps(a, b); }
  static V fma(V a, V b, V c) { return _mm512_fmadd_ps(a, b, c); }
  static V neg(V a) {  // a sign flip, as the scalar unary minus
    return _mm512_castsi512_ps(
        _mm512_xor_si512(_mm512_castps_si512(a), _mm512_set1_epi32(static_cast<int>(0x80000000u))));
  }
  // The masked form with every lane set: GCC 12's _mm512_sqrt_ps starts from an "undefined"
  // vector that trips -Wmaybe-uninitialized.
  static V sqrt(V a) { return _mm512_mask_sqrt_ps(a, static_cast<__mmask16>(0xFFFF), a); }
};
}  // namespace

void eval_avx512(const core::Genes* pop, uint32_t np, const core::Vec3f* x, const core::Vec3f* g,
                 uint32_t nx, core::Accum* acc) {
  evaluate_lanes<Avx512>(pop, np, x, g, nx, acc);
}

}  // namespace ahrs::fastga::detail
