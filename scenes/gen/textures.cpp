// pano-scenegen — procedural textures (textures.hpp).
#include "textures.hpp"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>

#include "mesh.hpp"
#include "panorelight/core/error.hpp"

namespace scenegen {

Texture8 blank_texture(const std::string& name, int w, int h, int c) {
  Texture8 t;
  t.name = name;
  t.width = w;
  t.height = h;
  t.channels = c;
  t.pixels.assign(size_t(w) * h * c, 0);
  return t;
}

uint8_t to8(double v) {
  return uint8_t(std::clamp(std::lround(v * 255.0), 0l, 255l));
}

void put_texel(Texture8& t, int x, int y, double r, double g, double b, double a) {
  uint8_t* p = t.px(x, y);
  p[0] = to8(r);
  p[1] = to8(g);
  p[2] = to8(b);
  if (t.channels == 4) p[3] = to8(a);
}

double fbm(double x, double y, uint32_t seed) {
  return (value_noise(x, y, seed) * 4 + value_noise(2 * x, 2 * y, seed + 1) * 2 +
          value_noise(4 * x, 4 * y, seed + 2)) /
         7.0;
}

std::string encode_png(const Texture8& t) {
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput proxy(bytes);
  const std::string name = t.name + ".png";
  auto out = OIIO::ImageOutput::create(name, &proxy);
  if (!out) throw pano::Error(pano::Exit::IO, name, "no PNG writer: " + OIIO::geterror());
  OIIO::ImageSpec spec(t.width, t.height, t.channels, OIIO::TypeUInt8);
  spec.attribute("png:compressionLevel", 9);
  if (!out->open(name, spec) || !out->write_image(OIIO::TypeUInt8, t.pixels.data()) ||
      !out->close())
    throw pano::Error(pano::Exit::IO, name, "PNG encoding failed: " + out->geterror());
  return std::string(bytes.begin(), bytes.end());
}

Texture8 planks_texture(int size) {
  Texture8 t = blank_texture("planks", size, size, 3);
  const int rows = 8, board = size / rows;
  for (int y = 0; y < size; ++y) {
    int row = y / board;
    double offset = hash01(row, 0, 11) * size;
    for (int x = 0; x < size; ++x) {
      double xs = std::fmod(x + offset, double(size));
      int seg = int(xs / (size / 2.0));  // two boards per row per tile
      double tone = 0.75 + 0.25 * hash01(row, seg, 12);
      double grain = fbm(xs * 0.05, y * 0.6, 13 + uint32_t(row));
      double ring = 0.5 + 0.5 * std::sin(grain * 18.0);
      bool gap = (y % board) == 0 || std::fmod(xs, size / 2.0) < 1.0;
      double k = gap ? 0.25 : tone * (0.8 + 0.2 * ring);
      put_texel(t, x, y, 0.62 * k, 0.43 * k, 0.26 * k);
    }
  }
  return t;
}

Texture8 bricks_texture(int size) {
  Texture8 t = blank_texture("bricks", size, size, 3);
  const int bh = size / 8, bw = size / 4, mortar = std::max(1, size / 64);
  for (int y = 0; y < size; ++y) {
    int row = y / bh;
    int shift = (row % 2) * bw / 2;
    for (int x = 0; x < size; ++x) {
      int xs = (x + shift) % size;
      int col = xs / bw;
      bool m = (y % bh) < mortar || (xs % bw) < mortar;
      double n = fbm(x * 0.15, y * 0.15, 21);
      if (m) {
        double g = 0.72 + 0.1 * n;
        put_texel(t, x, y, g, g * 0.97, g * 0.9);
      } else {
        double v = 0.8 + 0.2 * hash01(row, col, 22) + 0.1 * (n - 0.5);
        put_texel(t, x, y, 0.6 * v, 0.27 * v, 0.2 * v);
      }
    }
  }
  return t;
}

Texture8 wood_texture(int size) {
  Texture8 t = blank_texture("wood", size, size, 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      double g = fbm(x * 0.03, y * 0.4, 31);
      double ring = 0.5 + 0.5 * std::sin(g * 25.0 + x * 0.05);
      double k = 0.7 + 0.3 * ring;
      put_texel(t, x, y, 0.55 * k, 0.38 * k, 0.22 * k);
    }
  return t;
}

Texture8 checker_texture(const std::string& name, int size, int n, const uint8_t a[3],
                         const uint8_t b[3]) {
  Texture8 t = blank_texture(name, size, size, 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      int i = x * n / size, j = y * n / size;
      const uint8_t* c = ((i + j) % 2 == 0) ? a : b;
      uint8_t* p = t.px(x, y);
      p[0] = c[0];
      p[1] = c[1];
      p[2] = c[2];
    }
  return t;
}

Texture8 lattice_texture(int size) {
  Texture8 t = blank_texture("lattice", size, size, 4);
  const double period = size / 4.0, bar = period * 0.22;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      double cx = x + 0.5, cy = y + 0.5;
      double d1 = std::fmod(cx + cy, period), d2 = std::fmod(cx - cy + size, period);
      bool on = d1 < bar || d2 < bar;
      double n = 0.85 + 0.15 * fbm(x * 0.1, y * 0.1, 41);
      put_texel(t, x, y, 0.35 * n, 0.24 * n, 0.14 * n, on ? 1.0 : 0.0);
    }
  return t;
}

Texture8 leaf_texture(int size) {
  Texture8 t = blank_texture("leaf", size, size, 4);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      double u = (x + 0.5) / size - 0.5, v = (y + 0.5) / size - 0.5;
      bool inside = (u * u) / 0.09 + (v * v) / 0.23 < 1.0;
      bool vein = std::abs(u) < 0.01 && inside;
      double n = 0.8 + 0.2 * fbm(x * 0.08, y * 0.08, 51);
      if (vein)
        put_texel(t, x, y, 0.5, 0.6, 0.3, 1.0);
      else
        put_texel(t, x, y, 0.15 * n, 0.45 * n, 0.12 * n, inside ? 1.0 : 0.0);
    }
  return t;
}

}  // namespace scenegen
