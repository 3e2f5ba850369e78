// pano-scenegen — mesh builder (mesh.hpp).
#include "mesh.hpp"

#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>

namespace scenegen {

namespace {
constexpr double kPi = std::numbers::pi;
}

uint32_t Mesh::vertex(dvec3 p, dvec3 n, dvec2 uv) {
  positions.emplace_back(float(p.x), float(p.y), float(p.z));
  dvec3 nn = glm::normalize(n);
  normals.emplace_back(float(nn.x), float(nn.y), float(nn.z));
  uvs.emplace_back(float(uv.x), float(uv.y));
  return uint32_t(positions.size() - 1);
}

void Mesh::triangle(uint32_t a, uint32_t b, uint32_t c) {
  indices.push_back(a);
  indices.push_back(b);
  indices.push_back(c);
}

void Mesh::quad(dvec3 p0, dvec3 p1, dvec3 p2, dvec3 p3, dvec2 t0, dvec2 t1, dvec2 t2, dvec2 t3) {
  dvec3 n = glm::normalize(glm::cross(p1 - p0, p3 - p0));
  uint32_t a = vertex(p0, n, t0), b = vertex(p1, n, t1), c = vertex(p2, n, t2),
           d = vertex(p3, n, t3);
  triangle(a, b, c);
  triangle(a, c, d);
}

void Mesh::quad_metric(dvec3 p0, dvec3 p1, dvec3 p2, dvec3 p3, double s) {
  double w = glm::length(p1 - p0) / s, h = glm::length(p3 - p0) / s;
  // p0 is the bottom-left corner: v = 0 at the top edge.
  quad(p0, p1, p2, p3, {0, h}, {w, h}, {w, 0}, {0, 0});
}

void Mesh::box(dvec3 lo, dvec3 hi, double s, bool skip_bottom) {
  const double x0 = lo.x, y0 = lo.y, z0 = lo.z, x1 = hi.x, y1 = hi.y, z1 = hi.z;
  quad_metric({x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}, s);                    // +Z
  quad_metric({x1, y0, z0}, {x0, y0, z0}, {x0, y1, z0}, {x1, y1, z0}, s);                    // -Z
  quad_metric({x1, y0, z1}, {x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, s);                    // +X
  quad_metric({x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, {x0, y1, z0}, s);                    // -X
  quad_metric({x0, y1, z1}, {x1, y1, z1}, {x1, y1, z0}, {x0, y1, z0}, s);                    // +Y
  if (!skip_bottom) quad_metric({x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}, s);  // -Y
}

void Mesh::oriented_box(dvec3 c, dvec3 ax, dvec3 ay, dvec3 az, dvec3 h, double s) {
  if (glm::dot(glm::cross(ax, ay), az) < 0) az = -az;  // keep the frame right-handed
  ax *= h.x;
  ay *= h.y;
  az *= h.z;
  auto P = [&](double sx, double sy, double sz) { return c + sx * ax + sy * ay + sz * az; };
  quad_metric(P(-1, -1, 1), P(1, -1, 1), P(1, 1, 1), P(-1, 1, 1), s);      // +az
  quad_metric(P(1, -1, -1), P(-1, -1, -1), P(-1, 1, -1), P(1, 1, -1), s);  // -az
  quad_metric(P(1, -1, 1), P(1, -1, -1), P(1, 1, -1), P(1, 1, 1), s);      // +ax
  quad_metric(P(-1, -1, -1), P(-1, -1, 1), P(-1, 1, 1), P(-1, 1, -1), s);  // -ax
  quad_metric(P(-1, 1, 1), P(1, 1, 1), P(1, 1, -1), P(-1, 1, -1), s);      // +ay
  quad_metric(P(-1, -1, -1), P(1, -1, -1), P(1, -1, 1), P(-1, -1, 1), s);  // -ay
}

void Mesh::box_inward(dvec3 lo, dvec3 hi, double s) {
  const double x0 = lo.x, y0 = lo.y, z0 = lo.z, x1 = hi.x, y1 = hi.y, z1 = hi.z;
  // The six faces of box() with reversed winding (front faces look into the box).
  quad_metric({x1, y0, z1}, {x0, y0, z1}, {x0, y1, z1}, {x1, y1, z1}, s);  // wall at +Z
  quad_metric({x0, y0, z0}, {x1, y0, z0}, {x1, y1, z0}, {x0, y1, z0}, s);  // wall at -Z
  quad_metric({x1, y0, z0}, {x1, y0, z1}, {x1, y1, z1}, {x1, y1, z0}, s);  // wall at +X
  quad_metric({x0, y0, z1}, {x0, y0, z0}, {x0, y1, z0}, {x0, y1, z1}, s);  // wall at -X
  quad_metric({x0, y1, z0}, {x1, y1, z0}, {x1, y1, z1}, {x0, y1, z1}, s);  // ceiling
  quad_metric({x0, y0, z1}, {x1, y0, z1}, {x1, y0, z0}, {x0, y0, z0}, s);  // floor
}

void Mesh::uv_sphere(dvec3 centre, double radius, int segments) {
  const int rings = segments / 2;
  uint32_t base = uint32_t(positions.size());
  for (int j = 0; j <= rings; ++j)
    for (int i = 0; i <= segments; ++i) {
      double phi = 2.0 * kPi * i / segments, theta = kPi * j / rings;
      // Exact poles and seam: sin(pi) is not 0 in floating point.
      double st = (j == 0 || j == rings) ? 0.0 : std::sin(theta);
      double ct = j == 0 ? 1.0 : j == rings ? -1.0 : std::cos(theta);
      double cp = (i == 0 || i == segments) ? 1.0 : std::cos(phi);
      double sp = (i == 0 || i == segments) ? 0.0 : std::sin(phi);
      dvec3 d(st * cp, ct, -st * sp);
      vertex(centre + radius * d, d, dvec2(double(i) / segments, double(j) / rings));
    }
  auto at = [&](int i, int j) { return base + uint32_t(j * (segments + 1) + i); };
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < segments; ++i) {
      uint32_t a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      if (j != 0) triangle(a, d, b);
      if (j != rings - 1) triangle(b, d, c);
    }
}

void Mesh::cylinder(dvec3 base, double r, double height, int segments, double s) {
  uint32_t first = uint32_t(positions.size());
  const double circ = 2 * kPi * r;
  for (int i = 0; i <= segments; ++i) {
    double phi = 2.0 * kPi * i / segments;
    dvec3 d(std::cos(phi), 0, -std::sin(phi));
    double u = circ * i / segments / s;
    vertex(base + r * d, d, {u, height / s});
    vertex(base + r * d + dvec3(0, height, 0), d, {u, 0});
  }
  for (int i = 0; i < segments; ++i) {
    uint32_t a = first + 2 * i, b = a + 2, c = a + 3, d = a + 1;
    triangle(a, b, c);
    triangle(a, c, d);
  }
  // Caps: a centre vertex and a fan.
  for (int cap = 0; cap < 2; ++cap) {
    double y = cap ? height : 0.0;
    dvec3 n(0, cap ? 1 : -1, 0);
    uint32_t centre = vertex(base + dvec3(0, y, 0), n, {0.5, 0.5});
    uint32_t ring = uint32_t(positions.size());
    for (int i = 0; i <= segments; ++i) {
      double phi = 2.0 * kPi * i / segments;
      dvec3 d(std::cos(phi), 0, -std::sin(phi));
      vertex(base + r * d + dvec3(0, y, 0), n, {0.5 + 0.5 * d.x, 0.5 + 0.5 * d.z});
    }
    for (int i = 0; i < segments; ++i) {
      if (cap)
        triangle(centre, ring + i, ring + i + 1);
      else
        triangle(centre, ring + i + 1, ring + i);
    }
  }
}

void Mesh::frustum(dvec3 base, double r0, double r1, double height, int segments) {
  for (int side = 0; side < 2; ++side) {
    uint32_t first = uint32_t(positions.size());
    const double slope = (r0 - r1) / height;
    for (int i = 0; i <= segments; ++i) {
      double phi = 2.0 * kPi * i / segments;
      dvec3 d(std::cos(phi), 0, -std::sin(phi));
      dvec3 n = glm::normalize(d + dvec3(0, slope, 0)) * (side ? -1.0 : 1.0);
      vertex(base + r0 * d, n, {double(i) / segments, 1});
      vertex(base + r1 * d + dvec3(0, height, 0), n, {double(i) / segments, 0});
    }
    for (int i = 0; i < segments; ++i) {
      uint32_t a = first + 2 * i, b = a + 2, c = a + 3, d = a + 1;
      if (side) {
        triangle(a, c, b);
        triangle(a, d, c);
      } else {
        triangle(a, b, c);
        triangle(a, c, d);
      }
    }
  }
}

void Mesh::prism(const Frame& f, const std::vector<dvec2>& poly, double t, double s) {
  const size_t n = poly.size();
  auto P = [&](dvec2 q, double w) { return f.origin + q.x * f.u + q.y * f.v + w * f.w; };
  // Caps: front (w = t, facing +w) and back (w = 0, facing -w), fans over the convex polygon.
  {
    dvec3 nf = f.w;
    uint32_t b = uint32_t(positions.size());
    for (auto q : poly) vertex(P(q, t), nf, {q.x / s, -q.y / s});
    for (size_t i = 1; i + 1 < n; ++i) triangle(b, b + uint32_t(i), b + uint32_t(i + 1));
    uint32_t c = uint32_t(positions.size());
    for (auto q : poly) vertex(P(q, 0), -nf, {q.x / s, -q.y / s});
    for (size_t i = 1; i + 1 < n; ++i) triangle(c, c + uint32_t(i + 1), c + uint32_t(i));
  }
  // Sides.
  for (size_t i = 0; i < n; ++i) {
    dvec2 a = poly[i], b = poly[(i + 1) % n];
    double len = glm::length(b - a);
    if (len <= 0) continue;
    quad(P(a, 0), P(b, 0), P(b, t), P(a, t), {0, t / s}, {len / s, t / s}, {len / s, 0}, {0, 0});
  }
}

void Mesh::append(const Mesh& m) {
  uint32_t base = uint32_t(positions.size());
  positions.insert(positions.end(), m.positions.begin(), m.positions.end());
  normals.insert(normals.end(), m.normals.begin(), m.normals.end());
  uvs.insert(uvs.end(), m.uvs.begin(), m.uvs.end());
  for (uint32_t i : m.indices) indices.push_back(base + i);
}

std::vector<dvec2> clip_halfplane(const std::vector<dvec2>& poly, dvec2 n, double d) {
  std::vector<dvec2> out;
  const size_t count = poly.size();
  for (size_t i = 0; i < count; ++i) {
    dvec2 a = poly[i], b = poly[(i + 1) % count];
    double da = glm::dot(n, a) - d, db = glm::dot(n, b) - d;
    if (da <= 0) out.push_back(a);
    if ((da < 0 && db > 0) || (da > 0 && db < 0)) out.push_back(a + (b - a) * (da / (da - db)));
  }
  return out;
}

namespace {
double polygon_area(const std::vector<dvec2>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    dvec2 q = p[i], r = p[(i + 1) % p.size()];
    a += q.x * r.y - r.x * q.y;
  }
  return 0.5 * a;
}
}  // namespace

std::vector<std::vector<dvec2>> subtract_holes(const std::vector<dvec2>& outline,
                                               const std::vector<Rect>& holes) {
  std::vector<std::vector<dvec2>> pieces{outline};
  for (const Rect& h : holes) {
    std::vector<std::vector<dvec2>> next;
    for (const auto& p : pieces) {
      // Below, above, and left/right of the hole within its v-slab: convex, disjoint.
      auto below = clip_halfplane(p, {0, 1}, h.lo.y);
      auto above = clip_halfplane(p, {0, -1}, -h.hi.y);
      auto slab = clip_halfplane(clip_halfplane(p, {0, -1}, -h.lo.y), {0, 1}, h.hi.y);
      auto left = clip_halfplane(slab, {1, 0}, h.lo.x);
      auto right = clip_halfplane(slab, {-1, 0}, -h.hi.x);
      for (auto* q : {&below, &above, &left, &right})
        if (q->size() >= 3 && polygon_area(*q) > 1e-9) next.push_back(std::move(*q));
    }
    pieces = std::move(next);
  }
  return pieces;
}

void panel_with_holes(Mesh& m, const Frame& f, const std::vector<dvec2>& outline,
                      const std::vector<Rect>& holes, double thickness, double uv_scale) {
  for (const auto& piece : subtract_holes(outline, holes)) m.prism(f, piece, thickness, uv_scale);
}

double hash01(int64_t x, int64_t y, uint32_t seed) {
  uint64_t h = uint64_t(x) * 0x9E3779B97F4A7C15ull ^
               (uint64_t(y) + 0x632BE59BD9B4E019ull) * 0xC2B2AE3D27D4EB4Full;
  h ^= uint64_t(seed) * 0x165667B19E3779F9ull;
  h ^= h >> 33;
  h *= 0xFF51AFD7ED558CCDull;
  h ^= h >> 33;
  h *= 0xC4CEB9FE1A85EC53ull;
  h ^= h >> 33;
  return double(h >> 11) * (1.0 / 9007199254740992.0);
}

double value_noise(double x, double y, uint32_t seed) {
  double fx = std::floor(x), fy = std::floor(y);
  int64_t ix = int64_t(fx), iy = int64_t(fy);
  double tx = x - fx, ty = y - fy;
  tx = tx * tx * (3 - 2 * tx);
  ty = ty * ty * (3 - 2 * ty);
  double a = hash01(ix, iy, seed), b = hash01(ix + 1, iy, seed), c = hash01(ix, iy + 1, seed),
         d = hash01(ix + 1, iy + 1, seed);
  return (a * (1 - tx) + b * tx) * (1 - ty) + (c * (1 - tx) + d * tx) * ty;
}

}  // namespace scenegen
