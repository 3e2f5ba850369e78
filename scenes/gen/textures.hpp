// pano-scenegen — procedural, deterministic textures, 8-bit, encoded as PNG with OpenImageIO.
// Colour textures hold sRGB-encoded bytes (glTF base colour / emissive textures are sRGB);
// alpha is linear coverage. Row 0 is the top of the image (glTF v = 0).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace scenegen {

struct Texture8 {
  std::string name;                         // file stem, e.g. "planks"
  int width = 0, height = 0, channels = 0;  // channels 3 (RGB) or 4 (RGBA)
  std::vector<uint8_t> pixels;              // interleaved, row-major, row 0 on top
  uint8_t* px(int x, int y) { return &pixels[(size_t(y) * width + x) * channels]; }
};

// PNG bytes of a texture (zlib via libpng; no time stamps or other varying chunks).
std::string encode_png(const Texture8& t);

// Helpers of the texture generators (textures.cpp, courtyard_textures.cpp): a zeroed texture,
// a [0, 1] value to a byte (rounded, clamped), one texel's RGB(A), and fractal value noise
// (3 octaves of mesh.hpp's value_noise, in [0, 1)).
Texture8 blank_texture(const std::string& name, int w, int h, int c);
uint8_t to8(double v);
void put_texel(Texture8& t, int x, int y, double r, double g, double b, double a = 1.0);
double fbm(double x, double y, uint32_t seed);

// Wooden floor boards running along u, `size` x `size`.
Texture8 planks_texture(int size);
// Red bricks in running bond with light mortar.
Texture8 bricks_texture(int size);
// Warm wood grain (beams, furniture).
Texture8 wood_texture(int size);
// Two-colour checker of n x n squares: square (i, j) is `a` when i + j is even, else `b`
// (sRGB bytes, RGB).
Texture8 checker_texture(const std::string& name, int size, int n, const uint8_t a[3],
                         const uint8_t b[3]);
// RGBA diagonal lattice: dark wood bars (alpha 255) and holes (alpha 0).
Texture8 lattice_texture(int size);
// RGBA leaf: an ellipse-shaped leaf (alpha 255) on transparent (alpha 0) background.
Texture8 leaf_texture(int size);

}  // namespace scenegen
