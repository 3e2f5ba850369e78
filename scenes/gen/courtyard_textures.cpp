// pano-scenegen — the courtyard's procedural textures (courtyard_textures.hpp): paving, marble,
// red lacquer, roof tiles, painted beams and an RGBA leaf cluster. sRGB bytes, row 0 on top,
// deterministic (hash and value noise from mesh.hpp only).
#include "courtyard_textures.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "mesh.hpp"
#include "textures.hpp"

namespace scenegen {

namespace {

constexpr double kPi = std::numbers::pi;

}  // namespace

Texture8 paving_texture(int size) {
  // 8 courses of 4 slabs each in running bond, grey granite with dark joints.
  Texture8 t = blank_texture("paving", size, size, 3);
  const int rows = 8, cols = 4, slab_h = size / rows, slab_w = size / cols;
  const int joint = std::max(1, size / 128);
  for (int y = 0; y < size; ++y) {
    const int row = y / slab_h, shift = (row % 2) * slab_w / 2;
    for (int x = 0; x < size; ++x) {
      const int xs = (x + shift) % size, col = xs / slab_w;
      const bool j = (y % slab_h) < joint || (xs % slab_w) < joint;
      const double n = fbm(x * 0.12, y * 0.12, 201);
      if (j) {
        put_texel(t, x, y, 0.28, 0.27, 0.26);
      } else {
        double v = 0.52 + 0.12 * hash01(row, col, 202) + 0.12 * (n - 0.5);
        v += 0.04 * (hash01(x, y, 203) - 0.5);  // grain
        put_texel(t, x, y, v, v * 0.98, v * 0.94);
      }
    }
  }
  return t;
}

Texture8 marble_texture(int size) {
  // White marble with soft grey veins (platforms, steps, balustrades, plinths).
  Texture8 t = blank_texture("marble", size, size, 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double n = fbm(x * 0.04, y * 0.04, 211);
      const double vein = std::pow(std::abs(std::sin((x + y) * 0.03 + n * 9.0)), 12.0);
      const double v = 0.86 - 0.22 * vein + 0.06 * (fbm(x * 0.3, y * 0.3, 214) - 0.5);
      put_texel(t, x, y, v, v * 0.98, v * 0.95);
    }
  return t;
}

Texture8 lacquer_texture(int size) {
  // Deep red lacquer with faint brush streaks and a few dark cracks.
  Texture8 t = blank_texture("lacquer", size, size, 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double streak = fbm(x * 0.02, y * 0.5, 221);
      const double crack = std::abs(fbm(x * 0.07, y * 0.07, 224) - 0.5) < 0.006 ? 0.6 : 1.0;
      const double k = (0.85 + 0.25 * streak) * crack;
      put_texel(t, x, y, 0.62 * k, 0.09 * k, 0.07 * k);
    }
  return t;
}

Texture8 roof_tiles_texture(int size) {
  // Neutral glazed tiles (tinted by the material): 4 tube columns across (u) and 4 courses
  // down (v), each course darker toward its lower lip, where the next course overlaps it.
  Texture8 t = blank_texture("roof_tiles", size, size, 3);
  const int course = size / 4;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double cu = 0.5 + 0.5 * std::cos(2 * kPi * 4.0 * (x + 0.5) / size);  // crest = 1
      const double cv = double(y % course) / course;                             // 0 top, 1 lip
      const int col = x * 4 / size, row = y / course;
      double v = 0.78 + 0.12 * cu - 0.25 * cv * cv + 0.08 * (hash01(col, row, 231) - 0.5);
      if (y % course == course - 1) v *= 0.55;  // the shadowed lip
      v += 0.04 * (fbm(x * 0.2, y * 0.2, 232) - 0.5);
      put_texel(t, x, y, v, v, v);
    }
  return t;
}

Texture8 painted_texture(int size) {
  // Painted beams: blue-green bands along u with gold and white stripes between them.
  Texture8 t = blank_texture("painted", size, size, 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double v = (y + 0.5) / size;
      const double band = std::fmod(v * 4.0, 1.0);
      const double n = 0.9 + 0.1 * fbm(x * 0.1, y * 0.1, 241);
      if (band < 0.08)
        put_texel(t, x, y, 0.85 * n, 0.68 * n, 0.25 * n);  // gold
      else if (band < 0.14)
        put_texel(t, x, y, 0.9 * n, 0.9 * n, 0.85 * n);  // white
      else if (int(v * 4.0) % 2 == 0)
        put_texel(t, x, y, 0.12 * n, 0.35 * n, 0.45 * n);  // blue
      else
        put_texel(t, x, y, 0.1 * n, 0.42 * n, 0.3 * n);  // green
    }
  return t;
}

Texture8 leaf_cluster_texture(int size) {
  // RGBA: 18 pointed leaves (alpha 1) on a transparent background, scattered in the card's
  // inscribed disc with hashed orientations and shades, drawn in order (later ones on top).
  Texture8 t = blank_texture("leaves", size, size, 4);
  struct Leaf {
    double cx, cy, c, s, len, wid, shade;
  };
  std::vector<Leaf> leaves;
  for (int i = 0; i < 18; ++i) {
    const double r = 0.32 * std::sqrt(hash01(i, 0, 251)), a = 2 * kPi * hash01(i, 1, 251);
    const double o = 2 * kPi * hash01(i, 2, 251);
    leaves.push_back({0.5 + r * std::cos(a), 0.5 + r * std::sin(a), std::cos(o), std::sin(o),
                      0.16 + 0.06 * hash01(i, 3, 251), 0.055 + 0.02 * hash01(i, 4, 251),
                      0.75 + 0.35 * hash01(i, 5, 251)});
  }
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double u = (x + 0.5) / size, v = (y + 0.5) / size;
      const Leaf* hit = nullptr;
      double along = 0;
      for (const Leaf& l : leaves) {
        const double du = u - l.cx, dv = v - l.cy;
        const double p = (du * l.c + dv * l.s) / l.len, q = (-du * l.s + dv * l.c) / l.wid;
        // A pointed leaf: |q| < (1 - p^2) tapers to tips at p = +-1.
        if (std::abs(p) < 1.0 && std::abs(q) < (1.0 - p * p)) {
          hit = &l;
          along = q;
        }
      }
      if (!hit) {
        put_texel(t, x, y, 0.12, 0.25, 0.08, 0.0);
        continue;
      }
      const double k = hit->shade * (0.85 + 0.15 * fbm(x * 0.15, y * 0.15, 252)) *
                       (std::abs(along) < 0.08 ? 1.25 : 1.0);  // the midrib
      put_texel(t, x, y, 0.13 * k, 0.33 * k, 0.09 * k, 1.0);
    }
  return t;
}

}  // namespace scenegen
