// panorelight — light grids: the directions the bake lights the scene from, each with its
// solid-angle quadrature weight (Σ w = 4π, or 2π for upper-hemisphere grids).
//
// Directions are unit vectors toward the light, world frame. Polar angle θ is measured from
// world +Z (the SH polar axis, sh.hpp), azimuth φ = atan2(y, x).
//   latlong:NTxNP       n_θ midpoint rings θ_j = (j + 1/2)π/n_θ, n_φ directions per ring at
//                       φ_i = 2π(i + 1/2)/n_φ; Fejér's first-rule weights
//                       w_j = (2/n_θ)[1 − 2 Σ_{m=1..⌊n_θ/2⌋} cos(2mθ_j)/(4m²−1)] · 2π/n_φ,
//                       exact for every Y_i·Y_j of band ≤ L when n_θ, n_φ ≥ 2L+1.
//   gauss:N             N Gauss–Legendre rings in cosθ × 2N azimuths, exact to degree 2N−1.
//   fibonacci:N         spherical Fibonacci points, equal weights 4π/N (not exact).
//   hemi-latlong:NTxNP  the upper hemisphere z ≥ 0 (θ ∈ [0, π/2]) with midpoint rings and
//                       Fejér weights mapped to [0, π/2]; Σ w = 2π. Ill-conditioned for SH.
// Order: ring-major (θ outer, φ inner) for ring grids; index order for Fibonacci.
#pragma once
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace pano {

enum class GridKind { LatLong, Gauss, Fibonacci, HemiLatLong };

struct LightGrid {
  GridKind kind = GridKind::LatLong;
  int n_theta = 0, n_phi = 0;  // ring grids; for Fibonacci n_theta = N, n_phi = 1
  std::vector<glm::dvec3> dirs;
  std::vector<double> weights;
  std::string spec() const;  // canonical spec, e.g. "latlong:16x32"
  size_t size() const { return dirs.size(); }
  bool hemisphere() const { return kind == GridKind::HemiLatLong; }
  // The highest band whose products the grid integrates exactly (−1 if none, e.g. Fibonacci).
  int exact_band() const;
};

// Parses "latlong:16x32", "fibonacci:512", "gauss:8", "hemi-latlong:8x32".
// Throws Error Usage with a clear message on a bad spec (sizes must be 1..4096).
LightGrid make_grid(const std::string& spec);

// {"kind", "spec", "count", "directions": [[x,y,z]...], "weights": [...]}
nlohmann::ordered_json grid_to_json(const LightGrid& g);
// Parses and checks (directions unit, weights positive and finite, counts agree). Throws
// Error BadInput naming `file`.
LightGrid grid_from_json(const nlohmann::ordered_json& j, const std::string& file);

}  // namespace pano
