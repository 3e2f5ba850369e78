// panorelight — rebinning the bake's per-light panoramas (bake/ref/NNNN.exr, half RGB) into
// the pixel-major tile store (tiles.hpp), streaming with bounded memory.
//
// Streaming: the panorama is processed one band at a time (one tile row: tile_h scanlines).
// For each band every ref image is opened, its band read with OIIO's read_scanlines as half
// and closed; the band of all N images (N × W × tile_h × 3 × 2 bytes: 50 MB for the seed's
// 1024×256 × 512 lights at 16×16 tiles) is then cut into tiles, written with pwrite, and the
// next band follows. Memory ≈ band + one tile buffer per thread, independent of the image
// height; --max-memory caps it and is checked up front. Pure data movement: the bytes do not
// depend on the thread count.
//
// Checks every ref image before writing: exists, size W×H, channels exactly R G B, and its
// pano:bake_hash attribute equals the manifest's bake_hash (else Error BadInput naming it).
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "panorelight/core/memlimit.hpp"  // parse_memory_size, peak_rss_bytes
#include "panorelight/core/parse.hpp"     // parse_tile_size
#include "panorelight/math/lightgrid.hpp"

namespace pano {

class Progress;

struct RebinOptions {
  int tile_w = 16, tile_h = 16;
  uint64_t memory = uint64_t(1) << 30;  // cap on the working set (bytes)
};

struct RebinStats {
  uint64_t bytes_written = 0;  // tiles.bin size
  uint64_t band_bytes = 0;     // one band of every ref image
  uint64_t working_set = 0;    // the estimate checked against --max-memory
  size_t bands = 0, lights = 0;
  double seconds = 0;
  uint64_t peak_rss = 0;  // peak resident set of this process (VmHWM), bytes
};

// The working set rebin needs for these sizes (band + per-thread tile buffers + slack).
uint64_t rebin_working_set(int width, int tile_w, int tile_h, size_t lights, int threads);

// OUT/bake -> OUT/tiles. Throws Error Usage (memory too small), BadInput (bad refs), IO.
RebinStats rebin(const std::string& bake_dir, const std::string& tiles_dir, const RebinOptions& o,
                 const std::string& tool, Progress* progress = nullptr);

// One pixel's values under every grid light (N×3 floats, grid order), from a tile store
// (folder with tiles.json) or a bake (folder with manifest.json: read from ref/). Returns
// the grid through `grid`. Throws BadInput for an out-of-range pixel.
std::vector<float> pixel_tile(const std::string& dir, int x, int y, LightGrid& grid);

// The mosaic of one pixel's tile, an image over light directions: for ring grids (latlong,
// gauss, hemi-latlong) n_φ × n_θ pixels, pixel (i, j) = light j·n_φ + i (θ rows from +Z down,
// φ columns from 0); for Fibonacci an equirect splat of 2S × S over (φ = atan2(y, x),
// θ = acos z), nearest grid light per pixel (S = 64). Channels R G B.
// `out` is a .exr file or a folder (then <out>/mosaic_X_Y.exr). Returns the path written.
std::string write_mosaic(const std::string& dir, int x, int y, const std::string& out,
                         const std::string& tool);

}  // namespace pano
