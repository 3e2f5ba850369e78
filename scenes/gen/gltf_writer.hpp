// pano-scenegen — a small deterministic glTF 2.0 writer (nlohmann::ordered_json + one binary
// buffer). The output kind follows the path: "x.gltf" writes x.gltf, x.bin and the textures
// as textures/x_<name>.png beside it (all relative URIs); "x.glb" embeds buffer and images in
// one binary file. Every file is written atomically (temporary + rename), images and the
// buffer before the .gltf, so an interrupted run leaves no .gltf that refers to missing
// files. Same calls -> same bytes: keys keep insertion order, numbers print as the shortest
// round-trip decimal, the buffer is 4-byte aligned with zero padding.
//
// Meshes: POSITION (with min/max), NORMAL, TEXCOORD_0 as float VEC3/VEC3/VEC2; indices
// UNSIGNED_SHORT when the primitive has < 65536 vertices, else UNSIGNED_INT; mode TRIANGLES.
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

#include "mesh.hpp"
#include "textures.hpp"

namespace scenegen {

using json = nlohmann::ordered_json;

class GltfWriter {
 public:
  explicit GltfWriter(std::string path);  // throws pano::Error Usage for other extensions

  // Adds a PNG image + sampler (REPEAT, linear or nearest) + texture; returns the texture index.
  int add_texture(const Texture8& t, bool nearest = false);
  // Adds a material (a glTF material object); returns its index.
  int add_material(json material);
  // Adds a mesh with one primitive per (mesh, material) pair (empty meshes skipped).
  int add_mesh(const std::string& name, const std::vector<std::pair<const Mesh*, int>>& prims);
  // Adds a node; when `root`, it is listed in the scene. Returns the node index.
  int add_node(json node, bool root = true);
  // Adds a perspective camera node at `position` (looking along -Z, glTF's default).
  int add_camera_node(const std::string& name, glm::dvec3 position);
  // asset.extras: provenance, parameters and conventions of the generator.
  void set_extras(json extras) { extras_ = std::move(extras); }

  size_t triangle_count() const { return triangles_; }
  // Writes everything. Throws pano::Error IO naming the file on failure.
  void write();

 private:
  int add_view(const void* data, size_t bytes, int target);
  std::string path_, stem_, dir_;
  bool glb_ = false;
  json doc_;
  json extras_ = json::object();
  std::string bin_;
  std::vector<std::pair<std::string, std::string>> image_files_;  // (relative uri, bytes)
  std::vector<int> roots_;
  size_t triangles_ = 0;
};

}  // namespace scenegen
