// panorelight — interpolation between the lights of a light grid (lightgrid.hpp): for a light
// direction L, up to 4 grid lights and their weights. This is the project's one rule for
// "the floor" (floor.hpp: held-out lights relit from the uncompressed grid samples) and for
// every data-adaptive basis, whose functions are stored sampled at the grid lights
// (DESIGN.md, "Bases"). The GL relighter reproduces it with texture filtering, so it is
// exactly this:
//
// Ring grids (bilinear() == true): latlong:NTxNP and hemi-latlong:NTxNP.
//   φ = atan2(y, x) in [0, 2π), θ from world +Z. The grid is an n_φ × n_θ texture, row j =
//   ring j, column i = light i of the ring (light index j·n_φ + i, lightgrid.hpp's order),
//   sampled bilinearly at
//     u = s·n_φ − ½, v = t·n_θ − ½, s = φ/2π, t = θ/π   (latlong: ring j at t = (j+½)/n_θ)
//   with u periodic (between the last and the first light of a ring) and v clamped to
//   [0, n_θ − 1] (beyond the first/last ring centre, that ring's values: no pole point).
//   = OpenGL GL_LINEAR on that texture with GL_REPEAT in s and GL_CLAMP_TO_EDGE in t.
//   hemi-latlong's rings are uniform not in θ but in θ' = acos(2 cosθ − 1) ∈ [0, π]
//   (lightgrid.cpp maps midpoint rings of θ' to z ≥ 0), so there t = θ'/π: ring j lies at
//   t = (j+½)/n_θ exactly as for latlong. Directions below the horizon (cosθ < 0) give
//   2 cosθ − 1 < −1 and clamp to t = 1, i.e. to the last ring (nearest the horizon).
//   Tap order: (i0, j0), (i1, j0), (i0, j1), (i1, j1), weights (1−fu)(1−fv), fu(1−fv),
//   (1−fu)fv, fu·fv; a tap of weight 0 (clamped rows) becomes index 0; a light that appears
//   twice (n_φ = 1) has its weights summed in its first slot.
//
// Point grids (bilinear() == false): gauss:N and fibonacci:N. Spherical barycentric
//   interpolation over the spherical Delaunay triangulation of the grid directions (= the
//   convex hull of the unit vectors, computed once with Qhull, triangulated facets 'Qt').
//   The weights are the PLANAR barycentric coordinates of the point where the ray from the
//   origin along L meets the plane of the triangle containing L (not spherical areas): w_a ∝
//   det(L, b, c), w_b ∝ det(a, L, c), w_c ∝ det(a, b, L), normalised to sum 1. A function
//   linear in the direction, f(d) = a·d + b over the vertices, is reproduced exactly at the
//   intersection point. Slots: the triangle's vertices in the hull's outward (CCW) order,
//   the 4th slot unused. On an edge or a vertex the weights of the other vertices are 0.
//   Point location: a cube-map table over directions gives, per cell, the triangle holding
//   the cell's centre; from it a visibility walk (terminates on a Delaunay triangulation)
//   reaches L's triangle in a few steps. Deterministic; taps() is thread-safe.
//
// Weights are ≥ 0 and sum to 1 (to float rounding); computed in double, stored as float.
// `dir` need not be normalised (it is, first); a zero or non-finite dir gives light 0.
#pragma once
#include <array>
#include <cstdint>
#include <glm/vec3.hpp>
#include <vector>

#include "panorelight/math/lightgrid.hpp"

namespace pano {

// Up to 4 grid lights and their weights (≥ 0, summing to 1); unused slots have weight 0,
// index 0.
struct GridTaps {
  uint32_t index[4] = {0, 0, 0, 0};
  float weight[4] = {0, 0, 0, 0};
};

class GridInterpolator {
 public:
  // Throws Error BadInput when the hull of a point grid cannot be built (fewer than 4 or
  // coplanar directions).
  explicit GridInterpolator(const LightGrid& grid);

  GridTaps taps(const glm::dvec3& dir) const;   // dir: toward the light, world frame
  bool bilinear() const;                        // true for ring grids (latlong, hemi-latlong)
  size_t size() const { return dirs_.size(); }  // grid lights

  // Point grids: the triangles (light indices, outward CCW); empty for ring grids.
  const std::vector<std::array<uint32_t, 3>>& triangles() const { return tris_; }

  // The bilinear coordinates (u, v) of dir on a ring grid (before wrapping/clamping).
  void ring_coords(const glm::dvec3& dir, double& u, double& v) const;

 private:
  GridTaps ring_taps(const glm::dvec3& d) const;
  GridTaps hull_taps(const glm::dvec3& d) const;
  uint32_t locate(const glm::dvec3& d, uint32_t start) const;  // triangle holding d
  uint32_t cell_of(const glm::dvec3& d) const;

  GridKind kind_;
  int n_theta_ = 0, n_phi_ = 0;
  std::vector<glm::dvec3> dirs_;
  std::vector<std::array<uint32_t, 3>> tris_;
  std::vector<std::array<uint32_t, 3>> nbr_;  // nbr_[t][e]: triangle across edge e (opposite
                                              // vertex e)
  int cells_ = 0;                             // table resolution per cube face
  std::vector<uint32_t> cell_tri_;            // 6·cells² start triangles
};

}  // namespace pano
