// Compiled with -mavx2 -mfma; called only after a runtime check (fastga.cpp).
#include <immintrin.h>

#include "lanes.hpp"

namespace ahrs::fastga::detail {
namespace {
struct Avx2 {
  using V = __m256;
  static constexpr int N = 8;
  static V broadcast(float x) { return _mm256_set1_ps(x); }
  static V load(const float* p) { return _mm256_loadu_ps(p); }
  static void store(float* p, V v) { _mm256_storeu_ps(p, v); }
  static V mul(V a, V b) { return _mm256_mul_ps(a, b); }
  static V sub(V a, V b) { return _mm256_sub_ps(a, b); }
  static V add(V a, V b) { return _mm256_add_ps(a, b); }
  static V div(V a, V b) { return _mm256_div_ps(a, b); }
  static V fma(V a, V b, V c) { return _mm256_fmadd_ps(a, b, c); }
  static V neg(V a) { return _mm256_xor_ps(a, _mm256_set1_ps(-0.0f)); }  // a sign flip
  static V sqrt(V a) { return _mm256_sqrt_ps(a); }
};
}  // namespace

void eval_avx2(const core::Genes* pop, uint32_t np, const core::Vec3f* x, const core::Vec3f* g,
               uint32_t nx, core::Accum* acc) {
  evaluate_lanes<Avx2>(pop, np, x, g, nx, acc);
}

}  // namespace ahrs::fastga::detail
