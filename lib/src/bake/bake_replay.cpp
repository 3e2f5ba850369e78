// Replaying a bake from its manifest (bake_replay.hpp).
#include "panorelight/bake/bake_replay.hpp"

#include <filesystem>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"

namespace fs = std::filesystem;

namespace pano {

uint64_t BakeReplay::render_grid_light(size_t index, float* rgb) const {
  Light l;
  l.type = LightType::Directional;
  l.direction = manifest.grid.dirs.at(index);
  return baker->render(l, rgb);
}

GiOptions gi_options_from_json(const nlohmann::ordered_json& params, const std::string& file) {
  GiOptions g;
  if (!params.contains("gi")) return g;
  const auto& j = params["gi"];
  try {
    g.bounces = j.at("bounces").get<int>();
    g.cache_points = j.at("cache_points").get<size_t>();
    g.cache_rays = j.at("cache_rays").get<int>();
    g.gather_rays = j.at("gather_rays").get<int>();
    g.stride = j.at("stride").get<int>();
    g.filter = j.at("filter").get<double>();
    g.denoise_levels = j.at("denoise_levels").get<int>();
    g.cell_samples = j.at("cell_samples").get<int>();
    g.seed = j.at("seed").get<uint64_t>();
  } catch (const nlohmann::json::exception& e) {
    throw_input(file, "params.gi: {}", e.what());
  }
  // What to_json writes must read back to the same options (else the replay is another bake).
  if (g.to_json() != j) throw_input(file, "params.gi is not what this version of pano-bake writes");
  if (g.bounces < 0 || g.bounces > 16)
    throw_input(file, "params.gi.bounces {} out of range", g.bounces);
  return g;
}

BakeReplay replay_bake(const std::string& bake_dir) {
  BakeReplay r;
  r.bake_dir = bake_dir;
  r.manifest = read_manifest(bake_dir);
  const std::string mf = path_join(bake_dir, "manifest.json");
  const BakeManifest& m = r.manifest;
  const GiOptions gi = gi_options_from_json(m.params, mf);
  if (!fs::exists(m.scene_file))
    throw_input(mf,
                "scene_file '{}' not found (a replay loads the scene the bake was made from, "
                "relative to the working directory)",
                m.scene_file);
  LoadOptions lo;
  if (m.params.contains("khr_light_units") && m.params["khr_light_units"] == "unitless")
    lo.light_units = LightUnits::Unitless;
  r.scene = std::make_unique<Scene>(load_scene(m.scene_file, lo));
  if (r.scene->source_hash != m.scene_hash)
    throw_input(mf, "scene '{}' has changed since the bake (content hash {}, the bake's {})",
                m.scene_file, r.scene->source_hash, m.scene_hash);
  r.baker = std::make_unique<Baker>(*r.scene, m.pano, m.eye);
  r.baker->enable_indirect(*r.scene, gi);
  return r;
}

}  // namespace pano
