// The bake manifest (manifest.hpp).
#include "panorelight/bake/manifest.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/metadata.hpp"

namespace pano {

namespace {
constexpr const char* kFormat = "panorelight.bake";
constexpr int kFormatVersion = 1;

std::string num(double v) {
  return fmt::format("{:.17g}", v);
}
}  // namespace

std::string compute_bake_hash(const BakeManifest& m) {
  Hasher h;
  h.add(std::string_view("bake-v1\n"));
  h.add(m.scene_hash + "\n");
  h.add(num(m.eye.x) + "," + num(m.eye.y) + "," + num(m.eye.z) + "\n");
  h.add(mapping_name(m.pano.mapping) + "\n");
  h.add(fmt::format("{}x{}\n", m.pano.width, m.pano.height));
  if (m.pano.oriented()) {  // world-aligned bakes keep the hashes they had before orientations
    const glm::dmat3& r = m.pano.orientation;
    h.add(std::string_view("orientation"));
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 3; ++c) h.add(" " + num(r[c][i]));
    h.add(std::string_view("\n"));
  }
  h.add(m.grid.spec() + "\n");
  h.add(m.params.dump());
  return h.hex();
}

std::string ref_name(size_t i) {
  return fmt::format("ref/{:04d}.exr", i);
}
std::string heldout_name(size_t i) {
  return fmt::format("heldout/{:04d}.exr", i);
}

nlohmann::ordered_json orientation_to_json(const glm::dmat3& r) {
  json rows = json::array();
  for (int i = 0; i < 3; ++i) rows.push_back({r[0][i], r[1][i], r[2][i]});
  return rows;
}

glm::dmat3 orientation_from_json(const nlohmann::ordered_json& j, const std::string& file) {
  auto is_row = [](const json& row) {
    return row.is_array() && row.size() == 3 && row[0].is_number() && row[1].is_number() &&
           row[2].is_number();
  };
  if (!j.is_array() || j.size() != 3 || !is_row(j[0]) || !is_row(j[1]) || !is_row(j[2]))
    throw_input(file, "'orientation' is not three rows of three numbers");
  glm::dmat3 r;
  for (int i = 0; i < 3; ++i)
    for (int c = 0; c < 3; ++c) r[c][i] = j[size_t(i)][size_t(c)].get<double>();
  if (std::string why = rotation_problem(r); !why.empty())
    throw_input(file, "'orientation' is not a rotation: {}", why);
  return r;
}

nlohmann::ordered_json manifest_to_json(const BakeManifest& m, const std::string& tool) {
  json j;
  j["format"] = kFormat;
  j["format_version"] = kFormatVersion;
  j["provenance"] = provenance_json(tool);
  j["bake_hash"] = m.bake_hash;
  j["scene_file"] = m.scene_file;
  j["scene_hash"] = m.scene_hash;
  j["eye"] = {m.eye.x, m.eye.y, m.eye.z};
  j["camera"] = m.camera;
  j["mapping"] = mapping_name(m.pano.mapping);
  j["width"] = m.pano.width;
  j["height"] = m.pano.height;
  j["orientation"] = orientation_to_json(m.pano.orientation);
  j["orientation_camera"] = m.orientation_camera;
  j["has_ref"] = m.has_ref;
  j["ref_count"] = m.has_ref ? m.grid.size() : 0;
  j["heldout_count"] = m.heldout_count;
  j["files"] = {{"points", "points.exr"},
                {"depth", "depth.exr"},
                {"normals", "normals.exr"},
                {"albedo", "albedo.exr"},
                {"emissive", "emissive.exr"},
                {"pointlight", "pointlight.bin (pointlight.hpp)"},
                {"occluders", "occluders.bin (occluders.hpp)"},
                {"ref", "ref/NNNN.exr (grid light index)"},
                {"heldout", "heldout/NNNN.exr + heldout/heldout.json"}};
  j["params"] = m.params;
  j["conventions"] = conventions_json();
  j["grid"] = grid_to_json(m.grid);
  return j;
}

void write_manifest(const std::string& bake_dir, const BakeManifest& m, const std::string& tool) {
  write_json_file(path_join(bake_dir, "manifest.json"), manifest_to_json(m, tool));
}

BakeManifest read_manifest(const std::string& bake_dir) {
  std::string file = path_join(bake_dir, "manifest.json");
  json j = read_json_file(file);
  if (!j.is_object()) throw_input(file, "not a bake manifest (not a JSON object)");
  if (require_string(j, "format", file) != kFormat)
    throw_input(file, "not a bake manifest (format '{}')", j["format"].dump());
  if (require_int(j, "format_version", file) != kFormatVersion)
    throw_input(file, "unsupported bake manifest version {}", j["format_version"].dump());
  BakeManifest m;
  m.scene_file = require_string(j, "scene_file", file);
  m.scene_hash = require_string(j, "scene_hash", file);
  m.bake_hash = require_string(j, "bake_hash", file);
  m.camera = require_string(j, "camera", file);
  const json& eye = require(j, "eye", file);
  if (!eye.is_array() || eye.size() != 3 || !eye[0].is_number() || !eye[1].is_number() ||
      !eye[2].is_number())
    throw_input(file, "'eye' is not an [x, y, z] array");
  m.eye = {eye[0].get<double>(), eye[1].get<double>(), eye[2].get<double>()};
  if (!std::isfinite(m.eye.x) || !std::isfinite(m.eye.y) || !std::isfinite(m.eye.z))
    throw_input(file, "'eye' is not finite");
  try {
    m.pano.mapping = parse_mapping(require_string(j, "mapping", file));
  } catch (const Error& e) {
    throw_input(file, "{}", e.what());
  }
  m.pano.width = require_int(j, "width", file);
  m.pano.height = require_int(j, "height", file);
  if (m.pano.width < 1 || m.pano.height < 1 || m.pano.width > 16384 || m.pano.height > 16384)
    throw_input(file, "panorama size {}x{} out of range", m.pano.width, m.pano.height);
  if (j.contains("orientation")) m.pano.orientation = orientation_from_json(j["orientation"], file);
  if (j.contains("orientation_camera")) {
    m.orientation_camera = require_string(j, "orientation_camera", file);
    if (!m.orientation_camera.empty() && !j.contains("orientation"))
      throw_input(file, "'orientation_camera' without 'orientation'");
  }
  m.grid = grid_from_json(require(j, "grid", file), file);
  const json& has_ref = require(j, "has_ref", file);
  if (!has_ref.is_boolean()) throw_input(file, "'has_ref' is not a boolean");
  m.has_ref = has_ref.get<bool>();
  m.heldout_count = require_int(j, "heldout_count", file);
  if (m.heldout_count < 0) throw_input(file, "'heldout_count' is negative");
  const json& params = require(j, "params", file);
  if (!params.is_object()) throw_input(file, "'params' is not an object");
  m.params = params;
  if (compute_bake_hash(m) != m.bake_hash)
    throw_input(file, "bake_hash {} does not match the manifest's contents", m.bake_hash);
  return m;
}

}  // namespace pano
