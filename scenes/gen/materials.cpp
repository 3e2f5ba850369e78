// pano-scenegen — materials and shared checks (materials.hpp).
#include "materials.hpp"

#include "panorelight/core/error.hpp"
#include "panorelight/core/metadata.hpp"

namespace scenegen {

json pbr_material(const std::string& name, glm::dvec3 base, double roughness, double metallic,
                  int base_texture) {
  json pbr{{"baseColorFactor", {base.x, base.y, base.z, 1.0}},
           {"metallicFactor", metallic},
           {"roughnessFactor", roughness}};
  if (base_texture >= 0) pbr["baseColorTexture"] = json{{"index", base_texture}};
  return json{{"name", name}, {"pbrMetallicRoughness", pbr}};
}

json surface_material(const std::string& name, const SurfaceOptions& s) {
  json m = pbr_material(name, s.albedo, s.roughness, s.metallic);
  if (s.lambert) add_specular(m, 0.0, {1, 1, 1});
  return m;
}

void add_specular(json& m, double factor, glm::dvec3 c) {
  m["extensions"]["KHR_materials_specular"] =
      json{{"specularFactor", factor}, {"specularColorFactor", {c.x, c.y, c.z}}};
}

void add_emission(json& m, glm::dvec3 f, double strength) {
  m["emissiveFactor"] = {f.x, f.y, f.z};
  m["extensions"]["KHR_materials_emissive_strength"] = json{{"emissiveStrength", strength}};
}

json scene_extras(const std::string& scene, json parameters) {
  json prov = pano::provenance_json("pano-scenegen");
  return json{
      {"pano:provenance", prov},
      {"pano:scene", scene},
      {"pano:parameters", std::move(parameters)},
      {"pano:conventions",
       {{"world_frame", pano::conventions_json()["world_frame"]},
        {"uv", "glTF: v = 0 at the top of the image"},
        {"camera", "node 'viewpoint' is the default eye"}}},
  };
}

void check_surface(const SurfaceOptions& s, const char* what) {
  for (int i = 0; i < 3; ++i)
    if (!(s.albedo[i] >= 0.0 && s.albedo[i] <= 1.0))
      pano::throw_usage("{} albedo must lie in [0, 1]", what);
  if (!(s.roughness >= 0.0 && s.roughness <= 1.0))
    pano::throw_usage("{} roughness must lie in [0, 1]", what);
  if (!(s.metallic >= 0.0 && s.metallic <= 1.0))
    pano::throw_usage("{} metallic must lie in [0, 1]", what);
  if (s.lambert && (s.roughness != 1.0 || s.metallic != 0.0))
    pano::throw_usage("--lambert needs roughness 1 and metallic 0");
}

void check_segments(int segments) {
  if (segments < 4 || segments > 4096 || segments % 2)
    pano::throw_usage("--segments must be even and in [4, 4096] (got {})", segments);
}

}  // namespace scenegen
