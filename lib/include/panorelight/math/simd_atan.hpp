// panorelight — an 8-wide AVX2 atan2 for the per-pixel light directions of the CPU relighters.
//
// Cephes' atanf (S. L. Moshier, Cephes Math Library 2.2, atanf.c): the argument reduced to
// [0, 1] by swapping |y| and |x|, then to [−tan(π/8), tan(π/8)] by (a − 1)/(a + 1) with π/4
// added back, and the odd degree-9 polynomial
//   atan(a) ≈ a + a·z·(((8.05374449538e-2·z − 1.38776856032e-1)·z + 1.99777106478e-1)·z
//             − 3.33329491539e-1),  z = a²,
// then the octant restored. Range and signs as std::atan2 for finite arguments: (−π, π],
// atan2(0, 0) = 0, atan2(±0, x < 0) = +π (the sign of a zero y is ignored). Measured against
// std::atan2 in double (tests/test_cpca_relight.cpp): ≤ 2.7e-7 rad.
#pragma once
#include <immintrin.h>

#include <numbers>

namespace pano {

inline __m256 atan2_8(__m256 y, __m256 x) {
  const __m256 sign = _mm256_set1_ps(-0.0f);
  const __m256 ax = _mm256_andnot_ps(sign, x), ay = _mm256_andnot_ps(sign, y);
  const __m256 swap = _mm256_cmp_ps(ay, ax, _CMP_GT_OQ);
  const __m256 num = _mm256_blendv_ps(ay, ax, swap), den = _mm256_blendv_ps(ax, ay, swap);
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
  // a in [0, 1]; 0 when both are 0.
  __m256 a = _mm256_blendv_ps(_mm256_div_ps(num, den), zero, _mm256_cmp_ps(den, zero, _CMP_EQ_OQ));
  const __m256 big = _mm256_cmp_ps(a, _mm256_set1_ps(0.4142135623730950f), _CMP_GT_OQ);
  a = _mm256_blendv_ps(a, _mm256_div_ps(_mm256_sub_ps(a, one), _mm256_add_ps(a, one)), big);
  const __m256 off = _mm256_and_ps(big, _mm256_set1_ps(std::numbers::pi_v<float> / 4));
  const __m256 z = _mm256_mul_ps(a, a);
  __m256 p =
      _mm256_fmadd_ps(_mm256_set1_ps(8.05374449538e-2f), z, _mm256_set1_ps(-1.38776856032e-1f));
  p = _mm256_fmadd_ps(p, z, _mm256_set1_ps(1.99777106478e-1f));
  p = _mm256_fmadd_ps(p, z, _mm256_set1_ps(-3.33329491539e-1f));
  __m256 r = _mm256_add_ps(off, _mm256_fmadd_ps(_mm256_mul_ps(p, z), a, a));
  r = _mm256_blendv_ps(r, _mm256_sub_ps(_mm256_set1_ps(std::numbers::pi_v<float> / 2), r), swap);
  r = _mm256_blendv_ps(r, _mm256_sub_ps(_mm256_set1_ps(std::numbers::pi_v<float>), r),
                       _mm256_cmp_ps(x, zero, _CMP_LT_OQ));
  return _mm256_blendv_ps(r, _mm256_sub_ps(zero, r), _mm256_cmp_ps(y, zero, _CMP_LT_OQ));
}

}  // namespace pano
