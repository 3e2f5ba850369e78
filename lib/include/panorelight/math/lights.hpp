// panorelight — light lists (DESIGN.md): directional, point and spot lights.
//   {"lights": [{"type": "directional", "direction": [x,y,z], "color": [r,g,b], "intensity": 1},
//               {"type": "point", "position": [x,y,z], "color": [r,g,b], "intensity": 10,
//                "falloff": "inverse-square" | "inverse" | "none", "range": 0},
//               {"type": "spot", "position": [x,y,z], "spot_direction": [x,y,z],
//                "inner_cone_angle": 0, "outer_cone_angle": 0.785398, ...as point}]}
// `direction` points toward the light (normalised on load; zero length refused). A directional
// light of intensity 1, white, gives a white Lambertian surface facing it the value 1
// (irradiance π). A point light at S lights P along L = S − P with falloff 1/|S−P|²
// (default), 1/|S−P| (the seed's C0/|L|) or none, times colour·intensity.
//
// Spot lights are point lights limited to a cone, as glTF's KHR_lights_punctual defines them:
// `spot_direction` is the direction the spot shines (from S outward, normalised on load), the
// cone angles are in radians from that axis (0 ≤ inner < outer ≤ π/2), and the angular
// attenuation is the extension's: with s = 1/max(0.001, cos(inner) − cos(outer)),
// o = −cos(outer)·s and cd = spot_direction·(P − S)/|P − S|, a = clamp(cd·s + o, 0, 1)².
// `range` > 0 (point and spot) applies the extension's recommended window
// clamp(1 − (|S−P|/range)⁴, 0, 1)² on top of the falloff; 0 (the default) = infinite.
// A spot's "type" stays LightType::Point with `spot` set: everything a point light does
// (tiles looked up along L per pixel) holds, times the cone.
//
// Rectangular area lights ("type": "rect", "position" = its centre S, "u" and "v" = its full
// edge vectors, a parallelogram when they are not perpendicular) emit from the side u × v
// faces, as a Lambertian emitter. They are point lights at S (L, the visibility and the tiles
// taken toward the centre) whose scale is the rectangle's own: with W = ∫ ω dω over the solid
// angle the rectangle subtends at P (Lambert's polygon formula, W = ½ Σ θ_k Γ_k over its
// edges), scale = intensity · L·W · window, 0 where P is not in front of it. Far from it this is
// a point light of intensity · area · cos θ_e / d² (θ_e from the emitter's normal); up close it
// stays finite (|W| ≤ π). L·W is the exact irradiance (over π) of a receiver facing the centre;
// at other normals N the error of (N·L)(L·W) against N·W is second order in size/d. `falloff`
// does not apply (a rect has its own); `range` does.
#pragma once
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace pano {

enum class LightType { Directional, Point };
enum class Falloff { InverseSquare, Inverse, None };

// A spot light's cone (see above) with the extension's attenuation constants precomputed.
struct SpotCone {
  glm::dvec3 axis{0, 0, -1};                       // unit: the direction the spot shines
  double inner = 0.0, outer = 0.7853981633974483;  // radians
  double angle_scale() const;                      // s
  double angle_offset() const;                     // o
  // a for cd = axis·(unit vector from the light to the surface point).
  double attenuation(double cd) const;
};

struct Light {
  LightType type = LightType::Directional;
  glm::dvec3 direction{0, 0, 1};  // directional: unit, toward the light
  glm::dvec3 position{0, 0, 0};   // point
  glm::dvec3 color{1, 1, 1};
  double intensity = 1.0;
  Falloff falloff = Falloff::InverseSquare;
  double range = 0.0;  // point: > 0 = KHR_lights_punctual's window; 0 = infinite
  bool spot = false;   // point light limited to `cone`
  SpotCone cone;
  bool rect = false;           // a rectangular area light (above) centred at `position`
  glm::dvec3 rect_u{1, 0, 0};  // its full edge vectors; it emits toward rect_u × rect_v
  glm::dvec3 rect_v{0, 1, 0};
  // A point light with plain inverse-square falloff: no range, cone or rectangle (the
  // relighters' float fast path: scale = intensity / d²).
  bool plain_point() const;
  // Radiometric scale for a point light at distance d (falloff·window·intensity, no cone);
  // 1·intensity for directional lights.
  double scale_at(double distance) const;
  // The full scale of a point, spot or rect light at a surface point P, given
  // to_light = S − P (not normalised) and d = |S − P|: scale_at(d) times the cone, or the
  // rectangle's intensity · L·W · window.
  double scale_toward(const glm::dvec3& to_light, double d) const;
};

// Same type, geometry, colour, intensity, falloff, range and cone (numbers to `rel`
// relative, at least `rel` absolute).
bool same_light(const Light& a, const Light& b, double rel = 1e-6);

// L·W for a rectangle with edge vectors u, v centred at P + to_light (above), d = |to_light|;
// 0 where P is not in front of it (n·(P − S) ≤ 0, n = u × v).
double rect_factor(const glm::dvec3& u, const glm::dvec3& v, const glm::dvec3& to_light, double d);

// Throws Error BadInput "<what>: spot cone angles ..." naming `file` unless
// 0 ≤ inner < outer ≤ π/2.
void check_cone(const SpotCone& c, const std::string& what, const std::string& file);

std::vector<Light> read_lights(const std::string& path);  // throws Error BadInput/IO
std::vector<Light> parse_lights(const nlohmann::ordered_json& j, const std::string& file);
nlohmann::ordered_json lights_to_json(const std::vector<Light>& lights);
std::string falloff_name(Falloff f);

}  // namespace pano
