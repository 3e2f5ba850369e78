// panorelight — the near-field model's shadow tests against a drawn shadow map
// (nearfield_cube.hpp), one receiver at a time and 8 at a time (AVX2: the scalar tests'
// single-precision operations in their order, every branch on all lanes), private to
// lib/src/relight.
#pragma once
#include <immintrin.h>

#include <glm/geometric.hpp>

#include "nearfield_cube.hpp"
#include "panorelight/math/lanes.hpp"
#include "panorelight/math/lanes_x8.hpp"

namespace pano::nearfield {

// The shadow test's arithmetic, one body over the lane type (math/lanes.hpp) for the scalar
// and the 8-wide tests below: an occluder point y over a receiver at x (geometric normal ng,
// at `dist` from the light) whose texel holds `depth` leaves the receiver lit where y lies in
// its tangent plane (2% of their distance plus slack and extra: a plane does not shadow
// itself) or is no nearer than dist less 1e-3·dist + slack + extra.
template <class T>
PANO_KERNEL Mask<T> occluder_leaves_lit(const Vec3<T>& x, const Vec3<T>& ng, const Vec3<T>& y,
                                        T depth, T dist, T slack, T extra) {
  const Vec3<T> xy = y - x;
  const Mask<T> tangent = abs(dot(ng, xy)) <= T(0.02f) * sqrt(dot(xy, xy)) + slack + extra;
  return tangent | (depth >= dist * T(1.0f - 1e-3f) - slack - extra);
}

// The slack of a receiver at x: two of its own pixel footprints seen from the eye e, a
// panorama W pixels around (the shadow map samples the occluders at the panorama's pixels).
template <class T>
PANO_KERNEL T footprint_slack(const Vec3<T>& x, const glm::vec3& e, int W) {
  const Vec3<T> xe = x - Vec3<T>(e);
  return T(2.0f) * (sqrt(dot(xe, xe)) * T(6.2831853f) / T(float(W)));
}

// Whether the entry `id` of texel t (the nearest occluder over it) leaves a receiver at x with
// geometric normal ng, at distance dist from the light, lit: its point lies in the receiver's
// tangent plane (2% of their distance plus `slack`: a plane does not shadow itself), or it is
// no nearer than dist less 1e-3·dist + slack (+ the box's half-size for a hidden sample).
// A directional light's occluder that faces away from it (N_g·L < 0) is lit from its other
// side: a shell between the light and the receiver, with no tangent-plane or neighbourhood
// slack (a wall just under a ceiling is in the ceiling's shadow, not on its concave corner).
inline bool back_facing(const PointLightMaps& m, const PointLightRelighter::Cube& c, uint32_t q) {
  if (!c.ortho) return false;
  const glm::vec3& n = (q & kSampleBit) ? m.indirect->ls_ng[q & ~kSampleBit] : m.ng[q];
  return glm::dot(n, c.L) < 0.0f;
}

// Fetches the point of texel entry `id` (a quad's pixel or a hidden sample) toward the cache.
inline void prefetch_occluder(const PointLightMaps& m, uint32_t id) {
  if (id == kNoQuad) return;
  if (id & kSampleBit)
    __builtin_prefetch(&m.indirect->ls_org[id & ~kSampleBit]);
  else
    __builtin_prefetch(&m.pos[id]);
}

inline bool entry_leaves_lit(const PointLightMaps& m, const PointLightRelighter::Cube& c, size_t t,
                             const glm::vec3& x, const glm::vec3& ng, float dist, float slack) {
  const uint32_t q = c.texels[t].id;
  if (q == kNoQuad) return true;
  const bool sample = (q & kSampleBit) != 0;
  if (back_facing(m, c, q)) return c.texels[t].depth >= dist * (1.0f - 1e-3f);
  const glm::vec3 y = sample ? m.indirect->ls_org[q & ~kSampleBit] : m.pos[q];
  return occluder_leaves_lit<float>(x, ng, y, c.texels[t].depth, dist, slack, sample ? c.r : 0.0f);
}

// Pixel p lit by the light at c.s (the shadow test only).
inline bool pixel_lit(const PointLightMaps& m, const PointLightRelighter::Cube& c, size_t p) {
  const size_t t = c.pixel_texel[p];
  const uint32_t q = c.texels[t].id;
  if (q == kNoQuad) return true;
  if (!(q & kSampleBit) && !back_facing(m, c, q)) {  // p's own ±2-pixel neighbourhood
    const int W = m.width;
    const int px = int(p % size_t(W)), py = int(p / size_t(W));
    const int qx = int(q % uint32_t(W)), qy = int(q / uint32_t(W));
    int dx = std::abs(px - qx);
    dx = std::min(dx, W - dx);
    if (dx <= 2 && std::abs(py - qy) <= 2) return true;
  }
  return entry_leaves_lit(m, c, t, m.pos[p], m.ng[p], c.dist(m.pos[p]),
                          footprint_slack<float>(m.pos[p], glm::vec3(m.eye), m.width));
}

// The entries (id, depth) of texels t of the lanes set in `want` (the others: kNoQuad, 0).
inline void texel_entries_x8(const PointLightRelighter::Cube& c, __m256i t, __m256i want,
                             __m256i& q, __m256& depth) {
  const int* tex = reinterpret_cast<const int*>(c.texels.data());
  const __m256i t2 = _mm256_add_epi32(t, t);
  q = _mm256_mask_i32gather_epi32(_mm256_set1_epi32(-1), tex, t2, want, 4);
  depth = _mm256_mask_i32gather_ps(_mm256_setzero_ps(), reinterpret_cast<const float*>(tex) + 1, t2,
                                   _mm256_castsi256_ps(want), 4);
}

// entry_leaves_lit of 8 receivers at x (normal ng, slack per lane) whose texel entries are
// (q, depth), for the lanes set in `need` (the others: 0 bits), a point light's cube: the same
// single-precision operations in the same order, the occluders' points by AVX2 gathers (32-bit
// offsets: lit_x8_fits).
inline unsigned entry_leaves_lit_x8(const PointLightMaps& m, const PointLightRelighter::Cube& c,
                                    __m256i q, __m256 depth, const __m256 x[3], const __m256 ng[3],
                                    __m256 slack, __m256i need) {
  const __m256i none = _mm256_cmpeq_epi32(q, _mm256_set1_epi32(-1));
  unsigned lit = unsigned(_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_and_si256(none, need))));
  need = _mm256_andnot_si256(none, need);
  if (_mm256_testz_si256(need, need)) return lit;
  const __m256i sbit = _mm256_set1_epi32(int(kSampleBit));
  const __m256i sample = _mm256_cmpeq_epi32(_mm256_and_si256(q, sbit), sbit);
  __m256 xs[3], y[3];
  for (int k = 0; k < 3; ++k) xs[k] = _mm256_sub_ps(x[k], _mm256_set1_ps(c.s[k]));
  const __m256 dist = _mm256_sqrt_ps(dot_x8(xs, xs));
  const __m256i quad_need = _mm256_andnot_si256(sample, need);
  const __m256i sample_need = _mm256_and_si256(sample, need);
  const __m256i i3 = _mm256_mullo_epi32(_mm256_andnot_si256(sbit, q), _mm256_set1_epi32(3));
  const float* pos = &m.pos[0].x;
  const float* ls = m.indirect && !m.indirect->ls_org.empty() ? &m.indirect->ls_org[0].x : pos;
  for (int k = 0; k < 3; ++k) {
    y[k] = _mm256_mask_i32gather_ps(_mm256_setzero_ps(), pos + k, i3,
                                    _mm256_castsi256_ps(quad_need), 4);
    y[k] = _mm256_mask_i32gather_ps(y[k], ls + k, i3, _mm256_castsi256_ps(sample_need), 4);
  }
  const F8 extra = _mm256_and_ps(_mm256_castsi256_ps(sample), _mm256_set1_ps(c.r));
  const M8 leaves = occluder_leaves_lit<F8>({x[0], x[1], x[2]}, {ng[0], ng[1], ng[2]},
                                            {y[0], y[1], y[2]}, depth, dist, slack, extra);
  return lit | (bits_of(leaves) & unsigned(_mm256_movemask_ps(_mm256_castsi256_ps(need))));
}

// Whether the 8-wide shadow tests apply: a point light's cube (not an orthographic map), and
// the gathers' 32-bit offsets, 2·(cube texels) and 3·(pixels or samples), below 2^31.
inline bool lit_x8_fits(const PointLightMaps& m, const PointLightRelighter::Cube& c) {
  constexpr size_t kMax = size_t(1) << 31;
  const size_t samples = m.indirect ? m.indirect->ls_org.size() : 0;
  return !c.ortho && 2 * c.texels.size() < kMax && 3 * std::max(m.count(), samples) < kMax;
}

// pixel_lit of the 8 pixels p0 + i whose bit i is set in `cand` (the others: 0 bits), where
// lit_x8_fits: the same single-precision operations in the same order, every branch on all
// lanes, the texel entries and occluder points by AVX2 gathers, the pixels' columns and rows by
// a double-precision division (exact below 2^31).
inline unsigned pixel_lit_x8(const PointLightMaps& m, const PointLightRelighter::Cube& c, size_t p0,
                             unsigned cand) {
  const __m256i want = lanes_of_bits(cand);
  __m256i q;
  __m256 depth;
  texel_entries_x8(c, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(&c.pixel_texel[p0])),
                   want, q, depth);
  const __m256i ones = _mm256_set1_epi32(-1);
  const __m256i none = _mm256_cmpeq_epi32(q, ones);
  const __m256i sbit = _mm256_set1_epi32(int(kSampleBit));
  const __m256i sample = _mm256_cmpeq_epi32(_mm256_and_si256(q, sbit), sbit);
  // p's own ±2-pixel neighbourhood (a quad's entry): columns wrap.
  const int W = m.width;
  auto col_row = [W](__m256i i, __m256i& x, __m256i& y) {
    const __m256d w = _mm256_set1_pd(double(W));
    const __m128i lo = _mm256_castsi256_si128(i), hi = _mm256_extracti128_si256(i, 1);
    // i as unsigned (a pixel id is below 2^31): exact in double.
    const __m128i ylo = _mm256_cvttpd_epi32(_mm256_div_pd(_mm256_cvtepi32_pd(lo), w));
    const __m128i yhi = _mm256_cvttpd_epi32(_mm256_div_pd(_mm256_cvtepi32_pd(hi), w));
    y = _mm256_inserti128_si256(_mm256_castsi128_si256(ylo), yhi, 1);
    x = _mm256_sub_epi32(i, _mm256_mullo_epi32(y, _mm256_set1_epi32(W)));
  };
  __m256i px, py, qx, qy;
  col_row(_mm256_add_epi32(_mm256_set1_epi32(int(p0)), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)),
          px, py);
  col_row(_mm256_andnot_si256(sbit, q), qx, qy);
  __m256i dx = _mm256_abs_epi32(_mm256_sub_epi32(px, qx));
  dx = _mm256_min_epi32(dx, _mm256_sub_epi32(_mm256_set1_epi32(W), dx));
  const __m256i two = _mm256_set1_epi32(2);
  const __m256i near = _mm256_andnot_si256(
      _mm256_or_si256(
          sample,
          _mm256_or_si256(_mm256_cmpgt_epi32(dx, two),
                          _mm256_cmpgt_epi32(_mm256_abs_epi32(_mm256_sub_epi32(py, qy)), two))),
      ones);
  const __m256i lit_now = _mm256_or_si256(none, near);
  const __m256i need = _mm256_andnot_si256(lit_now, want);
  unsigned lit = unsigned(_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_and_si256(lit_now, want))));
  if (_mm256_testz_si256(need, need)) return lit;
  // entry_leaves_lit for the others.
  __m256 x[3], ng[3];
  load_vec3x8(&m.pos[p0], x);
  load_vec3x8(&m.ng[p0], ng);
  const F8 slack = footprint_slack<F8>({x[0], x[1], x[2]}, glm::vec3(m.eye), W);
  return lit | entry_leaves_lit_x8(m, c, q, depth, x, ng, slack.v, need);
}

}  // namespace pano::nearfield
