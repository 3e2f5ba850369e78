// panorelight — the bake manifest (bake/manifest.json), the contract between pano-bake and
// every later stage. It records the scene's content hash, the eye, the panorama mapping and
// size, the light grid (kind, directions, weights), the conventions, and `bake_hash`, the
// identity of this bake (scene hash + every parameter) that later artifacts carry and check.
// "orientation" is the panorama's rotation R (PanoramaSpec::orientation, panorama.hpp) as three
// rows, world = R·V_panorama, and "orientation_camera" the camera it came from ("" = world
// axes); a manifest without them (written before orientations) reads as the identity. R is
// checked to be a rotation on reading, and is part of bake_hash when it is not the identity
// (so world-aligned bakes keep their hashes and downstream artifacts refuse a bake whose
// orientation changed).
//
// bake/ layout (DESIGN.md): manifest.json, points.exr (P.X P.Y P.Z A), depth.exr (Z),
// normals.exr (N.X N.Y N.Z), albedo.exr (R G B), emissive.exr (R G B), ref/NNNN.exr (half RGB,
// NNNN = grid light index, 4+ digits, zero-based), heldout/NNNN.exr + heldout/heldout.json.
#pragma once
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include <string>

#include "panorelight/math/lightgrid.hpp"
#include "panorelight/math/panorama.hpp"

namespace pano {

struct BakeManifest {
  std::string scene_file;  // as given on the command line
  std::string scene_hash;
  glm::dvec3 eye{0};
  std::string camera;              // camera node name, "" when --eye was given
  PanoramaSpec pano;               // pano.orientation: R (identity = world axes)
  std::string orientation_camera;  // camera whose rotation R is, "" = world axes (--orient)
  LightGrid grid;
  bool has_ref = true;  // ref/NNNN.exr written (false for a fused --tiles bake without them)
  int heldout_count = 0;
  std::string bake_hash;  // identity of this bake; computed by compute_bake_hash()
  nlohmann::ordered_json params = nlohmann::ordered_json::object();  // every option used
};

// Hash of scene hash + eye + mapping + size + orientation (when not the identity) + grid spec +
// params.
std::string compute_bake_hash(const BakeManifest& m);

// ref/NNNN.exr name for light i.
std::string ref_name(size_t i);
std::string heldout_name(size_t i);

// A rotation as JSON rows [[R00, R01, R02], [R10, R11, R12], [R20, R21, R22]] (the
// "orientation" of manifests and EXR metadata), and back: not three rows of three finite
// numbers, or not a rotation (panorama.hpp rotation_problem), is Error BadInput naming file.
nlohmann::ordered_json orientation_to_json(const glm::dmat3& r);
glm::dmat3 orientation_from_json(const nlohmann::ordered_json& j, const std::string& file);

nlohmann::ordered_json manifest_to_json(const BakeManifest& m, const std::string& tool);
// Reads and validates OUT/bake/manifest.json (given the bake folder); throws Error BadInput.
BakeManifest read_manifest(const std::string& bake_dir);
void write_manifest(const std::string& bake_dir, const BakeManifest& m, const std::string& tool);

}  // namespace pano
