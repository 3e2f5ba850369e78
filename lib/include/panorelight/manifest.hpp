// panorelight — the bake manifest (bake/manifest.json), the contract between pano-bake and
// every later stage. It records the scene's content hash, the eye, the panorama mapping and
// size, the light grid (kind, directions, weights), the conventions, and `bake_hash`, the
// identity of this bake (scene hash + every parameter) that later artifacts carry and check.
//
// bake/ layout (DESIGN.md): manifest.json, points.exr (P.X P.Y P.Z A), depth.exr (Z),
// normals.exr (N.X N.Y N.Z), albedo.exr (R G B), emissive.exr (R G B), ref/NNNN.exr (half RGB,
// NNNN = grid light index, 4+ digits, zero-based), heldout/NNNN.exr + heldout/heldout.json.
#pragma once
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include <string>

#include "panorelight/lightgrid.hpp"
#include "panorelight/panorama.hpp"

namespace pano {

struct BakeManifest {
  std::string scene_file;  // as given on the command line
  std::string scene_hash;
  glm::dvec3 eye{0};
  std::string camera;  // camera node name, "" when --eye was given
  PanoramaSpec pano;
  LightGrid grid;
  bool has_ref = true;  // ref/NNNN.exr written (false for a fused --tiles bake without them)
  int heldout_count = 0;
  std::string bake_hash;  // identity of this bake; computed by compute_bake_hash()
  nlohmann::ordered_json params = nlohmann::ordered_json::object();  // every option used
};

// Hash of scene hash + eye + mapping + size + grid spec + params.
std::string compute_bake_hash(const BakeManifest& m);

// ref/NNNN.exr name for light i.
std::string ref_name(size_t i);
std::string heldout_name(size_t i);

nlohmann::ordered_json manifest_to_json(const BakeManifest& m, const std::string& tool);
// Reads and validates OUT/bake/manifest.json (given the bake folder); throws Error BadInput.
BakeManifest read_manifest(const std::string& bake_dir);
void write_manifest(const std::string& bake_dir, const BakeManifest& m, const std::string& tool);

}  // namespace pano
