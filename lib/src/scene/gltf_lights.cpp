// KHR_lights_punctual: a node's light in world space and the project's units (scene.hpp's
// SceneLight states the unit conversion; lights.hpp the light model and the spot cone).
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include <cmath>
#include <numbers>

#include "gltf_internal.hpp"
#include "panorelight/core/error.hpp"

namespace pano::gltf {
namespace {

constexpr double kLumensPerWatt = 683.0;

bool finite_vec(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// The world-space unit vector of the node's local axis `local`; refuses a degenerate one.
glm::dvec3 world_axis(const glm::dmat4& world, const glm::dvec3& local, const std::string& what,
                      const std::string& file) {
  glm::dvec3 a = glm::dmat3(world) * local;
  double n = glm::length(a);
  if (!(n > 1e-12) || !std::isfinite(n))
    throw_input(file, "{}: the node's transform collapses the light's direction", what);
  return a / n;
}

}  // namespace

std::optional<SceneLight> node_light(const tinygltf::Model& m, int node_index,
                                     const glm::dmat4& world, LightUnits units,
                                     const std::string& file) {
  const tinygltf::Node& node = m.nodes[size_t(node_index)];
  auto ext = node.extensions.find("KHR_lights_punctual");
  if (ext == node.extensions.end()) return std::nullopt;
  const std::string at = fmt::format("nodes[{}].extensions.KHR_lights_punctual", node_index);
  const tinygltf::Value& v = ext->second;
  if (!v.IsObject() || !v.Has("light") || !v.Get("light").IsInt())
    throw_input(file, "{}.light: expected an integer ≥ 0", at);
  const int li = v.Get("light").GetNumberAsInt();
  if (li < 0 || size_t(li) >= m.lights.size())
    throw_input(file, "{}.light: light {} out of range ({} lights)", at, li, m.lights.size());
  const tinygltf::Light& gl = m.lights[size_t(li)];
  const std::string what = fmt::format("KHR_lights_punctual.lights[{}]", li);

  SceneLight out;
  out.node = node_index;
  out.name = !gl.name.empty()     ? gl.name
             : !node.name.empty() ? node.name
                                  : fmt::format("light{}", li);
  Light& L = out.light;
  if (!gl.color.empty()) {
    if (gl.color.size() != 3) throw_input(file, "{}.color: expected 3 numbers", what);
    L.color = {gl.color[0], gl.color[1], gl.color[2]};
    if (!finite_vec(L.color) || L.color.x < 0 || L.color.y < 0 || L.color.z < 0)
      throw_input(file, "{}.color: components must be finite and ≥ 0", what);
  }
  if (!std::isfinite(gl.intensity) || gl.intensity < 0)
    throw_input(file, "{}.intensity: must be finite and ≥ 0, got {}", what, gl.intensity);
  // lux or candela → ours (scene.hpp): 683 lm/W, then 1/π (irradiance π = value 1).
  const double lm_per_w = units == LightUnits::Photometric ? kLumensPerWatt : 1.0;
  L.intensity = gl.intensity / (lm_per_w * std::numbers::pi);
  if (gl.type == "directional") {
    L.type = LightType::Directional;
    L.direction = world_axis(world, {0, 0, 1}, what, file);  // toward the light: local +Z
  } else if (gl.type == "point" || gl.type == "spot") {
    L.type = LightType::Point;
    L.falloff = Falloff::InverseSquare;
    L.position = glm::dvec3(world[3]);
    if (!finite_vec(L.position)) throw_input(file, "{}: position is not finite", what);
    if (!std::isfinite(gl.range) || gl.range < 0)
      throw_input(file, "{}.range: must be finite and > 0", what);
    L.range = gl.range;  // tinygltf: 0 when absent (infinite)
    if (gl.type == "spot") {
      L.spot = true;
      L.cone.axis = world_axis(world, {0, 0, -1}, what, file);
      L.cone.inner = gl.spot.innerConeAngle;
      L.cone.outer = gl.spot.outerConeAngle;
      check_cone(L.cone, what + ".spot", file);
    }
  } else {
    throw_input(file, "{}.type: '{}' is not directional, point or spot", what, gl.type);
  }
  return out;
}

}  // namespace pano::gltf
