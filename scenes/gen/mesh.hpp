// pano-scenegen — triangle-mesh builder for the generated scenes.
//
// Frame: glTF's (right-handed, +Y up, metres). Every primitive is emitted with outward (or,
// for *_inward variants, inward) smooth or flat normals, counter-clockwise front faces seen
// from the side the normal points to, and UVs in glTF's convention (v = 0 at the top of the
// image). Box and panel UVs are in metres divided by `uv_scale`, so a texture repeats every
// `uv_scale` metres. Geometry is computed in double precision and rounded to float once, so
// the bytes do not depend on expression order.
#pragma once
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

namespace scenegen {

using glm::dvec2;
using glm::dvec3;

// Orthonormal-ish local frame: a point is origin + u*a + v*b + w*c.
struct Frame {
  dvec3 origin{0}, u{1, 0, 0}, v{0, 1, 0}, w{0, 0, 1};
};

class Mesh {
 public:
  std::vector<glm::vec3> positions, normals;
  std::vector<glm::vec2> uvs;
  std::vector<uint32_t> indices;

  size_t triangle_count() const { return indices.size() / 3; }
  size_t vertex_count() const { return positions.size(); }
  bool empty() const { return indices.empty(); }

  uint32_t vertex(dvec3 p, dvec3 n, dvec2 uv);
  void triangle(uint32_t a, uint32_t b, uint32_t c);
  // Planar quad p0 p1 p2 p3 (counter-clockwise seen from the front), flat normal, UVs given.
  void quad(dvec3 p0, dvec3 p1, dvec3 p2, dvec3 p3, dvec2 t0, dvec2 t1, dvec2 t2, dvec2 t3);
  // Planar quad with UVs from its size in metres / uv_scale.
  void quad_metric(dvec3 p0, dvec3 p1, dvec3 p2, dvec3 p3, double uv_scale);
  // Axis-aligned box [lo, hi], outward faces (all six unless `skip_bottom`).
  void box(dvec3 lo, dvec3 hi, double uv_scale = 1.0, bool skip_bottom = false);
  // Box with centre, local axes (unit, orthogonal) and half-extents.
  void oriented_box(dvec3 centre, dvec3 ax, dvec3 ay, dvec3 az, dvec3 half, double uv_scale = 1.0);
  // Axis-aligned box seen from inside (normals inward), e.g. a closed room.
  void box_inward(dvec3 lo, dvec3 hi, double uv_scale = 1.0);
  // UV sphere, poles on +/-Y, `segments` around (even, >= 4) and segments/2 rings: exactly
  // 2*segments*(segments/2 - 1) triangles (no degenerate pole triangles), smooth normals
  // (p - centre)/radius, u = longitude / 2pi, v = colatitude / pi.
  void uv_sphere(dvec3 centre, double radius, int segments);
  // As uv_sphere, radius scaled per vertex by `displace(unit_dir)` (normals from the
  // displaced surface by central differences over the grid).
  template <typename F>
  void displaced_sphere(dvec3 centre, double radius, int segments, F displace);
  // Capped cylinder along +Y from base centre, `segments` around: 4*segments triangles.
  void cylinder(dvec3 base, double radius, double height, int segments, double uv_scale = 1.0);
  // Cone frustum (lamp shade) along +Y, open ends, both sides: 4*segments triangles.
  void frustum(dvec3 base, double r0, double r1, double height, int segments);
  // Convex planar polygon (2D points in frame (u, v), counter-clockwise) extruded along w from
  // 0 to `thickness`: a closed prism. UVs from (u, v) / uv_scale on the caps.
  void prism(const Frame& f, const std::vector<dvec2>& poly, double thickness, double uv_scale);
  // Regular grid of quads over a height field y = h(x, z) on [x0,x1]x[z0,z1], nx*nz cells:
  // 2*nx*nz triangles, normals by central differences.
  template <typename F>
  void heightfield(double x0, double x1, double z0, double z1, int nx, int nz, double uv_scale,
                   F h);
  // Parametric surface P(s, t), s in [0,1] (nu cells), t in [0,1] (nv cells): 2*nu*nv
  // triangles, front faces and normals on the side of dP/ds x dP/dt (normals by central
  // differences of P); UV = (s * u_repeat, t * v_repeat).
  template <typename F>
  void grid_surface(int nu, int nv, double u_repeat, double v_repeat, F P);
  // Appends another mesh.
  void append(const Mesh& m);
};

// Axis-aligned 2D rectangle [lo, hi].
struct Rect {
  dvec2 lo, hi;
};

// Clips a convex polygon to the half-plane dot(n, p) <= d (Sutherland-Hodgman).
std::vector<dvec2> clip_halfplane(const std::vector<dvec2>& poly, dvec2 n, double d);
// Splits a convex outline into convex pieces that cover it minus the (disjoint) holes.
std::vector<std::vector<dvec2>> subtract_holes(const std::vector<dvec2>& outline,
                                               const std::vector<Rect>& holes);
// A panel (wall, roof slab) with rectangular openings: the pieces from subtract_holes, each
// extruded as a prism of `thickness` along f.w.
void panel_with_holes(Mesh& m, const Frame& f, const std::vector<dvec2>& outline,
                      const std::vector<Rect>& holes, double thickness, double uv_scale);

// Deterministic hash noise in [0, 1) from integer coordinates and a seed.
double hash01(int64_t x, int64_t y, uint32_t seed);
// Smooth value noise in [0, 1) (bilinear-smoothstep interpolated hash lattice).
double value_noise(double x, double y, uint32_t seed);

}  // namespace scenegen

#include "mesh_impl.hpp"
