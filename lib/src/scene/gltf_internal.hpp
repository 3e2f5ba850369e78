// panorelight — internals of the glTF loader (scene.hpp), shared by scene.cpp, gltf_io.cpp,
// gltf_accessor.cpp, gltf_material.cpp and scene_geometry.cpp. Not a public header.
//
// Every check names the element it is about ("accessor 7: ...", "node 3: ...") and throws
// Error BadInput with the scene file; nothing is allocated from a declared count before the
// count has been checked against the data that backs it.
#pragma once
#include <tiny_gltf.h>
#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "panorelight/scene/scene.hpp"

namespace pano::gltf {

// A loaded glTF model with what the loader collected on the way.
struct LoadedModel {
  tinygltf::Model model;
  std::map<int, std::vector<unsigned char>> raw_images;  // image index -> encoded bytes
  std::string source_hash;            // scene file bytes, then every external file read, in order
  std::vector<std::string> warnings;  // for Scene::warnings (from check_schema)
};

// Reads the file, pre-validates what tinygltf would trust (URIs, image bufferViews), and runs
// tinygltf with file-system callbacks confined to the scene's folder and an image loader that
// keeps the encoded bytes. Throws Error IO (unreadable) or BadInput.
LoadedModel read_gltf(const std::string& path);

// ---- the glTF 2.0 core schema (gltf_schema.cpp) -------------------------------------------

// Refuses (Error BadInput) what the Khronos glTF-Validator reports as a schema error in the
// glTF JSON `j`: wrong JSON types, missing required properties, negative or non-integer
// indices, out-of-range numbers, wrong array lengths, duplicates, naming the property by its
// JSON path ("materials[0].pbrMetallicRoughness: expected an object, got an array"). What the
// validator only warns about (properties glTF does not define, enum values it does not list)
// and empty arrays are appended to `warnings`.
void check_schema(const nlohmann::json& j, const std::string& file,
                  std::vector<std::string>& warnings);

// ---- accessors (gltf_accessor.cpp) --------------------------------------------------------

// What an attribute may be stored as.
struct AccessorRule {
  const char* what;             // "POSITION", "indices", ...
  std::vector<int> types;       // TINYGLTF_TYPE_*
  std::vector<int> components;  // TINYGLTF_COMPONENT_TYPE_*
  bool integers_normalized;     // integer components must be normalized (UVs, colours)
};

// The extensions panorelight implements (a file may list them in extensionsRequired).
bool supported_required_extension(const std::string& e);

// Validates accessor `index` against `rule`, its bufferView and buffer (and its sparse part).
// Returns its element count.
uint64_t check_accessor(const tinygltf::Model& m, int index, const AccessorRule& rule,
                        const std::string& file, uint64_t max_elements);

// Reads a validated accessor as floats (normalized integers mapped to [0,1] / [-1,1]),
// `ncomp` floats per element; non-finite values are refused.
std::vector<float> read_floats(const tinygltf::Model& m, int index, const std::string& file);
// Reads a validated SCALAR unsigned-integer accessor.
std::vector<uint32_t> read_indices(const tinygltf::Model& m, int index, const std::string& file);

// ---- materials and textures (gltf_material.cpp) -------------------------------------------

// Converts every glTF material (same indices) into `scene.materials`, decoding the textures
// they use into `scene.textures`.
void load_materials(const LoadedModel& lm, Scene& scene, const std::string& file,
                    uint64_t max_texels);
// Decodes an encoded image (PNG, JPEG, ... via OpenImageIO from memory) to float, row 0 top;
// `hint` (MIME type or URI) names the format when the magic bytes do not.
Texture decode_image(const std::vector<unsigned char>& bytes, const std::string& label,
                     const std::string& hint, const std::string& file, uint64_t max_texels);

// ---- KHR_lights_punctual (gltf_lights.cpp) ------------------------------------------------

// The light node `node_index` carries (its KHR_lights_punctual extension), placed by the
// node's world transform, or none when the node has no light. Throws BadInput for a light
// index out of range, an unknown type, negative or non-finite values, bad cone angles or a
// transform that collapses the light's direction.
std::optional<SceneLight> node_light(const tinygltf::Model& m, int node_index,
                                     const glm::dmat4& world, LightUnits units,
                                     const std::string& file);

// ---- geometry (scene_geometry.cpp) --------------------------------------------------------

// Area-weighted vertex normals of triangles `tris` over `pos` (vertices with no area: 0).
std::vector<glm::vec3> vertex_normals(const std::vector<glm::vec3>& pos,
                                      const std::vector<glm::uvec3>& tris);
// Tangents from UVs: per-triangle accumulation, Gram-Schmidt against the normal, handedness.
std::vector<glm::vec4> vertex_tangents(const std::vector<glm::vec3>& pos,
                                       const std::vector<glm::vec3>& nrm,
                                       const std::vector<glm::vec2>& uv,
                                       const std::vector<glm::uvec3>& tris);

}  // namespace pano::gltf
