// panorelight — a direction's face, face coordinates and texel in the near-field shadow cube
// (pointlight.hpp), one at a time and 8 at a time (AVX2). The 8-wide functions do the scalar
// ones' single-precision operations in the same order, every branch computed on all lanes and
// selected per lane (and contracted into FMAs alike: math/lanes.hpp), so they give the same
// texel bit for bit; tests/test_pointlight.cpp holds them to it. The GL shader (nearfield_gl.cpp)
// states the same rules.
//
// Faces: 2a + (d[a] < 0) for the major axis a (ties: x, then y, then z); on face f the
// coordinates are (d[a1], d[a2]) / |d[a]| with (a1, a2) = (y, z), (x, z), (x, y) for a = x, y, z;
// texel i = clamp(floor((u + 1) · 0.5 · R), 0, R − 1), index (f·R + j)·R + i.
#pragma once
#include <immintrin.h>

#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace pano {

inline int face_of(const glm::vec3& d) {
  const float ax = std::fabs(d.x), ay = std::fabs(d.y), az = std::fabs(d.z);
  const int a = ax >= ay && ax >= az ? 0 : (ay >= az ? 1 : 2);
  return 2 * a + (d[a] < 0.0f ? 1 : 0);
}

// False (u, v untouched) where d is too close to the face's plane (or zero) to project.
inline bool face_uv(const glm::vec3& d, int f, float& u, float& v) {
  const int a = f / 2;
  const float m = (f & 1) ? -d[a] : d[a];
  if (!(m > 1e-6f * (std::fabs(d.x) + std::fabs(d.y) + std::fabs(d.z)))) return false;
  const int a1 = a == 0 ? 1 : 0, a2 = a == 2 ? 1 : 2;
  u = d[a1] / m;
  v = d[a2] / m;
  return true;
}

// A face coordinate's texel index in a face of size R.
inline uint16_t face_texel(float w, int R) {
  return uint16_t(std::clamp(int(std::floor((w + 1.0f) * 0.5f * float(R))), 0, R - 1));
}

// The texel of direction d in a cube of faces R x R (coordinates 0, 0 where face_uv fails), its
// rows `pitch` ≥ R texels apart: texel (i, j) of face f at (f·R + j)·pitch + i.
inline size_t cube_texel(const glm::vec3& d, int R, int pitch) {
  const int f = face_of(d);
  float u = 0, v = 0;
  face_uv(d, f, u, v);
  return (size_t(f) * size_t(R) + face_texel(v, R)) * size_t(pitch) + face_texel(u, R);
}
inline size_t cube_texel(const glm::vec3& d, int R) {
  return cube_texel(d, R, R);
}

// Eight consecutive vec3s (24 packed floats) as x, y and z lanes.
inline void load_vec3x8(const glm::vec3* p, __m256 out[3]) {
  static_assert(sizeof(glm::vec3) == 12, "vec3: 3 packed floats");
  const float* f = &p[0].x;
  auto pair = [f](int lo, int hi) {
    return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(f + lo)), _mm_loadu_ps(f + hi),
                                1);
  };
  const __m256 m03 = pair(0, 12), m14 = pair(4, 16), m25 = pair(8, 20);
  const __m256 xy = _mm256_shuffle_ps(m14, m25, _MM_SHUFFLE(2, 1, 3, 2));
  const __m256 yz = _mm256_shuffle_ps(m03, m14, _MM_SHUFFLE(1, 0, 2, 1));
  out[0] = _mm256_shuffle_ps(m03, xy, _MM_SHUFFLE(2, 0, 3, 0));
  out[1] = _mm256_shuffle_ps(yz, xy, _MM_SHUFFLE(3, 1, 2, 0));
  out[2] = _mm256_shuffle_ps(yz, m25, _MM_SHUFFLE(3, 0, 3, 1));
}

// face_of and face_uv of 8 directions (x, y, z lanes): the face, the coordinates (0, 0 where
// face_uv fails), whether face_uv succeeded (a lane of set bits) and m, the major axis'
// coordinate on its face (|d[a]|; face_uv divides by it).
struct CubeFaceX8 {
  __m256i f;
  __m256 u, v, ok, m;
};
inline CubeFaceX8 cube_face_x8(const __m256 d[3]) {
  const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7FFFFFFF));
  const __m256 zero = _mm256_setzero_ps();
  auto ge = [](__m256 a, __m256 b) { return _mm256_cmp_ps(a, b, _CMP_GE_OQ); };
  auto sel = [](__m256 mask, __m256 yes, __m256 no) { return _mm256_blendv_ps(no, yes, mask); };
  const __m256 ax = _mm256_and_ps(d[0], abs_mask), ay = _mm256_and_ps(d[1], abs_mask),
               az = _mm256_and_ps(d[2], abs_mask);
  // face_of: the major axis (ties x, y, z) and its sign.
  const __m256 is_x = _mm256_and_ps(ge(ax, ay), ge(ax, az));
  const __m256 is_y = _mm256_andnot_ps(is_x, ge(ay, az));
  const __m256 is_z =
      _mm256_andnot_ps(_mm256_or_ps(is_x, is_y), _mm256_cmp_ps(zero, zero, _CMP_EQ_OQ));
  const __m256 major = sel(is_x, d[0], sel(is_y, d[1], d[2]));
  const __m256 neg = _mm256_cmp_ps(major, zero, _CMP_LT_OQ);
  const __m256i axis2 =
      _mm256_or_si256(_mm256_and_si256(_mm256_castps_si256(is_y), _mm256_set1_epi32(2)),
                      _mm256_and_si256(_mm256_castps_si256(is_z), _mm256_set1_epi32(4)));
  // face_uv: m = ±d[a] (−d[a] on the negative face), the other two axes over it.
  const __m256 m = sel(neg, _mm256_sub_ps(zero, major), major);
  CubeFaceX8 r;
  r.m = m;
  r.f = _mm256_sub_epi32(axis2, _mm256_castps_si256(neg));  // 2a + 1 where negative
  r.ok = _mm256_cmp_ps(
      m, _mm256_mul_ps(_mm256_set1_ps(1e-6f), _mm256_add_ps(_mm256_add_ps(ax, ay), az)),
      _CMP_GT_OQ);
  r.u = _mm256_and_ps(r.ok, _mm256_div_ps(sel(is_x, d[1], d[0]), m));
  r.v = _mm256_and_ps(r.ok, _mm256_div_ps(sel(is_z, d[1], d[2]), m));
  return r;
}

// face_texel of 8 coordinates.
inline __m256i face_texel_x8(__m256 w, int R) {
  const __m256 t = _mm256_floor_ps(
      _mm256_mul_ps(_mm256_mul_ps(_mm256_add_ps(w, _mm256_set1_ps(1.0f)), _mm256_set1_ps(0.5f)),
                    _mm256_set1_ps(float(R))));
  return _mm256_min_epi32(_mm256_max_epi32(_mm256_cvttps_epi32(t), _mm256_setzero_si256()),
                          _mm256_set1_epi32(R - 1));
}

// cube_texel's index from a face and its texel column and row, 8 at a time (a cube of fewer
// than 2^31 texels).
inline __m256i cube_index_x8(__m256i f, __m256i tu, __m256i tv, int R, int pitch) {
  return _mm256_add_epi32(
      _mm256_mullo_epi32(_mm256_add_epi32(_mm256_mullo_epi32(f, _mm256_set1_epi32(R)), tv),
                         _mm256_set1_epi32(pitch)),
      tu);
}
// cube_texel's index of a face and coordinates, 8 at a time.
inline __m256i cube_texel_x8(const CubeFaceX8& c, int R, int pitch) {
  return cube_index_x8(c.f, face_texel_x8(c.u, R), face_texel_x8(c.v, R), R, pitch);
}
inline __m256i cube_texel_x8(const __m256 d[3], int R, int pitch) {
  return cube_texel_x8(cube_face_x8(d), R, pitch);
}
inline __m256i cube_texel_x8(const __m256 d[3], int R) {
  return cube_texel_x8(d, R, R);
}

}  // namespace pano
