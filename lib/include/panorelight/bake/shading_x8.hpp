// panorelight — brdf_cos (shading.hpp) for 8 points at once in AVX2, bit for bit: the same
// single-precision operations in the same order, every branch of the scalar code computed on
// all lanes and selected per lane. Written as separate products and sums; GCC (its default
// -ffp-contract=fast for C++: the library is not built with -ffp-contract=off) contracts a
// product feeding a sum into one fused multiply-add in both alike, intrinsics included (objdump
// of GCC 12's code: 24 FMAs in brdf_cos, 29 in brdf_cos_x8, the same results). A compiler that
// contracted the two differently would fail the test and shift the relight by an ulp, not more. The
// near-field relighter's pixel pass (pointlight.cpp) shades its lit pixels with it;
// tests/test_shading.cpp holds it to brdf_cos bit for bit.
#pragma once
#include <immintrin.h>

#include <glm/vec3.hpp>

#include "panorelight/bake/shading.hpp"

namespace pano {

// Eight points' inputs as lanes (structure of arrays): N, V, L unit, the BRDF parameters.
struct BrdfLanes {
  alignas(32) float n[3][8], v[3][8], l[3][8];
  alignas(32) float base[3][8], f0[3][8], specular[8], metallic[8], alpha2[8];
  // Lane i from one point's values.
  void set(int i, const BrdfParams& p, const glm::vec3& nn, const glm::vec3& vv,
           const glm::vec3& ll) {
    for (int c = 0; c < 3; ++c) {
      n[c][i] = nn[c], v[c][i] = vv[c], l[c][i] = ll[c];
      base[c][i] = p.base_color[c], f0[c][i] = p.f0[c];
    }
    specular[i] = p.specular, metallic[i] = p.metallic, alpha2[i] = p.alpha2;
  }
};

// out[c][i] = brdf_cos(lane i)[c], with lane i's L from `light` instead of in.l (e.g. one
// directional light for all 8: the vis relighter, which keeps its pixels as BrdfLanes).
inline void brdf_cos_x8(const BrdfLanes& in, const float (&light)[3][8], float out[3][8]) {
  using V = __m256;
  auto ld = [](const float* p) { return _mm256_load_ps(p); };
  auto mul = [](V a, V b) { return _mm256_mul_ps(a, b); };
  auto add = [](V a, V b) { return _mm256_add_ps(a, b); };
  auto sub = [](V a, V b) { return _mm256_sub_ps(a, b); };
  auto div = [](V a, V b) { return _mm256_div_ps(a, b); };
  auto gt = [](V a, V b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); };
  auto sel = [](V mask, V yes, V no) { return _mm256_blendv_ps(no, yes, mask); };
  const V zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
  const V pi = _mm256_set1_ps(3.14159265358979323846f);
  const V abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7FFFFFFF));
  auto fabs = [&](V a) { return _mm256_and_ps(a, abs_mask); };
  // glm::dot of vec3: (x·x' + y·y') + z·z'.
  auto dot = [&](const V a[3], const V b[3]) {
    return add(add(mul(a[0], b[0]), mul(a[1], b[1])), mul(a[2], b[2]));
  };
  V n[3], v[3], l[3], base[3], f0[3];
  for (int c = 0; c < 3; ++c) {
    n[c] = ld(in.n[c]), v[c] = ld(in.v[c]), l[c] = ld(light[c]);
    base[c] = ld(in.base[c]), f0[c] = ld(in.f0[c]);
  }
  const V specular = ld(in.specular), metallic = ld(in.metallic), a2 = ld(in.alpha2);
  const V nl = dot(n, l);
  const V lit = gt(nl, zero);
  // Pure diffuse (specular = metallic = 0): base · (N·L).
  const V diffuse_only = _mm256_and_ps(_mm256_cmp_ps(specular, zero, _CMP_EQ_OQ),
                                       _mm256_cmp_ps(metallic, zero, _CMP_EQ_OQ));
  V h[3];
  for (int c = 0; c < 3; ++c) h[c] = add(l[c], v[c]);
  const V hl = _mm256_sqrt_ps(dot(h, h));
  const V has_h = gt(hl, zero);
  for (int c = 0; c < 3; ++c) h[c] = div(h[c], hl);
  const V nh = dot(n, h);
  const V vh = sel(has_h, fabs(dot(v, h)), zero);
  const V dd = add(mul(mul(nh, nh), sub(a2, one)), one);
  const V d = div(a2, mul(mul(pi, dd), dd));
  const V nv = fabs(dot(n, v));
  const V gl = add(nl, _mm256_sqrt_ps(add(a2, mul(mul(sub(one, a2), nl), nl))));
  const V gv = add(nv, _mm256_sqrt_ps(add(a2, mul(mul(sub(one, a2), nv), nv))));
  const V spec = sel(_mm256_and_ps(has_h, gt(nh, zero)), div(d, mul(gl, gv)), zero);
  const V s = sub(one, vh);
  const V s5 = mul(mul(mul(s, s), mul(s, s)), s);
  V fr[3];
  for (int c = 0; c < 3; ++c) fr[c] = add(f0[c], mul(sub(one, f0[c]), s5));
  // std::max(a, b) = a < b ? b : a.
  auto smax = [](V a, V b) { return _mm256_blendv_ps(a, b, _mm256_cmp_ps(a, b, _CMP_LT_OQ)); };
  const V frmax = smax(fr[0], smax(fr[1], fr[2]));
  const V keep = sub(one, mul(specular, frmax));
  for (int c = 0; c < 3; ++c) {
    const V dielectric = add(mul(keep, div(base[c], pi)), mul(mul(specular, fr[c]), spec));
    const V metal = mul(spec, add(base[c], mul(sub(one, base[c]), s5)));
    const V f = add(dielectric, mul(sub(metal, dielectric), metallic));
    const V r = sel(diffuse_only, mul(base[c], nl), mul(mul(pi, f), nl));
    _mm256_storeu_ps(out[c], sel(lit, r, zero));
  }
}

// out[c][i] = brdf_cos(lane i)[c].
inline void brdf_cos_x8(const BrdfLanes& in, float out[3][8]) {
  brdf_cos_x8(in, in.l, out);
}

}  // namespace pano
