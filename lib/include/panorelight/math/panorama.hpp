// panorelight — panorama mappings: pixel (x, y) ↔ world view direction V from the eye E.
// The seed's intersection map is P = E + d·V.
//
// Pixel centres at +0.5; row 0 is the top. Azimuth φ = 2π(x + 0.5)/W − π ∈ (−π, π), so the
// panorama's centre column looks down world −Z (glTF's default camera forward), x growing to
// the right (toward +X at φ = π/2). World frame is glTF's: right-handed, +Y up.
//   equirect (W = 2H):   elevation e = π/2 − π(y + 0.5)/H,
//                        V = (sin φ cos e, sin e, −cos φ cos e)
//   cylindrical (360° around +Y, the seed's 1024x256; square pixels on a unit cylinder):
//                        h = (H/2 − (y + 0.5))·2π/W,  V = normalize(sin φ, h, −cos φ)
//                        (1024x256 spans h ∈ ±π/4, elevation ±38.1°)
//
// Orientation: the formulas above give V in the panorama's own frame, whose axes are a glTF
// camera's: the centre column looks down the frame's −Z (the camera's forward), +Y is up, +X
// to the right. PanoramaSpec::orientation R (a rotation, world-from-panorama, column-major
// glm: columns are the frame's +X, +Y, +Z in world) takes it to the world: V_world = R·V.
// project() applies Rᵀ first, so project(direction(u, v)) = (u, v) for any R. R is the
// identity (world-aligned axes, the formulas read in world coordinates) by default, with
// --eye, and for a camera node without rotation; pano-bake's default for a camera eye is the
// node's world rotation (scene.hpp Camera::orientation, --orient camera|world). R is stamped
// into bake/manifest.json and the bake's EXRs as "orientation": three rows
// [[R00, R01, R02], [R10, R11, R12], [R20, R21, R22]], world = rows · V (manifest.hpp).
// Example: a camera yawed by θ about +Y (θ > 0 turns it left, toward −X) has R = R_y(θ) and
// world azimuth φ_world = φ − θ, so its panorama's column x shows what the world-aligned one
// shows at column x − θW/2π. Only the pixel ↔ view-direction map turns: light directions, SH
// (polar axis world +Z), environment images and the intersection map stay in world
// coordinates; perspective views (view.hpp) are taken in the panorama's own frame.
#pragma once
#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <optional>
#include <string>

namespace pano {

enum class Mapping { Equirect, Cylindrical };

Mapping parse_mapping(const std::string& s);  // throws Error Usage
std::string mapping_name(Mapping m);

struct PanoramaSpec {
  Mapping mapping = Mapping::Cylindrical;
  int width = 1024, height = 256;
  glm::dmat3 orientation{1.0};  // R: world-from-panorama rotation (identity = world-aligned)
  // World direction through pixel coordinates (u, v) in pixel units (centre of pixel x is
  // x + 0.5): R · local_direction(u, v).
  glm::dvec3 direction(double u, double v) const;
  glm::dvec3 pixel_direction(int x, int y) const { return direction(x + 0.5, y + 0.5); }
  // The same in the panorama's own frame (the mapping formulas above, without R).
  glm::dvec3 local_direction(double u, double v) const;
  // Inverse: continuous pixel coordinates of world direction d (any length); nullopt when d
  // is outside the mapping's vertical range (cylindrical) or degenerate.
  std::optional<glm::dvec2> project(const glm::dvec3& d) const;
  // The same for a direction in the panorama's own frame.
  std::optional<glm::dvec2> project_local(const glm::dvec3& d) const;
  bool oriented() const { return orientation != glm::dmat3(1.0); }  // R is not the identity
};

// Checks that r is a rotation (finite, orthonormal to 1e-9, determinant +1); the reason when
// it is not, else "".
std::string rotation_problem(const glm::dmat3& r);

// Parses a panorama size "1024x256" (1..16384 each, parse.hpp's parse_wxh); throws Error Usage.
void parse_size(const std::string& s, int& w, int& h);

}  // namespace pano
