// pano-bake's work: eye, outputs, per-light panoramas, held-out lights, manifest (bake.hpp).
#include "panorelight/bake/bake.hpp"
#include "panorelight/bake/heldout_info.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "panorelight/bake/bake_env.hpp"
#include "panorelight/bake/occluders.hpp"
#include "panorelight/bake/pointlight_file.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/memlimit.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/math/env_light.hpp"
#include "panorelight/math/lightgrid.hpp"
#include "panorelight/math/sun_path.hpp"
#include "panorelight/tiles/tiles.hpp"

namespace fs = std::filesystem;

namespace pano {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

json light_json(const Light& l) {
  return lights_to_json({l})["lights"][0];
}

WriteOptions write_opts(PixelType t, const std::string& compression) {
  WriteOptions w;
  w.type = t;
  w.compression = compression;
  // An empty DateTime keeps OIIO from stamping the wall-clock time (same inputs, same bytes).
  w.attributes = {{"DateTime", ""}};
  return w;
}

}  // namespace

glm::dvec3 resolve_eye(const Scene& scene, const std::string& scene_file, const BakeOptions& o,
                       std::string& camera, std::string& source, const WarnFn& warn) {
  camera.clear();
  if (o.eye) {
    const glm::dvec3& e = *o.eye;
    if (!std::isfinite(e.x) || !std::isfinite(e.y) || !std::isfinite(e.z))
      throw_usage("--eye must be finite");
    source = "eye";
    return e;
  }
  if (!o.camera.empty()) {
    for (const Camera& c : scene.cameras)
      if (c.name == o.camera) {
        camera = c.name;
        source = "camera";
        return c.position;
      }
    std::string names;
    for (const Camera& c : scene.cameras) names += (names.empty() ? "'" : ", '") + c.name + "'";
    throw_input(scene_file, "no camera named '{}' (cameras: {})", o.camera,
                names.empty() ? "none" : names);
  }
  if (!scene.cameras.empty()) {
    camera = scene.cameras.front().name;
    source = "camera";
    return scene.cameras.front().position;
  }
  source = "bounds-centre";
  glm::dvec3 e = 0.5 * (scene.bounds_min + scene.bounds_max);
  if (warn)
    warn(
        fmt::format("{}: no camera and no --eye: using the centre of the scene's bounds "
                    "({:.6g}, {:.6g}, {:.6g})",
                    scene_file, e.x, e.y, e.z));
  return e;
}

glm::dmat3 resolve_orientation(const Scene& scene, const std::string& scene_file,
                               const BakeOptions& o, const std::string& camera,
                               std::string& orientation_camera) {
  orientation_camera.clear();
  if (o.orient == Orient::World || (o.orient == Orient::Default && camera.empty()))
    return glm::dmat3(1.0);
  const std::string name = !camera.empty() ? camera : o.camera;
  if (name.empty() && scene.cameras.empty())
    throw_input(scene_file, "--orient camera: the scene has no camera");
  for (const Camera& c : scene.cameras)
    if (name.empty() || c.name == name) {
      orientation_camera = c.name;
      return c.orientation;
    }
  throw_input(scene_file, "--orient camera: no camera named '{}'", name);
}

namespace {

// The held-out lights of --lights sources (BakeOptions::lights), in order.
struct HeldoutLights {
  std::vector<Light> lights;
  std::vector<EnvLight> envs;      // environment and sky entries (env_light.hpp)
  std::vector<std::string> names;  // "scene:<name>" for the scene's own lights, else ""
  // Per light: a sun-path frame's keys (name, case, sun_path, time, azimuth_deg, elevation_deg;
  // math/sun_path.hpp) recorded beside its expanded light in heldout.json, else empty.
  std::vector<json> frame_keys;
  json sources;      // manifest: null, the one file (as before), or the list
  std::string hash;  // the one file's hash, else the lights' JSON's
};

HeldoutLights gather_heldout(const Scene& scene, const std::string& scene_file,
                             const std::vector<std::string>& sources) {
  HeldoutLights h;
  h.sources = nullptr;
  if (sources.empty()) return h;
  for (const std::string& src : sources) {
    if (src == "scene") {
      if (scene.lights.empty())
        throw_input(scene_file, "--lights scene: the file has no KHR_lights_punctual lights");
      for (const SceneLight& l : scene.lights) {
        h.lights.push_back(l.light);
        h.names.push_back("scene:" + l.name);
        h.frame_keys.emplace_back();
      }
    } else {
      const json lj = read_json_file(src);
      LightList list = parse_light_list(lj, src);
      for (EnvLight& e : list.envs) h.envs.push_back(std::move(e));
      // The same expansion parse_light_list made, for the sun-path frames' names and times.
      std::vector<json> keys;
      for (const json& e : expand_sun_paths(lj["lights"], src).entries) {
        const std::string type = e.value("type", "");
        if (type == "environment" || type == "sky") continue;
        json k = json::object();
        if (e.value("case", "") == "sun-path")
          for (const char* key :
               {"name", "case", "sun_path", "time", "azimuth_deg", "elevation_deg"})
            k[key] = e[key];
        keys.push_back(k);
      }
      for (size_t n = 0; n < list.lights.size(); ++n) {
        h.lights.push_back(list.lights[n]);
        h.names.emplace_back();
        h.frame_keys.push_back(n < keys.size() ? keys[n] : json::object());
      }
    }
  }
  if (sources.size() == 1 && sources[0] != "scene") {
    h.sources = sources[0];
    h.hash = hash_file(sources[0]);
  } else {
    h.sources = sources;
    Hasher hs;
    hs.add(lights_to_json(h.lights).dump());
    h.hash = hs.hex();
  }
  return h;
}

// The manifest of the bake before anything is written: scene, eye, orientation, grid, the
// held-out lights (gathered into `held`) and every option that changes a value; its hash.
BakeManifest plan_manifest(const Scene& scene, const std::string& scene_file, const BakeOptions& o,
                           const WarnFn& warn, HeldoutLights& held) {
  BakeManifest m;
  m.scene_file = scene_file;
  m.scene_hash = scene.source_hash;
  m.pano = o.pano;
  m.grid = make_grid(o.grid);
  std::string eye_source;
  m.eye = resolve_eye(scene, scene_file, o, m.camera, eye_source, warn);
  m.pano.orientation = resolve_orientation(scene, scene_file, o, m.camera, m.orientation_camera);
  if (warn)
    for (const std::string& w : scene.warnings) warn(fmt::format("{}: {}", scene_file, w));
  m.has_ref = o.write_ref;
  if (!o.tiles_dir.empty() && (o.tile_w < 1 || o.tile_h < 1 || o.tile_w > 4096 || o.tile_h > 4096))
    throw_usage("tile size {}x{} out of range (1..4096)", o.tile_w, o.tile_h);

  held = gather_heldout(scene, scene_file, o.lights);
  const std::string& lights_hash = held.hash;
  m.heldout_count = int(held.lights.size());

  // Every option that changes a value (not --threads, -q or which files are written).
  m.params = {{"mapping", mapping_name(o.pano.mapping)},
              {"size", fmt::format("{}x{}", o.pano.width, o.pano.height)},
              {"grid", m.grid.spec()},
              {"eye_source", eye_source},
              {"camera", m.camera},
              {"heldout_lights", held.sources},
              {"heldout_lights_hash", lights_hash.empty() ? json(nullptr) : json(lights_hash)},
              {"brdf", "glTF 2.0 Appendix B + KHR_materials_specular; alpha >= 1e-3"},
              {"shadow_offset", "1e-4 * max(t, 0.01 * scene diagonal) along Ng"},
              {"ref_pixel_type", "half"},
              {"compression", o.compression}};
  if (eye_source == "bounds-centre")
    m.params["warning"] = "no camera and no --eye: eye at the centre of the scene's bounds";
  if (!scene.warnings.empty()) m.params["scene_warnings"] = scene.warnings;
  if (!held.envs.empty()) {
    m.params["heldout_environments"] = json::array();
    for (const EnvLight& e : held.envs)
      m.params["heldout_environments"].push_back(env_light_to_json(e));
  }
  // Direct-only bakes keep the manifest (and bake hash) they had before --bounces existed.
  if (o.gi.bounces < 0 || o.gi.bounces > 16)
    throw_usage("--bounces {} out of range (0..16)", o.gi.bounces);
  if (o.gi.bounces > 0) m.params["gi"] = o.gi.to_json();
  if (!(o.proxy_error_m >= 0.0) || !std::isfinite(o.proxy_error_m))
    throw_usage("--proxy-error {}: must be a finite number of metres ≥ 0", o.proxy_error_m);
  m.params["occluder_proxy"] = {
      {"error_m", o.proxy_error_m},
      {"simplifier", "meshoptimizer meshopt_simplify per 2 m cell, borders locked"}};
  if (std::count(o.lights.begin(), o.lights.end(), "scene") > 0)
    m.params["khr_light_units"] =
        o.light_units == LightUnits::Photometric ? "photometric (683 lm/W)" : "unitless";
  m.bake_hash = compute_bake_hash(m);
  return m;
}

// points.exr, depth.exr, normals.exr, albedo.exr and emissive.exr from the primary pass.
void write_primary_maps(const std::string& out_dir, const PrimaryData& d, const json& base_meta,
                        const BakeOptions& o) {
  const int W = o.pano.width, H = o.pano.height;
  auto path = [&](const std::string& rel) { return path_join(out_dir, rel); };
  auto write_map = [&](const std::string& name, std::vector<std::string> ch, const char* what,
                       const std::function<void(size_t, float*)>& fill) {
    Image img(W, H, std::move(ch));
    img.meta = base_meta;
    img.meta["content"] = what;
    const size_t nc = img.channels.size();
    for (size_t i = 0; i < d.count; ++i) fill(i, &img.data[i * nc]);
    write_image(path(name), img, write_opts(PixelType::Float, o.compression));
  };
  write_map("points.exr", {"P.X", "P.Y", "P.Z", "A"}, "world hit point P = E + dV; A = 1 hit",
            [&](size_t i, float* p) {
              p[0] = d.px[i], p[1] = d.py[i], p[2] = d.pz[i], p[3] = d.hit[i] ? 1.0f : 0.0f;
            });
  write_map("depth.exr", {"Z"}, "distance |P - E| (inf on miss)",
            [&](size_t i, float* p) { p[0] = d.depth[i]; });
  write_map("normals.exr", {"N.X", "N.Y", "N.Z"}, "unit shading normal, world, viewer side",
            [&](size_t i, float* p) { p[0] = d.nx[i], p[1] = d.ny[i], p[2] = d.nz[i]; });
  write_map("albedo.exr", {"R", "G", "B"}, "base colour incl. texture and COLOR_0, linear",
            [&](size_t i, float* p) {
              p[0] = d.albedo[i].x, p[1] = d.albedo[i].y, p[2] = d.albedo[i].z;
            });
  write_map("emissive.exr", {"R", "G", "B"},
            "emissive radiance (factor * texture * strength), linear", [&](size_t i, float* p) {
              p[0] = d.emissive[i].x, p[1] = d.emissive[i].y, p[2] = d.emissive[i].z;
            });
}

// heldout/heldout.json: the held-out lights and environments the bake rendered.
void write_heldout_json(const std::string& out_dir, const HeldoutLights& held,
                        const std::string& bake_hash, const json& env_entries,
                        const std::string& tool) {
  HeldoutInfo h;
  h.tool = tool;
  h.bake_hash = bake_hash;
  h.lights_file = held.sources;
  h.lights_hash = held.hash;
  h.lights = held.lights;
  h.light_entries = lights_to_json(held.lights)["lights"];
  for (size_t i = 0; i < held.lights.size(); ++i) {
    if (!held.names[i].empty()) h.light_entries[i]["name"] = held.names[i];
    for (auto it = held.frame_keys[i].begin(); it != held.frame_keys[i].end(); ++it)
      h.light_entries[i][it.key()] = it.value();
    h.files.push_back(heldout_name(i));
  }
  if (!held.envs.empty())
    for (const json& e : env_entries) h.environments.push_back({"", "", 1, "", e});
  write_json_file(path_join(out_dir, "heldout/heldout.json"), heldout_info_to_json(h));
}

// The fused tile store (pano-bake --tiles): tile-major, each tile rendering every grid light
// over its rows (16-pixel row segments are coherent packets), written as soon as it is
// complete. Returns the shadow rays traced.
uint64_t bake_fused_tiles(const Baker& baker, const BakeManifest& m, const BakeOptions& o,
                          const TileLayout& layout, const std::string& out_dir,
                          const std::string& tool, Progress& progress) {
  const int W = o.pano.width;
  const size_t ntiles = layout.tile_count();
  std::atomic<uint64_t> rays{0};
  // Tile-major: each tile renders every grid light over its rows (16-pixel row segments
  // are coherent packets) and is written as soon as it is complete.
  TileStoreWriter writer(o.tiles_dir, layout, m, tool);
  writer.set_bake_dir(out_dir);
  writer.set_params({{"tile", fmt::format("{}x{}", o.tile_w, o.tile_h)}, {"fused", true}});
  const size_t nl = m.grid.size();
  // With bounces, each grid light's final gather once (sample count x 3 floats per light).
  std::vector<RgbVector> gathered(baker.indirect() ? nl : 0);
  tbb::parallel_for(size_t(0), gathered.size(), [&](size_t j) {
    Light l;
    l.direction = m.grid.dirs[j];
    uint64_t r = 0;
    gathered[j] = baker.indirect()->gather(l, &r);
    rays += r;
  });
  tbb::parallel_for(size_t(0), ntiles, [&](size_t t) {
    int x0, y0, tw, th;
    layout.tile_rect(t, x0, y0, tw, th);
    std::vector<float> tile(size_t(tw) * th * nl * 3), row(size_t(tw) * 3);
    uint64_t r = 0;
    for (size_t j = 0; j < nl; ++j) {
      Light l;
      l.direction = m.grid.dirs[j];
      for (int y = 0; y < th; ++y) {
        size_t begin = size_t(y0 + y) * W + x0;
        r += baker.render_range(l, begin, begin + tw, row.data(),
                                gathered.empty() ? nullptr : &gathered[j]);
        for (int x = 0; x < tw; ++x) {
          float* dst = &tile[((size_t(y) * tw + x) * nl + j) * 3];
          dst[0] = row[3 * x], dst[1] = row[3 * x + 1], dst[2] = row[3 * x + 2];
        }
      }
    }
    writer.write_tile(t, tile.data());
    rays += r;
    progress.advance();
  });
  writer.commit();
  return rays;
}

}  // namespace

uint64_t bake_memory_estimate(int width, int height, size_t grid_lights, bool tiles, int tile_w,
                              int tile_h, int threads) {
  const uint64_t px = uint64_t(width) * uint64_t(height);
  const uint64_t t = uint64_t(std::max(threads, 1));
  // hit + depth + 18 float arrays + BRDF parameters + albedo + emissive.
  const uint64_t per_pixel = 1 + 4 + 18 * 4 + sizeof(BrdfParams) + 2 * 12;
  uint64_t est = px * per_pixel + px * 16;  // + the largest primary map (points, 4 floats)
  est += t * px * 12 * 2;                   // per thread: RGB float panorama + encode copy
  if (tiles) est += t * uint64_t(tile_w) * uint64_t(tile_h) * grid_lights * 12;
  return est;
}

BakeResult bake_scene(const Scene& scene, const std::string& scene_file, const std::string& out_dir,
                      const BakeOptions& o, const std::string& tool, Progress& progress,
                      const WarnFn& warn) {
  check_lossless_exr_compression(o.compression);
  BakeResult res;
  HeldoutLights held;
  res.manifest = plan_manifest(scene, scene_file, o, warn, held);
  BakeManifest& m = res.manifest;
  const std::vector<Light>& heldout = held.lights;

  check_max_memory(
      scene_file,
      bake_memory_estimate(o.pano.width, o.pano.height, m.grid.size(), !o.tiles_dir.empty(),
                           o.tile_w, o.tile_h, thread_count()),
      o.max_memory,
      fmt::format("{}x{} pixels, {} threads", o.pano.width, o.pano.height, thread_count()));

  // Output folder; an old manifest goes first so a failed run never looks finished.
  make_dirs(out_dir);
  check_writable_dir(out_dir);
  std::error_code ec;
  fs::remove(fs::path(out_dir) / "manifest.json", ec);
  if (o.write_ref) make_dirs(path_join(out_dir, "ref"));
  if (!heldout.empty() || !held.envs.empty()) make_dirs(path_join(out_dir, "heldout"));
  // Temporaries a killed (kill -9) earlier run left behind.
  for (const char* sub : {"", "ref", "heldout"}) remove_stale_temporaries(path_join(out_dir, sub));

  auto t0 = std::chrono::steady_clock::now();
  Baker baker(scene, m.pano, m.eye);
  res.seconds_primary = seconds_since(t0);
  auto tg = std::chrono::steady_clock::now();
  baker.enable_indirect(scene, o.gi);
  res.seconds_gi_setup = seconds_since(tg);
  if (baker.indirect()) res.gi_stats = baker.indirect()->stats();
  const PrimaryData& d = baker.primary();
  const int W = o.pano.width, H = o.pano.height;

  json base_meta;
  base_meta["provenance"] = provenance_json(tool);
  base_meta["conventions"] = conventions_json();
  base_meta["bake_hash"] = m.bake_hash;
  base_meta["scene_hash"] = m.scene_hash;
  base_meta["eye"] = {m.eye.x, m.eye.y, m.eye.z};
  base_meta["mapping"] = mapping_name(o.pano.mapping);
  base_meta["orientation"] = orientation_to_json(m.pano.orientation);
  base_meta["params"] = m.params;

  write_primary_maps(out_dir, d, base_meta, o);
  auto path = [&](const std::string& rel) { return path_join(out_dir, rel); };

  // The near-field point-light model: per-pixel surface and BRDF, and the GI operators.
  {
    json pm;
    pm["provenance"] = provenance_json(tool);
    pm["conventions"] = conventions_json();
    write_pointlight(path(kPointLightFile),
                     make_pointlight_maps(d, baker.indirect(), baker.tracer(), m.bake_hash), pm);
  }
  // The occluder proxy: the geometry that casts the panorama's shadows (occluders.hpp).
  {
    json om;
    om["provenance"] = provenance_json(tool);
    om["conventions"] = conventions_json();
    write_occluders(path(kOccludersFile), build_occluders(scene, o.proxy_error_m, m.bake_hash), om);
  }

  // Per-light panoramas: lights in parallel (each written as soon as it is shaded), pixels
  // in parallel within a light. Each value depends only on its light and pixel.
  auto t1 = std::chrono::steady_clock::now();
  const size_t ngrid = o.write_ref ? m.grid.size() : 0;
  const size_t total = ngrid + heldout.size();
  TileLayout layout;
  if (!o.tiles_dir.empty()) {
    layout.width = W;
    layout.height = H;
    layout.tile_w = o.tile_w;
    layout.tile_h = o.tile_h;
    layout.lights = m.grid.size();
  }
  const size_t ntiles = o.tiles_dir.empty() ? 0 : layout.tile_count();
  progress.set_total(total + ntiles, "lights");
  std::atomic<uint64_t> rays{0};
  auto render_one = [&](size_t j) {
    bool is_ref = j < ngrid;
    Light l;
    if (is_ref) {
      l.type = LightType::Directional;
      l.direction = m.grid.dirs[j];
    } else {
      l = heldout[j - ngrid];
    }
    Image img(W, H, {"R", "G", "B"});
    rays += baker.render(l, img.data.data());
    img.meta = base_meta;
    json lj = light_json(l);
    if (is_ref) {
      lj["grid_index"] = j;
      lj["weight"] = m.grid.weights[j];
      img.meta["content"] = "value under grid light (emissive excluded)";
    } else {
      lj["heldout_index"] = j - ngrid;
      img.meta["content"] = "ground truth under held-out light (emissive excluded)";
    }
    img.meta["light"] = lj;
    if (is_ref)
      write_image(path(ref_name(j)), img, write_opts(PixelType::Half, o.compression));
    else
      write_image(path(heldout_name(j - ngrid)), img, write_opts(PixelType::Float, o.compression));
    progress.advance();
  };
  tbb::parallel_for(size_t(0), total, [&](size_t j) { render_one(j); });

  if (ntiles > 0) rays += bake_fused_tiles(baker, m, o, layout, out_dir, tool, progress);
  // Held-out environments (bake_env.hpp): after the lights, each in parallel over its pixels.
  uint64_t env_rays = 0;
  const json env_entries =
      held.envs.empty()
          ? json::array()
          : bake_environments(baker, held.envs, out_dir, base_meta, o.compression, &env_rays);
  rays += env_rays;
  progress.finish();
  res.shadow_rays = rays;
  res.seconds_lights = seconds_since(t1);

  if (!heldout.empty() || !held.envs.empty())
    write_heldout_json(out_dir, held, m.bake_hash, env_entries, tool);
  write_manifest(out_dir, m, tool);  // last: its existence means the bake is complete
  return res;
}

BakeResult bake(const std::string& scene_file, const std::string& out_dir, const BakeOptions& o,
                const std::string& tool, Progress& progress, const WarnFn& warn) {
  LoadOptions lo;
  lo.light_units = o.light_units;
  Scene scene = load_scene(scene_file, lo);
  return bake_scene(scene, scene_file, out_dir, o, tool, progress, warn);
}

}  // namespace pano
