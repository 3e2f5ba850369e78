// pano-bake: ray-trace reference panoramas of a glTF scene (bake.hpp does the work).
#include <fmt/format.h>
#include <glm/vec3.hpp>

#include <optional>
#include <string>
#include <vector>

#include "cli.hpp"
#include "panorelight/bake/bake.hpp"
#include "panorelight/core/memlimit.hpp"
#include "panorelight/core/parse.hpp"
#include "panorelight/core/progress.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/lightgrid.hpp"
#include "panorelight/math/panorama.hpp"
#include "panorelight/scene/scene.hpp"

namespace {

struct Options {
  std::string scene, out;
  std::string mapping = "cylindrical";
  std::string size = "1024x256";
  std::string grid = "latlong:16x32";
  std::string camera, eye;
  std::string orient = "default";
  std::vector<std::string> lights;
  std::string light_units = "photometric";
  pano::GiOptions gi;
  std::string compression = "zip:1";
  std::string tiles, tile = "16x16";
  bool no_ref = false;
  std::string max_memory = "none";
  double proxy_error = 0.001;
};

}  // namespace

int main(int argc, char** argv) {
  pano::Cli cli("pano-bake",
                "Ray-trace reference panoramas (one per grid light), depth, "
                "intersection points, normals, albedo and emissive of a glTF scene");
  Options o;
  auto& app = cli.app;
  app.add_option("scene", o.scene, "Scene (.gltf or .glb)")->required();
  cli.deprecated_alias(cli.add_output(o.out, "Output folder (OUT/bake)"), "--out", o.out);
  app.add_option("--mapping", o.mapping, "Panorama mapping: equirect or cylindrical")
      ->check(CLI::IsMember({"equirect", "cylindrical"}));
  app.add_option("--size", o.size, "Panorama size WxH");
  app.add_option("--grid", o.grid,
                 "Light grid: latlong:NTxNP, fibonacci:N, gauss:N or hemi-latlong:NTxNP");
  auto* cam = app.add_option("--camera", o.camera,
                             "Camera node name (default: the scene's first camera; none: the "
                             "centre of the scene's bounds)");
  app.add_option("--eye", o.eye, "Eye position x,y,z (instead of a camera)")->excludes(cam);
  app.add_option("--orient", o.orient,
                 "Panorama axes: camera (the camera node's rotation: the centre column looks "
                 "down its -Z; with --eye, the first camera's), world (the centre column looks "
                 "down world -Z), or default (camera when the eye is a camera's, else world)")
      ->check(CLI::IsMember({"default", "camera", "world"}));
  app.add_option("--lights", o.lights,
                 "Held-out lights rendered to heldout/: a JSON light list, or 'scene' for the "
                 "scene file's own KHR_lights_punctual lights; repeat to merge, in order")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--bounces", o.gi.bounces,
                 "Diffuse interreflections after the first hit, for every grid, held-out and "
                 "environment light (0: direct light only; gi.hpp)")
      ->check(CLI::Range(0, 16));
  app.add_option("--proxy-error", o.proxy_error,
                 "The occluder proxy's simplification bound in metres (occluders.bin: the "
                 "scene's shadow casters for relighting; 0 keeps every triangle; keep it "
                 "below the shadow rays' offset, 1e-4 of the eye distance, or receivers "
                 "shadow themselves)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--gi-seed", o.gi.seed, "Seed of the global-illumination rays (noise checks)");
  app.add_option("--gi-cache", o.gi.cache_points, "Target number of surface cache points")
      ->check(CLI::Range(size_t(16), size_t(1) << 24));
  app.add_option("--gi-gather", o.gi.gather_rays, "Final-gather rays per sample pixel")
      ->check(CLI::Range(1, 1 << 16));
  app.add_option("--gi-cache-rays", o.gi.cache_rays, "Gather rays per cache point")
      ->check(CLI::Range(1, 1 << 16));
  app.add_option("--gi-stride", o.gi.stride,
                 "Final-gather sample spacing in pixels (0: a grid ~256 samples wide)")
      ->check(CLI::Range(0, 64));
  app.add_option("--gi-denoise", o.gi.denoise_levels,
                 "Edge-aware a-trous levels over the final-gather samples")
      ->check(CLI::Range(0, 6));
  app.add_option("--light-units", o.light_units,
                 "Units of the scene's KHR_lights_punctual intensities: photometric (lux, "
                 "candela at 683 lm/W, as glTF and Blender's default export) or unitless (W/m², "
                 "W/sr, as Blender's 'Unitless' export)")
      ->check(CLI::IsMember({"photometric", "unitless"}));
  app.add_flag("--no-ref", o.no_ref, "Do not write the per-light panoramas ref/NNNN.exr");
  app.add_option("--tiles", o.tiles,
                 "Also write the pixel-major tile store (OUT/tiles) during the bake; with "
                 "--no-ref in a single pass");
  app.add_option("--tile", o.tile, "Tile size WxH for --tiles");
  app.add_option("--compression", o.compression,
                 "EXR compression (lossless: zip[:level 1-9], zips, piz, rle, none)")
      ->check(CLI::IsMember(pano::lossless_exr_compressions()));

  app.add_option(
      "--max-memory", o.max_memory,
      "Refuse up front (exit 1, before any output) when the estimated peak memory exceeds this: "
      "none, or bytes with K/M/G suffixes (binary)");

  return cli.run(argc, argv, [&] {
    pano::BakeOptions b;
    b.max_memory = pano::parse_max_memory(o.max_memory);
    b.pano.mapping = pano::parse_mapping(o.mapping);
    pano::parse_size(o.size, b.pano.width, b.pano.height);
    b.grid = o.grid;
    (void)pano::make_grid(o.grid);  // bad spec: usage error before any work
    b.camera = o.camera;
    if (!o.eye.empty()) b.eye = pano::parse_vec3(o.eye);
    b.orient = o.orient == "camera"  ? pano::Orient::Camera
               : o.orient == "world" ? pano::Orient::World
                                     : pano::Orient::Default;
    b.lights = o.lights;
    b.gi = o.gi;
    b.proxy_error_m = o.proxy_error;
    b.light_units =
        o.light_units == "unitless" ? pano::LightUnits::Unitless : pano::LightUnits::Photometric;
    b.write_ref = !o.no_ref;
    b.compression = o.compression;
    b.tiles_dir = o.tiles;
    pano::parse_tile_size(o.tile, b.tile_w, b.tile_h);
    if (o.no_ref && o.tiles.empty() && o.lights.empty())
      cli.warn("--no-ref without --tiles or --lights: only the primary maps are written");
    pano::Progress progress("lights", 0, cli.progress());
    pano::BakeResult r = pano::bake(o.scene, o.out, b, cli.tool(), progress,
                                    [&](const std::string& w) { cli.warn(w); });
    cli.info(fmt::format("{}: {}x{}, {} lights, {} shadow rays, primary {:.2f} s, lights {:.2f} s",
                         o.out, b.pano.width, b.pano.height, r.manifest.grid.size(), r.shadow_rays,
                         r.seconds_primary, r.seconds_lights));
    if (o.gi.bounces > 0)
      cli.info(fmt::format("{}: {} bounces: {} cache points, {} samples, setup {:.2f} s ({})",
                           o.out, o.gi.bounces, r.gi_stats.cache_points, r.gi_stats.samples,
                           r.seconds_gi_setup, r.gi_stats.to_json().dump()));
  });
}
