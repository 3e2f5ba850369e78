// pano-scenegen — template members of Mesh (mesh.hpp).
#pragma once
#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>

namespace scenegen {

template <typename F>
void Mesh::displaced_sphere(dvec3 centre, double radius, int segments, F displace) {
  const int rings = segments / 2;
  const double pi = std::numbers::pi;
  auto dir = [&](int i, int j) {
    double phi = 2.0 * pi * i / segments, theta = pi * j / rings;
    return dvec3(std::sin(theta) * std::cos(phi), std::cos(theta),
                 -std::sin(theta) * std::sin(phi));
  };
  auto point = [&](int i, int j) {
    dvec3 d = dir(i, j);
    return centre + d * (radius * displace(d));
  };
  uint32_t base = uint32_t(positions.size());
  for (int j = 0; j <= rings; ++j)
    for (int i = 0; i <= segments; ++i) {
      dvec3 p = point(i, j);
      dvec3 n;
      if (j == 0 || j == rings) {
        n = dir(i, j);
      } else {
        dvec3 du = point(i + 1, j) - point(i - 1, j);
        dvec3 dv = point(i, j + 1) - point(i, j - 1);
        n = glm::normalize(glm::cross(dv, du));
        if (glm::dot(n, dir(i, j)) < 0) n = -n;
      }
      vertex(p, n, dvec2(double(i) / segments, double(j) / rings));
    }
  auto at = [&](int i, int j) { return base + uint32_t(j * (segments + 1) + i); };
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < segments; ++i) {
      uint32_t a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      if (j != 0) triangle(a, d, b);
      if (j != rings - 1) triangle(b, d, c);
    }
}

template <typename F>
void Mesh::heightfield(double x0, double x1, double z0, double z1, int nx, int nz, double uv_scale,
                       F h) {
  uint32_t base = uint32_t(positions.size());
  const double dx = (x1 - x0) / nx, dz = (z1 - z0) / nz;
  for (int j = 0; j <= nz; ++j)
    for (int i = 0; i <= nx; ++i) {
      double x = x0 + dx * i, z = z0 + dz * j;
      dvec3 n = glm::normalize(dvec3(-(h(x + dx, z) - h(x - dx, z)) / (2 * dx), 1.0,
                                     -(h(x, z + dz) - h(x, z - dz)) / (2 * dz)));
      vertex(dvec3(x, h(x, z), z), n, dvec2(x / uv_scale, z / uv_scale));
    }
  auto at = [&](int i, int j) { return base + uint32_t(j * (nx + 1) + i); };
  for (int j = 0; j < nz; ++j)
    for (int i = 0; i < nx; ++i) {
      // Counter-clockwise seen from +Y: (i,j) -> (i,j+1) -> (i+1,j+1).
      triangle(at(i, j), at(i, j + 1), at(i + 1, j + 1));
      triangle(at(i, j), at(i + 1, j + 1), at(i + 1, j));
    }
}

template <typename F>
void Mesh::grid_surface(int nu, int nv, double u_repeat, double v_repeat, F P) {
  uint32_t base = uint32_t(positions.size());
  const double hs = 0.5 / nu, ht = 0.5 / nv;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      double s = double(i) / nu, t = double(j) / nv;
      dvec3 ds = P(s + hs, t) - P(s - hs, t), dt = P(s, t + ht) - P(s, t - ht);
      vertex(P(s, t), glm::cross(ds, dt), dvec2(s * u_repeat, t * v_repeat));
    }
  auto at = [&](int i, int j) { return base + uint32_t(j * (nu + 1) + i); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      triangle(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      triangle(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
}

}  // namespace scenegen
