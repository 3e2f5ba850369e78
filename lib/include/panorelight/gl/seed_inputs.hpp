// panorelight — inputs of the seed GL path: 8-bit SH map textures with per-map scale and
// bias, and the Y_i basis cube-maps (8-bit with per-map scale and bias, or float) already
// converted to OpenGL's cube faces.
//
// SH maps (pack.hpp's u8 encoding): C_ic = bias_ic + scale_ic · q/255, one RGB8 texture per
// coefficient (R G B = maps (i,0), (i,1), (i,2)). From OUT/pack (format u8) the
// stored bytes are used as they are; from float maps they are quantised here with pack.hpp's
// per-map codes (pack_codes / pack_quantise), exactly what pano-pack --format u8 writes.
//
// Y_i cube-maps: six GL faces per coefficient (cubemap.hpp's OpenGL conventions: face
// order +X, −X, +Y, −Y, +Z, −Z; texel (i, j) centred at ((2i+1)/n − 1, (2j+1)/n − 1) in
// (sc, tc); row j uploaded j-th). Y = bias_i + scale_i · q/255 for 8-bit cubes.
//   * generated: Y_i evaluated in double at each GL texel centre (no resampling), then
//     quantised with per-map bias = min, scale = max − min (pano-ycube's u8 rule);
//   * from OUT/ycube (ycube.json): OpenEXR-layout cube-maps resampled to GL faces with
//     cubemap_to_gl_faces() (bilinear within an OpenEXR face); u8 files are resampled on
//     their decoded values and re-quantised with the file's own scale and bias, so their
//     error is up to one 8-bit step (two roundings), stated in `y_step`.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "panorelight/fit/shmap.hpp"
#include "panorelight/pack/pack.hpp"

namespace pano::gl {

struct SeedMaps {
  int width = 0, height = 0, k = 0;
  // Coefficient planes: q[(i·W·H + p)·3 + c], p = y·W + x (row 0 at the top).
  std::vector<uint8_t> q;
  std::vector<MapCode> codes;  // 3k, index 3i + c
  std::string source;          // "pack:u8" or "quantised from <source>"
  const uint8_t* plane(int i) const { return &q[size_t(i) * width * height * 3]; }
};

// Quantises float maps (u8, per-map scale/bias: pack_codes(maps, U8, PerMap)).
SeedMaps seed_maps_from_float(const ShMaps& maps);
// Reads the u8 PNGs of the SH pack in `pack_dir` whose pack.json is `info` (rgb or rgba
// layout: each map's file and channel as info.maps lists them, map s = 3i + c) and its
// per-map codes directly. Throws Error BadInput (another basis or format, sizes, channels)
// or IO.
SeedMaps load_seed_maps(const PackInfo& info, const std::string& pack_dir);

struct SeedCubes {
  int size = 0, k = 0;  // GL face size n
  bool u8 = true;
  // Texel values: [((i·6 + f)·n + j)·n + x]; q for u8 cubes, y for float ones.
  std::vector<uint8_t> q;
  std::vector<float> y;
  std::vector<MapCode> codes;  // k (u8)
  // Error bound of one stored value against Y_i at the texel centre: quantisation
  // (scale/510 for generated cubes, scale/255 for re-quantised ones) plus the resampling
  // error for cubes read from files. Per coefficient.
  std::vector<double> y_step;
  // Bound on the bilinear-filtering error inside a face per coefficient:
  // (max |Δ²_s| + max |Δ²_t|)/8 over the stored texels (Δ² = second difference of
  // neighbouring texels), doubled for curvature between texels, plus max |Δ_s|,|Δ_t|/256
  // for 8-bit sub-texel weight precision.
  std::vector<double> filter_error;
  std::string source;
  double value(int i, size_t texel) const {
    return u8 ? double(pack_dequantise(q[texel], codes[size_t(i)], 255)) : double(y[texel]);
  }
};

// Generated at GL texel centres, n×n faces, u8 or float.
SeedCubes make_seed_cubes(int k, int n, bool u8);
// Reads OUT/ycube (ycube.json, Y00... files) for the first k maps; resampled to GL faces of
// the file's size. Throws Error BadInput (k larger than the folder's, layout) or IO.
SeedCubes load_seed_cubes(const std::string& ycube_dir, int k);

}  // namespace pano::gl
