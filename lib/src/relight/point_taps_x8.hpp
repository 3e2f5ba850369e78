// panorelight — a point light seen from 8 pixels at once, for the relighters that look a ring
// grid up per pixel (cpca_relight.cpp, vis_relight.cpp): per lane the light as light_at<F8>
// gives it (shade/light_at.hpp: L, distance, scale) and grid_interp.hpp's ring taps of the
// direction S − P, in float (AVX2; atan2 from simd_atan.hpp). Lanes not shaded (miss pixels,
// |S − P| ≤ 1e−6, scale 0) are 0 in `ok`; their taps are valid indices.
#pragma once
#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "panorelight/math/lanes.hpp"
#include "panorelight/math/lightgrid.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/math/simd_atan.hpp"
#include "panorelight/shade/light_at.hpp"

namespace pano {

// The same for one pixel p of a PointMap, in double (the relighters' per-pixel paths: point
// grids): false for a miss pixel, |S − P| ≤ 1e−6 or scale 0; else `to` = S − P, its length r
// and Light::scale_toward.
inline bool point_toward(const float* block, size_t lane, const Light& light, glm::dvec3& to,
                         double& r, double& scale) {
  if (!(block[24 + lane] > 0.5f)) return false;
  to =
      glm::dvec3(light.position.x - double(block[lane]), light.position.y - double(block[8 + lane]),
                 light.position.z - double(block[16 + lane]));
  r = glm::length(to);
  if (!(r > 1e-6)) return false;
  scale = light.scale_toward(to, r);
  return scale != 0.0;
}

class PointTaps8 {
 public:
  PointTaps8(const LightGrid& grid, const Light& light)
      : frame_(light),
        np_(grid.n_phi),
        nt_(grid.n_theta),
        hemi_(grid.kind == GridKind::HemiLatLong) {}

  LightAt<F8> a;     // shade/light_at.hpp: L, S − P, |S − P|, the light's scale
  __m256 ok, scale;  // shaded lanes (a.ok, hit, scale ≠ 0); a.scale there, else 0
  __m256i tap[4];    // light indices j·n_φ + i: (i0, j0), (i1, j0), (i0, j1), (i1, j1)
  __m256 w[4];       // their bilinear weights

  // Lane l of `d` (PointMap block: P.X ×8, P.Y ×8, P.Z ×8, A ×8). False when no lane is shaded
  // (the other members then unset).
  bool at(const float* d) {
    const __m256 half = _mm256_set1_ps(0.5f), zero = _mm256_setzero_ps(),
                 one = _mm256_set1_ps(1.0f);
    const Lanes3<F8> P{F8::load(d), F8::load(d + 8), F8::load(d + 16)};
    a = light_at(frame_, P, 1e-6f);
    ok = _mm256_and_ps(_mm256_cmp_ps(_mm256_loadu_ps(d + 24), half, _CMP_GT_OQ), a.ok.v);
    if (_mm256_testz_ps(ok, ok)) return false;
    const __m256 x = a.to.x.v, y = a.to.y.v, z = a.to.z.v;
    const __m256 rxy2 = _mm256_add_ps(_mm256_mul_ps(x, x), _mm256_mul_ps(y, y));
    __m256 th = atan2_8(_mm256_sqrt_ps(rxy2), z);
    if (hemi_) {  // θ' = acos(2·cos θ − 1) (lightgrid.hpp)
      alignas(32) float zs[8], ds[8], ths[8];
      _mm256_store_ps(zs, z), _mm256_store_ps(ds, a.dist.v), _mm256_store_ps(ths, th);
      for (size_t l = 0; l < 8; ++l)
        if (ds[l] > 1e-6f) ths[l] = std::acos(std::clamp(2.0f * zs[l] / ds[l] - 1.0f, -1.0f, 1.0f));
      th = _mm256_load_ps(ths);
    }
    ok = _mm256_and_ps(ok, _mm256_cmp_ps(a.scale.v, zero, _CMP_NEQ_UQ));
    scale = _mm256_and_ps(ok, a.scale.v);
    const float pi = std::numbers::pi_v<float>;
    const __m256 su = _mm256_set1_ps(float(np_) / (2.0f * pi)),
                 sv = _mm256_set1_ps(float(nt_) / pi), vmax = _mm256_set1_ps(float(nt_ - 1));
    __m256 phi = atan2_8(y, x);
    phi = _mm256_add_ps(
        phi, _mm256_and_ps(_mm256_cmp_ps(phi, zero, _CMP_LT_OQ), _mm256_set1_ps(2.0f * pi)));
    const __m256 u = _mm256_fmsub_ps(phi, su, half);
    const __m256 v = _mm256_min_ps(_mm256_max_ps(_mm256_fmsub_ps(th, sv, half), zero), vmax);
    const __m256 u0 = _mm256_floor_ps(u), v0 = _mm256_floor_ps(v);
    const __m256 fu = _mm256_sub_ps(u, u0), fv = _mm256_sub_ps(v, v0);
    const __m256i vnp = _mm256_set1_epi32(np_), vone = _mm256_set1_epi32(1),
                  vnt1 = _mm256_set1_epi32(nt_ - 1);
    __m256i i0 = _mm256_cvttps_epi32(u0);
    i0 =
        _mm256_add_epi32(i0, _mm256_and_si256(_mm256_cmpgt_epi32(_mm256_setzero_si256(), i0), vnp));
    i0 = _mm256_sub_epi32(
        i0, _mm256_and_si256(_mm256_cmpgt_epi32(i0, _mm256_sub_epi32(vnp, vone)), vnp));
    __m256i i1 = _mm256_add_epi32(i0, vone);
    i1 = _mm256_andnot_si256(_mm256_cmpeq_epi32(i1, vnp), i1);
    const __m256i j0 = _mm256_min_epi32(_mm256_cvttps_epi32(v0), vnt1);
    const __m256i j1 = _mm256_min_epi32(_mm256_add_epi32(j0, vone), vnt1);
    const __m256i r0 = _mm256_mullo_epi32(j0, vnp), r1 = _mm256_mullo_epi32(j1, vnp);
    tap[0] = _mm256_add_epi32(r0, i0), tap[1] = _mm256_add_epi32(r0, i1);
    tap[2] = _mm256_add_epi32(r1, i0), tap[3] = _mm256_add_epi32(r1, i1);
    const __m256 gu = _mm256_sub_ps(one, fu), gv = _mm256_sub_ps(one, fv);
    w[0] = _mm256_mul_ps(gu, gv), w[1] = _mm256_mul_ps(fu, gv);
    w[2] = _mm256_mul_ps(gu, fv), w[3] = _mm256_mul_ps(fu, fv);
    return true;
  }

 private:
  LightFrame frame_;
  int np_, nt_;
  bool hemi_;
};

}  // namespace pano
