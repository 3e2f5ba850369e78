// pano-scenegen — glTF material objects (pbrMetallicRoughness + KHR extensions).
#pragma once
#include <glm/vec3.hpp>

#include <string>

#include "gltf_writer.hpp"
#include "scenes.hpp"

namespace scenegen {

// A metallic-roughness material; texture < 0 for none.
json pbr_material(const std::string& name, glm::dvec3 base, double roughness, double metallic,
                  int base_texture = -1);
// From SurfaceOptions (adds KHR_materials_specular specularFactor 0 when lambert).
json surface_material(const std::string& name, const SurfaceOptions& s);
// KHR_materials_specular on an existing material.
void add_specular(json& m, double factor, glm::dvec3 colour);
// emissiveFactor + KHR_materials_emissive_strength.
void add_emission(json& m, glm::dvec3 factor, double strength);
// Provenance, parameters and the scene conventions for asset.extras.
json scene_extras(const std::string& scene, json parameters);
// Common option checks (throw pano::Error Usage).
void check_surface(const SurfaceOptions& s, const char* what);
void check_segments(int segments);

}  // namespace scenegen
