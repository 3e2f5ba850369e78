// panorelight — the floor of a bake (DESIGN.md "Bases", "The floor"): its held-out
// directional lights relit straight from the uncompressed grid samples in the tile store,
// interpolated between neighbouring grid lights by GridInterpolator (grid_interp.hpp:
// bilinear in θ, φ on lat-long grids, planar barycentric over the convex hull on Fibonacci and
// Gauss grids):
//   I(p) = Σ_taps w_t · T_p(L_{index_t}) · colour · intensity + emissive(p)
// (T_p as stored: half floats, tiles.hpp; emissive from the bake's emissive.exr, added once,
// as pano-relight does; unclamped). Compared with the bake's held-out truth
// (bake/heldout/NNNN.exr) over the hit pixels of bake/points.exr with metrics.hpp's
// compare_images. It is what the grid itself holds: a model within about a dB of it is
// limited by the grid, not by its basis or k.
//
// The tile store is streamed tile by tile (never held whole), tiles in parallel
// (parallel.hpp), each writing its own pixels: the same bytes whatever the thread count.
// Point lights are outside the floor (a point light has a direction per pixel; the floor is
// defined on the held-out directional lights).
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "panorelight/grid_interp.hpp"
#include "panorelight/image.hpp"
#include "panorelight/lights.hpp"
#include "panorelight/metrics.hpp"
#include "panorelight/tiles.hpp"

namespace pano {

// Relights `lights` (directional only; others throw Error Usage) from the tile store:
// one W×H R G B image per light, + `emissive` (W·H·3 floats) when it is non-empty.
std::vector<Image> relight_floor(const TileStoreReader& tiles, const std::vector<Light>& lights,
                                 const std::vector<float>& emissive = {});

// The floor of one bake, per held-out directional light.
struct FloorEval {
  std::string spec;  // the grid, e.g. "latlong:16x32"
  size_t grid_lights = 0;
  std::string tiles_dir, bake_dir;
  std::vector<size_t> heldout;      // heldout.json indices of the directional lights
  std::vector<CompareStats> stats;  // per entry of `heldout`
  std::vector<Image> images;        // per entry of `heldout`, when asked for
  int black_lights = 0;             // directional lights whose truth is black: left out
  // Means over the directional lights with a non-black truth (NaN when none), as the
  // report's means (report.hpp).
  double srgb_psnr = NAN, psnr = NAN, rel_rmse = NAN, rmse = NAN, ssim = NAN;
  size_t counted() const { return heldout.size() - size_t(black_lights); }
};

// The floor of the tile store `tiles_dir` against the held-out truth of `bake_dir` ("" = the
// bake folder recorded in tiles.json). Throws Error BadInput when the tile store is from
// another bake (bake hash), sizes disagree, or files are missing; a bake without held-out
// lights gives an empty FloorEval.
FloorEval evaluate_floor(const std::string& tiles_dir, const std::string& bake_dir = "",
                         bool keep_images = false);

// {"spec", "grid_lights", "tiles", "bake", "rule", "mean": {...}, "lights": [...]}
nlohmann::ordered_json floor_to_json(const FloorEval& f);

}  // namespace pano
