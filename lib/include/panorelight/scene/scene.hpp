// panorelight — scenes: a glTF 2.0 file (.gltf with external or data-URI buffers and images,
// or .glb) flattened into world-space triangles with materials and textures.
//
// World frame is glTF's: right-handed, +Y up, metres; node transforms (TRS or matrix) are
// applied, normals by the inverse transpose. The default scene is loaded (all root nodes when
// the file has no scenes/default). Triangles, strips and fans are triangulated; missing
// normals are generated (area-weighted vertex normals per primitive); tangents come from the
// file or are generated from UVs. Buffer and image URIs resolving outside the scene's folder
// are refused. Texture images are decoded with OpenImageIO; base colour, emissive and specular
// colour textures are sRGB-decoded to linear on load (RGB; alpha stays linear), all others
// kept as stored.
//
// Details (lib/src/scene.cpp, gltf_*.cpp): a file with exactly one scene and no "scene" uses
// that scene. Sparse accessors are supported. Morph targets and skins are ignored (the base
// mesh in its node's transform). KHR_texture_transform is applied per texture reference (see
// TextureRef); KHR_mesh_quantization's integer attributes are read (normalized ones mapped to
// [0, 1] / [−1, 1]). A file listing any other extension than these two and
// KHR_materials_emissive_strength, KHR_materials_specular, KHR_materials_ior and
// KHR_lights_punctual in extensionsRequired is refused. KHR_lights_punctual's lights are read
// into Scene::lights (SceneLight; the bake uses them with --lights scene). Generated
// tangents: T along +u, and the bitangent cross(N, T) * w along -v (glTF v runs down the image, so
// -v is the normal map's +Y). Mirrored transforms (negative determinant) swap each triangle's last
// two vertices.
#pragma once
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "panorelight/math/lights.hpp"

namespace pano {

enum class Wrap { Repeat, Clamp, Mirror };
enum class AlphaMode { Opaque, Mask, Blend };

struct Texture {
  int width = 0, height = 0, channels = 0;  // channels 1..4
  std::vector<float> data;                  // linear values, row 0 = top (v = 0)
  Wrap wrap_s = Wrap::Repeat, wrap_t = Wrap::Repeat;
  bool nearest = false;  // magnification filter NEAREST
  // A 1-channel coverage mask (the occluder proxy's, bake/occluders.hpp): it samples as
  // (1, 1, 1, a), a quarter of the memory of the 4-channel texture it stands for.
  bool alpha_only = false;
  // Bilinear lookup at (u, v) in glTF UV space (v down); returns 4 channels (missing: 0,0,0,1;
  // 1-channel textures replicate into RGB, or into A with alpha_only).
  glm::vec4 sample(glm::vec2 uv) const;
};

// KHR_texture_transform, as the extension's implementations and sample model do it (glTF
// issue #1563): uv' = offset + R(rotation)·(scale ⊙ uv) with R = [cos sin; −sin cos] in glTF's
// v-down UV space. Stored as the two rows of the 2x3 affine map; identity when absent. Tangent
// frames stay those of the untransformed UVs (as the glTF sample viewer does).
struct TextureRef {
  int texture = -1;  // index into Scene::textures, −1 = none
  int texcoord = 0;  // TEXCOORD_n set (0 or 1), after the transform's texCoord override
  glm::vec3 row_u{1, 0, 0}, row_v{0, 1, 0};  // u' = row_u·(u, v, 1), v' = row_v·(u, v, 1)
  glm::vec2 apply(glm::vec2 uv) const {
    return {row_u.x * uv.x + row_u.y * uv.y + row_u.z, row_v.x * uv.x + row_v.y * uv.y + row_v.z};
  }
};

// glTF 2.0 pbrMetallicRoughness with the extensions panorelight honours.
struct Material {
  std::string name;
  glm::vec4 base_color_factor{1, 1, 1, 1};
  TextureRef base_color_texture;  // sRGB-decoded
  float metallic_factor = 1, roughness_factor = 1;
  TextureRef metallic_roughness_texture;  // B = metallic, G = roughness
  TextureRef normal_texture;
  float normal_scale = 1;
  glm::vec3 emissive_factor{0, 0, 0};
  TextureRef emissive_texture;  // sRGB-decoded
  float emissive_strength = 1;  // KHR_materials_emissive_strength
  // KHR_materials_specular
  float specular_factor = 1;
  TextureRef specular_texture;  // A channel
  glm::vec3 specular_color_factor{1, 1, 1};
  TextureRef specular_color_texture;  // sRGB-decoded
  float ior = 1.5f;                   // KHR_materials_ior (F0 = ((ior−1)/(ior+1))² = 0.04)
  AlphaMode alpha_mode = AlphaMode::Opaque;
  float alpha_cutoff = 0.5f;
  bool double_sided = false;
};

// A camera node. glTF cameras look down their local −Z with +Y up; orientation is the node's
// world rotation (columns: its +X, +Y, +Z in world), the upper 3x3 of its world matrix with
// scale removed by Gram–Schmidt (the −Z axis kept, then +Y made orthogonal to it). A camera
// whose world matrix is degenerate (an axis of zero length, axes (nearly) coplanar) or
// mirrored (negative determinant) is refused with Error BadInput naming its node.
struct Camera {
  std::string name;             // node name (or camera name when the node has none)
  glm::dvec3 position;          // world
  glm::dmat3 orientation{1.0};  // world-from-camera rotation (PanoramaSpec::orientation)
};

// A light of the file's own (KHR_lights_punctual), in world space and the project's units
// (lights.hpp). The extension's photometric units become radiometric at 683 lm/W (the
// luminous efficacy Blender's exporter and the photometric definition use): a directional
// light of E lux is an irradiance of E/683 W/m², which makes a white Lambertian surface facing
// it E/(683π) bright, so intensity = E/(683π); a point or spot light of I candela
// (I/683 W/sr) gives intensity I/(683π) with inverse-square falloff (and the extension's
// range window when it has a range). So a Blender sun of S W/m² exported in the exporter's
// default ("Standard") lighting mode bakes as Cycles renders it (intensity S/π), and a point
// lamp of P W as P/(4π²). LightUnits::Unitless reads the numbers as W/m² and W/sr instead
// (intensity = value/π): for files exported in Blender's "Unitless" mode, or engines that
// treat the numbers as relative. The light shines along its node's local −Z: a directional
// light's `direction` (toward the light) is that node's world +Z, a spot's axis its world −Z.
struct SceneLight {
  std::string name;  // the light's name, else its node's, else "light<i>"
  int node = -1;     // the node carrying it
  Light light;
};

struct Scene {
  // Vertex attributes, world space, one entry per vertex.
  std::vector<glm::vec3> positions, normals;
  std::vector<glm::vec4> tangents;  // xyz + handedness w; generated when absent
  std::vector<glm::vec2> uv0, uv1;  // zero when absent
  std::vector<glm::vec4> colors;    // COLOR_0 (1,1,1,1 when absent)
  // Triangles (vertex indices) and the material of each (index into materials).
  std::vector<glm::uvec3> triangles;
  std::vector<uint32_t> triangle_material;
  std::vector<Material> materials;  // always at least the glTF default material
  std::vector<Texture> textures;
  std::vector<Camera> cameras;
  std::vector<SceneLight> lights;  // KHR_lights_punctual of the default scene, by node index
  glm::dvec3 bounds_min{0}, bounds_max{0};
  std::string source_hash;  // content hash of the scene file and every file it references
  // Features used by the file but not rendered as a glTF viewer would (unsupported optional
  // extensions, alphaMode BLEND, morph targets, skins); pano-bake prints
  // them as warnings and records them in the manifest.
  std::vector<std::string> warnings;
};

enum class LightUnits { Photometric, Unitless };  // KHR_lights_punctual: see SceneLight

struct LoadOptions {
  LightUnits light_units = LightUnits::Photometric;
  // Refuse declared element counts beyond this many (before any allocation).
  uint64_t max_elements = uint64_t(1) << 31;
  int max_node_depth = 1024;
  // Refuse texture images with more texels than this (before decoding them).
  uint64_t max_texture_texels = uint64_t(1) << 26;  // 8192 x 8192
};

// Loads a .gltf/.glb. Throws Error BadInput (malformed, out-of-range, escaping URI, nothing
// to render) or IO (unreadable) naming the file.
Scene load_scene(const std::string& path, const LoadOptions& opt = {});

}  // namespace pano
