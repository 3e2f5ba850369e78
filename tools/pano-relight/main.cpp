// pano-relight — CPU relighting of SH maps under directional, point and environment lights,
// with optional comparison against held-out ground truth (lib: relight_job.hpp).
#include "cli.hpp"
#include "panorelight/core/memlimit.hpp"
#include "panorelight/relight/relight_job.hpp"

int main(int argc, char** argv) {
  pano::Cli cli("pano-relight",
                "Relight SH maps (OUT/fit or OUT/pack) under lights and environments on the CPU");
  pano::RelightJob job;
  bool each = false;
  auto& app = cli.app;
  app.add_option("maps", job.maps_dir, "SH maps folder: OUT/fit or OUT/pack")->required();
  app.add_option("--lights", job.lights_file,
                 "Light list JSON (default: heldout.json's lights with --compare)");
  cli.deprecated_alias(cli.add_output(job.out_dir, "Output folder (OUT/relight)"), "--out",
                       job.out_dir);
  app.add_option("--points", job.points_file,
                 "Intersection map P.X P.Y P.Z A (default: <maps>/points.exr)");
  std::string point_model = "auto";
  app.add_option("--point-model", point_model,
                 "Point and spot lights: auto (nearfield when the folder has pointlight.bin), "
                 "nearfield (direct BRDF, shadows from the panorama surface, the bake's bounces) "
                 "or seed (the tile at L = S - P times the falloff)")
      ->check(CLI::IsMember({"auto", "nearfield", "seed"}))
      ->capture_default_str();
  std::string directional_model = "basis";
  app.add_option("--directional-model", directional_model,
                 "Directional lights: basis (the folder's SH or CPCA model) or nearfield "
                 "(pointlight.bin: BRDF, an orthographic shadow map from the panorama surface, the "
                 "bake's bounces)")
      ->check(CLI::IsMember({"basis", "nearfield"}))
      ->capture_default_str();
  app.add_option(
      "--env", job.env_file,
      "Environment radiance (linear): equirect image (.exr, .hdr; panorama.hpp's mapping), or an "
      "OpenEXR envmap (cube or latlong, by its envmap attribute)");
  app.add_option("--compare", job.compare_dir,
                 "Held-out folder (NNNN.exr + heldout.json) to compare against");
  app.add_option("--max-rmse", job.max_rmse,
                 "With --compare: exit 4 when any light's RMSE exceeds this (negative = off)");
  app.add_flag("--clamp", job.clamp, "Clamp negative values to 0 (else kept and reported)");
  app.add_flag("--preview", job.preview, "Also write sRGB PNG previews");
  app.add_option("--view", job.view,
                 "Perspective view yaw,pitch,fov,WxH (degrees), e.g. 0,0,90,640x480");
  auto* o_each = app.add_flag("--each", each, "One image per light in file order (default)");
  auto* o_sum = app.add_flag("--sum", job.sum, "One image: all lights + environment summed");
  o_each->excludes(o_sum);
  std::string max_memory = "none";
  app.add_option("--max-memory", max_memory,
                 "Refuse up front (exit 1, before any output) when the estimated peak memory "
                 "exceeds this: none, or bytes with K/M/G suffixes (binary)");
  return cli.run(argc, argv, [&] {
    job.point_model = pano::parse_point_model(point_model);
    job.directional_model = pano::parse_directional_model(directional_model);
    job.max_memory = pano::parse_max_memory(max_memory);
    job.progress = cli.progress();
    pano::run_relight(job);
  });
}
