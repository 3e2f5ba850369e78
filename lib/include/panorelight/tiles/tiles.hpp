// panorelight — the pixel-major tile store (OUT/tiles/): per pixel, its RGB value under every
// grid light: tile T_p(L_j) = pixel p's value under a unit directional light from grid
// direction L_j (emissive excluded).
//
// Layout of tiles.bin: the W×H panorama is cut into tiles of tw×th pixels (edge tiles
// smaller), ordered row-major by tile. Tile blocks are stored in that order, each
// contiguous: for each pixel of the tile (row-major within the tile), for each grid light j
// (manifest order), R G B as IEEE half floats (6 bytes per pixel-light). tiles.json holds the
// layout, the grid (with weights), the bake's hash and manifest, and the conventions.
//
// tiles.bin starts with a 64-byte header (before the first tile block): magic "PANOTILE",
// u32 version (1), u32 header size (64), i32 width, height, tile_w, tile_h, u64 lights, the
// bake_hash as 16 ASCII hex digits, zero padding; little-endian. Readers check it against
// tiles.json and refuse a tiles.bin from another bake (exit 2).
#pragma once
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "panorelight/bake/manifest.hpp"

namespace pano {

struct TileLayout {
  int width = 0, height = 0;  // panorama size
  int tile_w = 16, tile_h = 16;
  size_t lights = 0;
  int tiles_x() const { return (width + tile_w - 1) / tile_w; }
  int tiles_y() const { return (height + tile_h - 1) / tile_h; }
  size_t tile_count() const { return size_t(tiles_x()) * tiles_y(); }
  // Pixel rectangle of tile t.
  void tile_rect(size_t t, int& x0, int& y0, int& w, int& h) const;
  // Byte offset of tile t's block and its size.
  uint64_t tile_offset(size_t t) const;
  uint64_t tile_bytes(size_t t) const;
  uint64_t total_bytes() const;
  static constexpr int kSampleBytes = 2;  // half
  static constexpr uint64_t kHeaderBytes = 64;
  size_t tile_pixels(size_t t) const;
};

// Writes tiles.bin (to a temporary name) tile by tile in any order; commit() writes
// tiles.json and renames both into place.
class TileStoreWriter {
 public:
  TileStoreWriter(const std::string& dir, const TileLayout& layout, const BakeManifest& bake,
                  const std::string& tool);
  ~TileStoreWriter();
  // `rgb`: tile_pixels × lights × 3 floats (pixel-major, as in the file); thread-safe for
  // distinct tiles.
  void write_tile(size_t t, const float* rgb);
  // Same, from raw IEEE half samples (as read from half EXRs); thread-safe for distinct tiles.
  void write_tile_raw(size_t t, const uint16_t* half);
  // Recorded in tiles.json: the bake folder (stored relative to the tile folder) and the
  // writing tool's parameters. Call before commit().
  void set_bake_dir(const std::string& bake_dir);
  void set_params(const nlohmann::ordered_json& params);
  void commit();

 private:
  struct Impl;
  Impl* impl_;
};

class TileStoreReader {
 public:
  explicit TileStoreReader(const std::string& dir);  // throws Error BadInput/IO
  ~TileStoreReader();
  const TileLayout& layout() const;
  const BakeManifest& bake() const;
  // The bake folder recorded in tiles.json, resolved against the tile folder ("" if none).
  std::string bake_dir() const;
  const std::string& dir() const;
  // Reads tile t as floats (tile_pixels × lights × 3); thread-safe.
  void read_tile(size_t t, std::vector<float>& rgb) const;
  // Raw half samples (no conversion), thread-safe.
  void read_tile_raw(size_t t, std::vector<uint16_t>& half) const;

 private:
  struct Impl;
  Impl* impl_;
};

// IEEE half conversions as the tile store does them (F16C, round to nearest even): n values.
void floats_to_half(const float* in, uint16_t* out, size_t n);
void half_to_floats(const uint16_t* in, float* out, size_t n);

}  // namespace pano
