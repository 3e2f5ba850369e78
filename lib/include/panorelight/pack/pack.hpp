// panorelight — packed SH maps for engines (pano-pack): OUT/fit → OUT/pack.
//
// Input: OUT/fit (shmap.hpp): shmaps.exr (float32, channels c00.R c00.G c00.B ... c{k-1}.B,
// exactly that set), fit.json (k, bake_hash), emissive.exr, points.exr.
//
// Scalar maps: coefficient i, colour channel c (0 = R, 1 = G, 2 = B); "map (i, c)".
//
// Encoding, integer formats (u8: Q = 255, u16: Q = 65535), per map (i, c):
//     q = clamp(round((C − bias)/scale · Q), 0, Q)      (round half away from zero)
//     decode:  C' = bias + scale · (q / Q)             (float arithmetic, as a shader does:
//              the texture unit returns q/Q, the shader applies bias + scale·t)
//   --scale-bias per-map (default): bias = min_p C_i,c(p), scale = max − min over the map;
//     (a constant map has scale 0: q = 0, C' = bias exactly). Round-trip error ≤ scale/(2Q)
//     (+ float rounding).
//   --scale-bias global: one bias = min and scale = max − min over all maps and channels.
//   --scale-bias seed: the seed's fixed mapping of [−1, 1] to [0, 1]: bias = −1, scale = 2,
//     i.e. stored value (C + 1)/2; values outside [−1, 1] clamp (the count is reported).
// Half: C stored directly as IEEE half (no scale/bias: scale = 1, bias = 0 recorded);
//   error ≤ |C|·2^−11 for normal halves (values beyond 65504 are refused).
//
// Files:
//   u8/u16, --layout rgb (default): one RGB PNG per coefficient, cNN.png (two digits), R G B =
//     maps (i, 0), (i, 1), (i, 2).
//   u8/u16, --layout rgba: the 3k scalar maps in order s = 3i + c packed four to an image:
//     pNN.png (NN = s / 4, two digits) channel s % 4 (R, G, B, A); ceil(3k/4) images; the
//     last image's unused channels are 0 (unused: "maps" in pack.json lists every s).
//   half: one multi-channel EXR shmaps.exr like fit/shmaps.exr (channels c00.R ... c{k-1}.B,
//     half, zip compression), with pano:* attributes; --layout is rgb only.
//   PNG: 8- or 16-bit, compression level 9, no gamma chunk meaning (values are data).
//   emissive.exr and points.exr are copied from the fit byte for byte.
//   pack.json (written last, pack_info.hpp): format, layout, scale_bias mode, "decode"
//     formula, k, size, mapping, bake_hash, fit hashes (shmaps.exr, fit.json), per map (i, c):
//     file, channel, scale, bias, quantisation error (rms, max), clamped count; files: name, bytes,
//     hash; size_on_disk (total bytes of the map files, not pack.json/emissive/points);
//     relight error over 64 off-grid directions; provenance, conventions, parameters.
//
// Relight check: 64 spherical-Fibonacci directions rotated by a fixed rotation (about the
// axis normalize(1, 2, 3) by 0.5 rad) so none lies on a lat-long or Fibonacci grid; per
// direction L and pixel p: I(p) = Σ_i C_i(p) Y_i(L) (RGB, emissive excluded) with the float
// and with the dequantised maps. RMSE over all pixels, channels and directions; PSNR =
// 20 log10(peak / RMSE) with peak = the maximum float relit value over all of them.
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "panorelight/fit/shmap.hpp"
#include "panorelight/pack/pack_info.hpp"

namespace pano {

enum class PackScaleBias { PerMap, Global, Seed };
enum class PackLayout { RGB, RGBA };

PackScaleBias parse_pack_scale_bias(const std::string& s);  // "per-map" | "global" | "seed"
PackLayout parse_pack_layout(const std::string& s);         // "rgb" | "rgba"
std::string pack_scale_bias_name(PackScaleBias m);
std::string pack_layout_name(PackLayout l);

struct PackOptions {
  PackFormat format = PackFormat::U8;
  PackScaleBias scale_bias = PackScaleBias::PerMap;
  PackLayout layout = PackLayout::RGB;
  int png_level = 9;      // zlib level for PNG
  int relight_dirs = 64;  // off-grid directions of the relight check
};

// One scalar map's encoding: C' = bias + scale · q/Q.
struct MapCode {
  float scale = 1, bias = 0;
};

// Scale and bias of every map (i, c), index 3i + c, for `maps` (ShMaps::coeffs layout).
std::vector<MapCode> pack_codes(const ShMaps& maps, PackFormat f, PackScaleBias m);
// q of value v under code (Q = 255 or 65535); counts a clamp in *clamped when non-null.
uint32_t pack_quantise(float v, const MapCode& code, uint32_t Q, size_t* clamped = nullptr);
inline float pack_dequantise(uint32_t q, const MapCode& code, uint32_t Q) {
  return code.bias + code.scale * (float(q) / float(Q));
}

// Raw integer PNG I/O (values are data, no colour conversion, no alpha association: written
// and read with oiio:UnassociatedAlpha = 1). `bits` 8 or 16; data row-major interleaved.
// write: zlib `level` 0..9, atomic. read: checks size, channel count and bit depth against
// the expectation (Error BadInput naming the file).
void write_png_raw(const std::string& path, int w, int h, int nch, int bits,
                   const std::vector<uint16_t>& data, int level);
std::vector<uint16_t> read_png_raw(const std::string& path, int w, int h, int nch, int bits);

// Reads and validates OUT/fit for packing (shmaps.exr channel set, fit.json k and bake_hash
// against the EXR's pano:bake_hash, sizes). Throws Error BadInput / IO.
ShMaps read_fit_for_pack(const std::string& fit_dir);

// Copies what a pack carries beside its model from fit_dir to out_dir: emissive.exr and
// points.exr (skipped when the fit has none, unless `required`: then a missing one is Error IO)
// and the point-light maps when the fit has them. Returns pack.json's "extra_files".
std::vector<PackFile> carry_extra_files(const std::string& fit_dir, const std::string& out_dir,
                                        bool required);

// Packs OUT/fit into OUT/pack. Returns what it wrote to pack.json (written last). Throws Error.
PackInfo pack_shmaps(const std::string& fit_dir, const std::string& out_dir, const PackOptions& opt,
                     const std::string& tool);

// The pack branch of load_shmaps(): reads OUT/pack with pack.json, dequantising exactly as
// above (the values an engine reconstructs); checks files' sizes, channels and hashes.
ShMaps load_packed_shmaps(const std::string& pack_dir);

}  // namespace pano
