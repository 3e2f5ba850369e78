// Small analytic scenes built in code (pano::Scene is a plain struct) for the bake tests.
#pragma once
#include <glm/geometric.hpp>

#include <cmath>

#include "panorelight/scene/scene.hpp"

namespace pano::test {

// A pure Lambertian material (specular 0, metallic 0).
inline Material lambert(glm::vec3 c = glm::vec3(1.0f), bool double_sided = false) {
  Material m;
  m.name = "lambert";
  m.base_color_factor = glm::vec4(c, 1.0f);
  m.metallic_factor = 0.0f;
  m.roughness_factor = 1.0f;
  m.specular_factor = 0.0f;
  m.double_sided = double_sided;
  return m;
}

inline uint32_t add_material(Scene& s, const Material& m) {
  s.materials.push_back(m);
  return uint32_t(s.materials.size() - 1);
}

inline uint32_t add_vertex(Scene& s, glm::vec3 p, glm::vec3 n, glm::vec2 uv) {
  s.positions.push_back(p);
  s.normals.push_back(n);
  s.uv0.push_back(uv);
  s.uv1.push_back(glm::vec2(0.0f));
  s.colors.push_back(glm::vec4(1.0f));
  s.tangents.push_back(glm::vec4(1, 0, 0, 1));
  return uint32_t(s.positions.size() - 1);
}

// Quad o, o+eu, o+eu+ev, o+ev; front face (counter-clockwise) toward eu × ev. UV (0,0) at o,
// u along eu, v along ev.
inline void add_quad(Scene& s, glm::vec3 o, glm::vec3 eu, glm::vec3 ev, uint32_t mat) {
  glm::vec3 n = glm::normalize(glm::cross(eu, ev));
  uint32_t a = add_vertex(s, o, n, {0, 0}), b = add_vertex(s, o + eu, n, {1, 0}),
           c = add_vertex(s, o + eu + ev, n, {1, 1}), d = add_vertex(s, o + ev, n, {0, 1});
  s.tangents[a] = s.tangents[b] = s.tangents[c] = s.tangents[d] = glm::vec4(glm::normalize(eu), 1);
  s.triangles.push_back({a, b, c});
  s.triangles.push_back({a, c, d});
  s.triangle_material.push_back(mat);
  s.triangle_material.push_back(mat);
}

// UV sphere with exact (analytic) vertex normals, outward front faces.
inline void add_sphere(Scene& s, glm::vec3 c, float r, int nlat, int nlon, uint32_t mat) {
  const double pi = 3.14159265358979323846;
  uint32_t base = uint32_t(s.positions.size());
  for (int i = 0; i <= nlat; ++i) {
    double th = pi * i / nlat;
    for (int j = 0; j <= nlon; ++j) {
      double ph = 2 * pi * j / nlon;
      glm::vec3 n(float(std::sin(th) * std::cos(ph)), float(std::cos(th)),
                  float(-std::sin(th) * std::sin(ph)));
      add_vertex(s, c + r * n, n, {float(j) / nlon, float(i) / nlat});
    }
  }
  auto id = [&](int i, int j) { return base + uint32_t(i * (nlon + 1) + j); };
  for (int i = 0; i < nlat; ++i)
    for (int j = 0; j < nlon; ++j) {
      // Counter-clockwise seen from outside: (i,j) -> (i+1,j) -> (i+1,j+1).
      if (i > 0) {
        s.triangles.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
        s.triangle_material.push_back(mat);
      }
      if (i < nlat - 1) {
        s.triangles.push_back({id(i, j + 1), id(i + 1, j), id(i + 1, j + 1)});
        s.triangle_material.push_back(mat);
      }
    }
}

inline void finish(Scene& s, const std::string& hash = "test-scene") {
  glm::dvec3 lo(1e30), hi(-1e30);
  for (const auto& p : s.positions) {
    lo = glm::min(lo, glm::dvec3(p));
    hi = glm::max(hi, glm::dvec3(p));
  }
  s.bounds_min = lo;
  s.bounds_max = hi;
  s.source_hash = hash;
}

}  // namespace pano::test
