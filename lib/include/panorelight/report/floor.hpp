// panorelight — the floor of a bake (DESIGN.md "Bases", "The floor"): its held-out
// directional lights relit straight from the uncompressed grid samples, interpolated between
// neighbouring grid lights by GridInterpolator (grid_interp.hpp: bilinear in θ, φ on lat-long
// grids, planar barycentric over the convex hull on Fibonacci and Gauss grids):
//   I(p) = Σ_taps w_t · T_p(L_{index_t}) · colour · intensity + emissive(p)
// (T_p as half floats, as the tile store holds them, tiles.hpp; emissive from the bake's
// emissive.exr, added once, as pano-relight does; unclamped). Compared with the bake's held-out
// truth (bake/heldout/NNNN.exr) over the hit pixels of bake/points.exr with metrics.hpp's
// compare_images. It is what the grid itself holds: a model within about a dB of it is
// limited by the grid, not by its basis or k.
//
// The grid samples come from one of two sources, summed by the same code (relight_floor over
// a GridLightImages source), so both give the same bytes:
//   - the tile store (evaluate_floor): streamed tile by tile (never held whole), tiles in
//     parallel, keeping only the grid lights the taps name;
//   - a replay of the bake (evaluate_floor_replay, bake_replay.hpp), for a bake without a
//     tile store (a dense grid baked with --no-ref): each grid light the taps name is rendered
//     once (distinct indices, ascending; one light at a time, each render parallel over fixed
//     pixel blocks) and rounded to half (round to nearest even, as ref/NNNN.exr and the tile
//     store round it). Needs the bake's scene file (manifest scene_file, relative to the
//     working folder) unchanged since the bake.
// Either way the taps' grid lights are held as half images (≤ 4 per held-out light, W·H·3·2
// bytes each), then summed per pixel in parallel over fixed pixel blocks, each writing its own
// pixels: the same bytes whatever the thread count.
// Point lights are outside the floor (a point light has a direction per pixel; the floor is
// defined on the held-out directional lights).
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "panorelight/io/image.hpp"
#include "panorelight/math/grid_interp.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/relight/metrics.hpp"
#include "panorelight/tiles/tiles.hpp"

namespace pano {

struct BakeReplay;  // bake_replay.hpp

// The floor's sample source: the W×H R G B images (row-major, 3 half floats per pixel) of the
// grid lights `indices` (distinct, ascending), one per index in that order.
using GridLightImages =
    std::function<std::vector<std::vector<uint16_t>>(const std::vector<uint32_t>& indices)>;

// Relights `lights` (directional only; others throw Error Usage) on `grid` from `source`: one
// W×H R G B image per light, + `emissive` (W·H·3 floats) when it is non-empty. `what` names
// the source in errors. The one summation of the floor.
std::vector<Image> relight_floor(const LightGrid& grid, int width, int height,
                                 const GridLightImages& source, const std::vector<Light>& lights,
                                 const std::vector<float>& emissive, const std::string& what);

// The two sources: the tile store (one streamed pass over its tiles per call) and a replayed
// bake (each light rendered, then rounded to half). Each keeps a reference to its argument.
GridLightImages tile_store_images(const TileStoreReader& tiles);
GridLightImages replay_images(const BakeReplay& replay);

// relight_floor from the tile store / from a replay of the bake (its grid and size).
std::vector<Image> relight_floor(const TileStoreReader& tiles, const std::vector<Light>& lights,
                                 const std::vector<float>& emissive = {});
std::vector<Image> relight_floor(const BakeReplay& replay, const std::vector<Light>& lights,
                                 const std::vector<float>& emissive = {});

// The floor of one bake, per held-out directional light.
struct FloorEval {
  std::string spec;  // the grid, e.g. "latlong:16x32"
  size_t grid_lights = 0;
  std::string source = "tiles";     // "tiles" | "replay" (no tile store: the bake re-rendered)
  std::string tiles_dir, bake_dir;  // tiles_dir "" for a replay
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

// The floor of `bake_dir` without a tile store: the grid lights the taps need rendered again
// by replay_bake (bake_replay.hpp); the same figures and images as evaluate_floor on that
// bake's tile store. A bake without held-out directional lights gives an empty FloorEval
// without loading the scene. Throws Error BadInput when the scene file is missing or has
// changed since the bake (replay_bake), sizes disagree, or files are missing.
FloorEval evaluate_floor_replay(const std::string& bake_dir, bool keep_images = false);

// {"spec", "grid_lights", "source", "tiles" (null for a replay), "bake", "rule", "mean": {...},
// "lights": [...]}
nlohmann::ordered_json floor_to_json(const FloorEval& f);

}  // namespace pano
