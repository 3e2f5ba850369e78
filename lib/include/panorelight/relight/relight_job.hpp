// panorelight — the pano-relight job: load a model (model.hpp: SH or CPCA), relight it under a
// light list and/or an environment, write the images, optionally compare them with held-out
// ground truth.
//
// Outputs under out_dir (all atomic; EXRs float32 R G B with pano:* provenance, conventions,
// parameters, light and input hashes; relight.json written last):
//   --each (default): NNNN.exr per light in file order (emissive added once to each),
//                     env.exr for --env (environment + emissive);
//   --sum:            sum.exr = every light + environment + emissive once;
//   --preview:        NNNN.png / env.png / sum.png (sRGB, clamped);
//   --view:           view/NNNN.exr (+ .png) perspective views (view.hpp);
//   --compare DIR:    error/NNNN.exr = |relit − truth| (hit pixels), compare.json (metrics.hpp
//                     conventions) against DIR/NNNN.exr with DIR/heldout.json's lights.
// Point lights use the near-field model (pointlight.hpp) when the folder carries pointlight.bin
// (point_model Auto), and relight.json params name the model used ("point_model").
// Miss pixels are those with A = 0 in the intersection map (points.exr). The intersection map,
// heldout.json and the truth images are refused (exit 2) when stamped with another bake_hash
// than the model's.
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

#include "panorelight/fit/basis.hpp"
#include "panorelight/relight/point_model.hpp"

namespace pano {

struct RelightJob {
  std::string maps_dir;     // OUT/fit or OUT/pack
  std::string lights_file;  // "" = none (then --env or --compare's lights)
  std::string out_dir;
  std::string points_file;  // "" = <maps_dir>/points.exr
  // Point and spot lights: Auto = the near-field model (pointlight.hpp) when
  // <maps_dir>/pointlight.bin exists, else the seed's; Nearfield (pointlight.bin required);
  // Seed (the tile at L = S − P times the falloff, Wong et al.).
  PointModel point_model = PointModel::Auto;
  // Directional lights: "basis" (the model's own, the default) or "nearfield" (pointlight.bin's
  // BRDF x an orthographic shadow map from the panorama surface + the bake's bounces,
  // pointlight.hpp; measured against the bases in the README, not yet the default).
  DirectionalModel directional_model = DirectionalModel::Basis;
  std::string env_file;     // "" = no environment
  std::string compare_dir;  // "" = no comparison
  std::string view;         // "" = no perspective view; else "yaw,pitch,fov,WxH"
  bool clamp = false, preview = false, sum = false;
  double max_rmse = -1;  // < 0: off; else exit 4 when any light's RMSE exceeds it
  std::string tool = "pano-relight";
  bool progress = false;
  uint64_t max_memory = 0;  // --max-memory: refuse before any output above it (0 = no cap)
};

struct RelightResult {
  int images = 0;
  nlohmann::ordered_json summary;  // relight.json's content
};

// relight/relight.json as pano-glview --verify reads it: which models made the images.
// Written by run_relight (RelightResult::summary: provenance, conventions, params, inputs,
// bake_hash, outputs, compare).
struct RelightInfo {
  std::string bake_hash;
  Basis basis = Basis::Sh;
  PointModel point_model = PointModel::Seed;  // Nearfield (pointlight.hpp) or Seed
  nlohmann::ordered_json params = nlohmann::ordered_json::object();
};
// Reads DIR/relight.json. Throws Error IO when missing, BadInput when malformed.
RelightInfo read_relight_info(const std::string& dir);

// --max-memory's estimate of pano-relight (memlimit.hpp): the SH maps read and blocked
// (2 × W·H·3k floats), the point map read and blocked (2 × W·H·4 floats, when used), + one
// accumulator and its output image in flight.
uint64_t relight_memory_estimate(int width, int height, int k, bool points);

// Runs the job. Throws Error: Usage (nothing to relight, --sum with --compare), BadInput
// (mismatched sizes or lights, bad files), IO, Verify (--max-rmse exceeded, after every
// output including compare.json is written).
RelightResult run_relight(const RelightJob& job);

}  // namespace pano
