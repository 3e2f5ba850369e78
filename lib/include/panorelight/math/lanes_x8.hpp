// panorelight — small 8-lane AVX2 helpers shared by the CPU relighters' vectorised passes
// (pointlight.cpp, shadow_test.hpp, shadow_cube.cpp, vis_relight.cpp): each is the scalar code's
// operations in its order.
#pragma once
#include <immintrin.h>

namespace pano {

// glm::dot of vec3 lanes in its order, (x·x' + y·y') + z·z' (contracted into FMAs as the scalar
// code is: math/lanes.hpp).
inline __m256 dot_x8(const __m256 a[3], const __m256 b[3]) {
  return _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(a[0], b[0]), _mm256_mul_ps(a[1], b[1])),
                       _mm256_mul_ps(a[2], b[2]));
}

// A lane mask (all bits set in lane i where bit i of `bits` is set) from the low 8 bits.
inline __m256i lanes_of_bits(unsigned bits) {
  const __m256i lane_bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
  return _mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(int(bits)), lane_bit), lane_bit);
}
inline __m256i lanes_of_bits(__m256i bits) {
  const __m256i lane_bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
  return _mm256_cmpeq_epi32(_mm256_and_si256(bits, lane_bit), lane_bit);
}

}  // namespace pano
