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
// The panorama axes are world-aligned whatever the camera's orientation; only its position
// is used as E.
#pragma once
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
  // Direction through pixel coordinates (u, v) in pixel units (centre of pixel x is x + 0.5).
  glm::dvec3 direction(double u, double v) const;
  glm::dvec3 pixel_direction(int x, int y) const { return direction(x + 0.5, y + 0.5); }
  // Inverse: continuous pixel coordinates of direction d; nullopt when d is outside the
  // mapping's vertical range (cylindrical) or degenerate.
  std::optional<glm::dvec2> project(const glm::dvec3& d) const;
};

// Parses "1024x256" (1..16384 each); throws Error Usage.
void parse_size(const std::string& s, int& w, int& h);

}  // namespace pano
