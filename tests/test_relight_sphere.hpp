// Test data for the relight tests: closed-form SH maps of a white-furnace Lambertian sphere.
// Pixel p of a W×H equirect panorama holds a surface with normal N(p) = the pixel's view
// direction (so normals cover the sphere, including the SH poles ±Z at the left/right edge
// and centre of the middle row), albedo (a_R, a_G, a_B), and C_lm(p) = a·Λ_l·Y_lm(N)
// (Funk–Hecke, sh.hpp clamped_cosine_band). Hit point P(p) = centre + radius·N(p).
// Relit under a unit directional light from L the truncated closed form is
// I_k = a·Σ_{l≤L} Λ_l (2l+1)/(4π) P_l(N·L).
#pragma once
#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include "panorelight/fit/shmap.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/panorama.hpp"
#include "panorelight/math/sh.hpp"

namespace pano::test {

struct Sphere {
  PanoramaSpec spec{Mapping::Equirect, 64, 32};
  glm::dvec3 albedo{0.8, 0.5, 0.25};
  glm::dvec3 centre{0.5, -0.25, 0.125};
  double radius = 2.0;
  glm::dvec3 normal(size_t p) const {
    return glm::normalize(spec.pixel_direction(int(p % spec.width), int(p / spec.width)));
  }
  glm::dvec3 point(size_t p) const { return centre + radius * normal(p); }
  // Miss pixels for the intersection map: every 7th pixel.
  static bool miss(size_t p) { return p % 7 == 3; }
};

inline ShMaps sphere_maps(const Sphere& s, int k) {
  ShMaps m;
  m.width = s.spec.width;
  m.height = s.spec.height;
  m.k = k;
  m.pano = s.spec;
  m.source = "fit";
  m.bake_hash = "0123456789abcdef";
  const size_t n = size_t(m.width) * m.height;
  m.coeffs.assign(n * k * 3, 0.0f);
  m.emissive.assign(n * 3, 0.0f);
  double y[kMaxCoeffs];
  for (size_t p = 0; p < n; ++p) {
    sh_eval(s.normal(p), k, y);
    for (int l = 0; l * l < k; ++l)
      for (int mm = -l; mm <= l; ++mm) {
        int i = sh_index(l, mm);
        if (i >= k) break;
        for (int c = 0; c < 3; ++c)
          m.coeffs[(p * k + i) * 3 + c] = float(s.albedo[c] * clamped_cosine_band(l) * y[i]);
      }
  }
  return m;
}

// Σ_{l≤L} Λ_l (2l+1)/(4π) P_l(t) for k = (L+1)².
inline double lambert_kernel(int k, double t) {
  int L = sh_band_for_count(k);
  double s = 0;
  for (int l = 0; l <= L; ++l)
    s += clamped_cosine_band(l) * (2 * l + 1) / (4 * std::numbers::pi) * legendre(l, t);
  return s;
}

inline Image sphere_points(const Sphere& s) {
  Image img(s.spec.width, s.spec.height, {"P.X", "P.Y", "P.Z", "A"});
  for (size_t p = 0; p < img.npixels(); ++p) {
    glm::dvec3 P = s.point(p);
    bool hit = !Sphere::miss(p);
    float* px = &img.data[p * 4];
    px[0] = hit ? float(P.x) : 0.0f;
    px[1] = hit ? float(P.y) : 0.0f;
    px[2] = hit ? float(P.z) : 0.0f;
    px[3] = hit ? 1.0f : 0.0f;
  }
  return img;
}

}  // namespace pano::test
