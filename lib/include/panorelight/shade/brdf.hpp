// panorelight — the BRDF term of direct light, π · f_r(L, V) · (N·L), written once over the lane
// type (math/lanes.hpp) for every relighter and the bake. f_r is the glTF 2.0 metallic-roughness
// BRDF of the specification's Appendix B with KHR_materials_specular and KHR_materials_ior
// (bake/shading.hpp states the model and how a material's inputs become BrdfParams):
//   D = α² χ⁺(N·H) / (π ((N·H)²(α² − 1) + 1)²)        V = 1 / ((N·L + √(α² + (1 − α²)(N·L)²))
//                                                            (|N·V| + √(α² + (1 − α²)(N·V)²)))
//   F = f0 + (1 − f0)(1 − |V·H|)⁵,  dielectric = (1 − specular·max(F))·base/π + specular·F·V·D
//   metal = V·D·(base + (1 − base)(1 − |V·H|)⁵),  f_r = mix(dielectric, metal, metallic)
// N, V, L unit (V toward the eye, L toward the light); 0 where N·L ≤ 0; base·(N·L) exactly where
// specular = metallic = 0. Units (DESIGN.md): a white Lambertian surface facing a unit light
// gives 1.
#pragma once
#include <glm/vec3.hpp>

#include "panorelight/math/lanes.hpp"

namespace pano {

// Light-independent BRDF parameters of one surface point.
struct BrdfParams {
  glm::vec3 base_color{1};  // diffuse colour and the metal's f0
  glm::vec3 f0{0.04f};      // dielectric f0 = min(((ior−1)/(ior+1))² · specularColor, 1)
  float specular = 1;       // KHR_materials_specular weight
  float metallic = 0;
  float alpha2 = 1;  // α²
};

// BrdfParams as lanes.
template <class T>
struct BrdfIn {
  Vec3<T> base, f0;
  T specular, metallic, alpha2;
};

inline BrdfIn<float> lanes(const BrdfParams& p) {
  return {p.base_color, p.f0, p.specular, p.metallic, p.alpha2};
}

// π · f_r(L, V) · (N·L) per lane. Both sides of every branch are computed and selected, so each
// width gives the other's bits (lanes.hpp); a branch taken only when some lane needs it skips
// work whose result would be discarded (for one lane: the plain scalar code's branches).
template <class T>
PANO_KERNEL Vec3<T> brdf_cos(const BrdfIn<T>& p, const Vec3<T>& n, const Vec3<T>& v,
                             const Vec3<T>& l) {
  const T zero(0.0f), one(1.0f), pi(3.14159265358979323846f);
  const T nl = dot(n, l);
  const Mask<T> lit = nl > zero;
  if (none(lit)) return Vec3<T>(zero);
  const Mask<T> diffuse_only = (p.specular == zero) & (p.metallic == zero);
  if (all(diffuse_only)) return keep(lit, p.base * nl);
  Vec3<T> h = l + v;
  const T hl = sqrt(dot(h, h));
  const Mask<T> has_h = hl > zero;
  T vh = zero, spec = zero;  // |V·H| and V·D
  if (any(has_h)) {
    h = h / hl;
    const T nh = dot(n, h);
    vh = keep(has_h, abs(dot(v, h)));
    const Mask<T> up = has_h & (nh > zero);
    if (any(up)) {
      const T a2 = p.alpha2;
      const T dd = nh * nh * (a2 - one) + one;
      const T d = a2 / (pi * dd * dd);
      const T nv = abs(dot(n, v));
      const T gl = nl + sqrt(a2 + (one - a2) * nl * nl);
      const T gv = nv + sqrt(a2 + (one - a2) * nv * nv);
      spec = keep(up, d / (gl * gv));
    }
  }
  const T s = one - vh;
  const T s5 = (s * s) * (s * s) * s;
  const Vec3<T> fr = p.f0 + (Vec3<T>(one) - p.f0) * s5;
  const T frmax = max_std(fr.x, max_std(fr.y, fr.z));
  const Vec3<T> dielectric = (one - p.specular * frmax) * (p.base / pi) + p.specular * fr * spec;
  const Vec3<T> metal = spec * (p.base + (Vec3<T>(one) - p.base) * s5);
  const Vec3<T> f = dielectric + (metal - dielectric) * p.metallic;
  return keep(lit, select(diffuse_only, p.base * nl, pi * f * nl));
}

// One point (glm types).
inline glm::vec3 brdf_cos(const BrdfParams& p, const glm::vec3& n, const glm::vec3& v,
                          const glm::vec3& l) {
  return brdf_cos(lanes(p), n, v, l);
}

// Eight points' inputs as stored lanes (structure of arrays): N, V, L unit, the BRDF parameters.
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
  BrdfIn<F8> params() const {
    return {load3(base), load3(f0), F8::load(specular), F8::load(metallic), F8::load(alpha2)};
  }
};

// The eight points' values with lane i's L from `light` (e.g. one directional light for all 8).
inline Vec3<F8> brdf_cos(const BrdfLanes& in, const Vec3<F8>& light) {
  return brdf_cos(in.params(), load3(in.n), load3(in.v), light);
}
inline Vec3<F8> brdf_cos(const BrdfLanes& in) {
  return brdf_cos(in, load3(in.l));
}

}  // namespace pano
