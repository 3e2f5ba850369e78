// panorelight — SH maps: per pixel, k RGB coefficients C_i(p) = ∫ T_p(L) Y_i(L) dL (sh.hpp
// conventions). On disk: fit/shmaps.exr, float32, channels c00.R c00.G c00.B ... c{k-1}.B
// (two decimal digits), with fit/fit.json; or the packed engine formats in pack/ with
// pack.json (per-map scale and bias). Both folders also hold emissive.exr (R G B), the
// light-independent term a relighter adds once, and points.exr for point lights.
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "panorelight/io/image.hpp"
#include "panorelight/math/panorama.hpp"

namespace pano {

struct ShMaps {
  int width = 0, height = 0, k = 0;
  // Pixel-interleaved, as in the EXR: coeffs[(p·k + i)·3 + c], p = y·W + x.
  std::vector<float> coeffs;
  std::vector<float> emissive;  // W·H·3, zero when absent
  PanoramaSpec pano;
  std::string source;  // "fit" or "pack:<format>"
  std::string bake_hash;
  const float* pixel(size_t p) const { return &coeffs[p * size_t(k) * 3]; }
};

// Channel name of coefficient i, channel c (0..2): "c07.G".
std::string shmap_channel(int i, int c);
// The coefficients of an image of SH maps (fit/shmaps.exr, a half pack's shmaps.exr), in
// ShMaps::coeffs order: exactly the channels c00.R .. c{k-1}.B, looked up by name, in any
// order (OpenEXR stores channels sorted by name). Throws Error BadInput naming `path`.
std::vector<float> shmap_coefficients(const Image& img, int k, const std::string& path);

// Loads OUT/fit or OUT/pack (detected by fit.json / pack.json), dequantising packed maps
// with their scale and bias. Throws Error BadInput on mismatches (wrong channel set, sizes).
ShMaps load_shmaps(const std::string& dir);

// The OUT/fit branch of load_shmaps (shmap.cpp): fit.json (k, bake_hash, mapping, size),
// shmaps.exr (exactly the channels shmap_channel(0..k-1, 0..2), its pano:bake_hash equal to
// fit.json's, size equal to fit.json's), emissive.exr (R G B, same size; zeros if absent).
ShMaps load_fit_shmaps(const std::string& dir);
// Hook for OUT/pack: called by load_shmaps when dir holds pack.json; defined in
// lib/src/pack.cpp (dequantised with pack.json's scales and biases, pack.hpp).
ShMaps load_packed_shmaps(const std::string& dir);

}  // namespace pano
