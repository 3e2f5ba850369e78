// Synthetic SH maps, intersection map and CPU reference relight for the GL tests.
//   Pixel p looks along the cylindrical panorama direction V(p) from E = 0 and hits a surface
//   at P = (2 + 0.5 sin(3x/W·2π))·V, normal N = −V tilted by a smooth field; coefficients are
//   those of a Lambertian surface: C_ic = albedo_c Λ_l Y_i(N) (sh.hpp Funk–Hecke), so relit
//   values are plausible (positive, peak ~1). One column block is a miss (A = 0). Emissive
//   is non-zero in a small patch.
#pragma once
#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>
#include <string>

#include "panorelight/fit/shmap.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/math/sh.hpp"

namespace gltest {

struct Synthetic {
  pano::ShMaps maps;
  pano::Image points;
};

inline Synthetic make_synthetic(int w, int h, int k) {
  Synthetic s;
  pano::ShMaps& m = s.maps;
  m.width = w;
  m.height = h;
  m.k = k;
  m.pano.mapping = pano::Mapping::Cylindrical;
  m.pano.width = w;
  m.pano.height = h;
  m.source = "synthetic";
  m.bake_hash = "0123456789abcdef";
  m.coeffs.assign(size_t(w) * h * k * 3, 0.0f);
  m.emissive.assign(size_t(w) * h * 3, 0.0f);
  s.points = pano::Image(w, h, {"P.X", "P.Y", "P.Z", "A"});
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t p = size_t(y) * w + x;
      glm::dvec3 V = m.pano.pixel_direction(x, y);
      const double dist = 2.0 + 0.5 * std::sin(3.0 * x / w * 2 * std::numbers::pi);
      glm::dvec3 P = dist * V;
      const bool hit = !(x >= w / 2 && x < w / 2 + 3);
      float* pp = s.points.px(x, y);
      pp[0] = float(P.x);
      pp[1] = float(P.y);
      pp[2] = float(P.z);
      pp[3] = hit ? 1.0f : 0.0f;
      if (!hit) continue;
      glm::dvec3 N = glm::normalize(
          -V + 0.6 * glm::dvec3(std::sin(0.2 * x), std::cos(0.3 * y), std::sin(0.1 * (x + y))));
      const double albedo[3] = {0.8, 0.6 + 0.2 * std::sin(0.05 * x), 0.4};
      double Y[pano::kMaxCoeffs];
      pano::sh_eval(N, k, Y);
      for (int i = 0; i < k; ++i) {
        int l = 0;
        while ((l + 1) * (l + 1) <= i) ++l;
        for (int c = 0; c < 3; ++c)
          m.coeffs[(p * k + i) * 3 + c] = float(albedo[c] * pano::clamped_cosine_band(l) * Y[i]);
      }
      if (x < 6 && y < 4)
        for (int c = 0; c < 3; ++c) m.emissive[p * 3 + c] = 0.25f * float(c + 1);
    }
  return s;
}

// relight.hpp's formulas in double.
inline pano::Image cpu_relight(const Synthetic& s, const pano::Light& L) {
  const pano::ShMaps& m = s.maps;
  pano::Image img(m.width, m.height, {"R", "G", "B"});
  double Y[pano::kMaxCoeffs];
  if (L.type == pano::LightType::Directional) pano::sh_eval(L.direction, m.k, Y);
  for (size_t p = 0; p < img.npixels(); ++p) {
    double scale = L.intensity;
    if (L.type == pano::LightType::Point) {
      const float* P = &s.points.data[p * 4];
      glm::dvec3 v = L.position - glm::dvec3(P[0], P[1], P[2]);
      double d = glm::length(v);
      if (P[3] <= 0.5f || d <= 1e-6) {
        scale = 0;
      } else {
        pano::sh_eval(v / d, m.k, Y);
        scale = L.scale_toward(v, d);  // falloff, range window, spot cone
      }
    }
    for (int c = 0; c < 3; ++c) {
      double sum = 0;
      if (scale != 0)
        for (int i = 0; i < m.k; ++i) sum += double(m.coeffs[(p * m.k + i) * 3 + c]) * Y[i];
      img.data[p * 3 + c] = float(sum * L.color[c] * scale + m.emissive[p * 3 + c]);
    }
  }
  return img;
}

// A small equirect environment (32x16: a warm sky over a blue ground, a little structure in
// x) written to dir/env.exr, for the GL environment frames.
inline std::string write_test_env(const std::string& dir) {
  pano::Image e(32, 16, {"R", "G", "B"});
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 32; ++x) {
      float* p = e.px(x, y);
      const float t = float(y) / 15.0f;
      p[0] = 2.0f * (1 - t) + 0.1f * t + 0.05f * float(x % 4);
      p[1] = 1.0f * (1 - t) + 0.2f * t;
      p[2] = 0.4f * (1 - t) + 0.8f * t;
    }
  const std::string f = dir + "/env.exr";
  pano::write_image(f, e, pano::WriteOptions{pano::PixelType::Float});
  return f;
}

}  // namespace gltest
