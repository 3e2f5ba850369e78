// panorelight — environment lights in light lists (DESIGN.md "Light lists"), kept apart from
// Light (lights.hpp) so no switch over LightType changes:
//   {"type": "environment", "file": "sky.exr", "intensity": 1}
//       radiance from an image in one of envmap.hpp's layouts (equirect — the project's
//       panorama mapping —, or an OpenEXR latlong or cube envmap, chosen as load_env does);
//       `file` is relative to the light list's folder unless absolute. E(ω) = intensity ×
//       the texel holding ω (nearest texel: each texel's cell is the one project_env
//       integrates over, so the bake and pano-relight --env see the same piecewise-constant
//       environment).
//   {"type": "sky", "sun": [x, y, z], "turbidity": 3, "intensity": 1}
//       the Preetham sun and sky (sky.hpp: units, formulas, source; `sun` toward the sun,
//       at or above the horizon; turbidity in [1.7, 10]); the sun disc is a directional light.
// Both take "samples" (hemisphere samples per pixel in the bake, rounded up to a multiple of 16
// that is a square: 16, 64, 144, 256, ...; default 256) and "seed" (default 1) for the bake's
// Monte-Carlo (bake_env.hpp). Radiance is in the project's units: a white Lambertian surface
// under E(ω) has the value (1/π) ∫ E cos dω (envmap.hpp), so pano-relight --env relights it.
// Bad values are Error BadInput (exit 2) naming the list and the light's index: an unknown key
// value, a missing or unreadable file, turbidity outside [1.7, 10], a sun below the horizon,
// samples outside 16..65536.
#pragma once
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <vector>

#include "panorelight/io/image.hpp"
#include "panorelight/math/envmap.hpp"
#include "panorelight/math/lights.hpp"

namespace pano {

enum class EnvKind { File, Sky };

struct EnvLight {
  EnvKind kind = EnvKind::Sky;
  // File: as written in the list, resolved path, content hash, layout and the radiance image.
  std::string file, path, hash;
  EnvLayout layout = EnvLayout::Equirect;
  std::shared_ptr<const Image> image;
  // Sky.
  glm::dvec3 sun{0, 1, 0};
  double turbidity = 3.0;
  double intensity = 1.0;
  int samples = 256;
  uint64_t seed = 1;
};

// A light list's point-like lights and environments, each in file order.
struct LightList {
  std::vector<Light> lights;
  std::vector<EnvLight> envs;
};

// Parses a light list with environment entries (the others as parse_lights does, with the
// same messages and indices); refuses a list with neither. `file` names errors and is the
// folder environment files are relative to.
LightList parse_light_list(const nlohmann::ordered_json& j, const std::string& file);
LightList read_light_list(const std::string& path);  // throws Error BadInput/IO

// Radiance of an environment toward unit ω (× intensity), without a sky's sun disc.
class EnvRadiance {
 public:
  explicit EnvRadiance(const EnvLight& env);
  ~EnvRadiance();
  glm::vec3 operator()(const glm::vec3& w) const;
  // The sky's sun disc as a directional light; false for file environments.
  bool sun(Light& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The entry as JSON (type, file + hash or sun + turbidity, intensity, samples, seed).
nlohmann::ordered_json env_light_to_json(const EnvLight& e);

}  // namespace pano
