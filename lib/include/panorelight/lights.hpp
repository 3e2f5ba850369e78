// panorelight — light lists (DESIGN.md): directional and point lights.
//   {"lights": [{"type": "directional", "direction": [x,y,z], "color": [r,g,b], "intensity": 1},
//               {"type": "point", "position": [x,y,z], "color": [r,g,b], "intensity": 10,
//                "falloff": "inverse-square" | "inverse" | "none"}]}
// `direction` points toward the light (normalised on load; zero length refused). A directional
// light of intensity 1, white, gives a white Lambertian surface facing it the value 1
// (irradiance π). A point light at S lights P along L = S − P with falloff 1/|S−P|²
// (default), 1/|S−P| (the seed's C0/|L|) or none, times colour·intensity.
#pragma once
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace pano {

enum class LightType { Directional, Point };
enum class Falloff { InverseSquare, Inverse, None };

struct Light {
  LightType type = LightType::Directional;
  glm::dvec3 direction{0, 0, 1};  // directional: unit, toward the light
  glm::dvec3 position{0, 0, 0};   // point
  glm::dvec3 color{1, 1, 1};
  double intensity = 1.0;
  Falloff falloff = Falloff::InverseSquare;
  // Radiometric scale for a point light at distance d (falloff·intensity); 1·intensity for
  // directional lights.
  double scale_at(double distance) const;
};

std::vector<Light> read_lights(const std::string& path);  // throws Error BadInput/IO
std::vector<Light> parse_lights(const nlohmann::ordered_json& j, const std::string& file);
nlohmann::ordered_json lights_to_json(const std::vector<Light>& lights);
std::string falloff_name(Falloff f);

}  // namespace pano
