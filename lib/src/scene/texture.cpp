// panorelight — Texture::sample (scene.hpp): glTF UV space (u right, v down, row 0 = top),
// texel (x, y) centred at ((x + 0.5)/W, (y + 0.5)/H). Bilinear between the four nearest texel
// centres, or the texel containing (u, v) with the NEAREST magnification filter; the sampler's
// wrap modes (REPEAT, CLAMP_TO_EDGE, MIRRORED_REPEAT) per axis. Minification filters and
// mipmaps are not used. Non-finite UVs sample as (0, 0).
#include <cmath>

#include "panorelight/scene/scene.hpp"

namespace pano {
namespace {

int wrap_index(long long i, int n, Wrap w) {
  if (i >= 0 && i < n) return int(i);  // inside: every mode's identity (no division)
  switch (w) {
    case Wrap::Clamp:
      return int(i < 0 ? 0 : (i >= n ? n - 1 : i));
    case Wrap::Mirror: {
      long long p = 2LL * n;
      long long m = ((i % p) + p) % p;
      return int(m < n ? m : p - 1 - m);
    }
    case Wrap::Repeat:
    default:
      return int(((i % n) + n) % n);
  }
}

}  // namespace

glm::vec4 Texture::sample(glm::vec2 uv) const {
  glm::vec4 out(0, 0, 0, 1);
  if (width <= 0 || height <= 0 || channels <= 0) return out;
  double u = std::isfinite(uv.x) ? uv.x : 0.0, v = std::isfinite(uv.y) ? uv.y : 0.0;
  // Keep the texel coordinate within a range where floor() and the integer wrap are exact.
  auto limit = [](double x) { return std::fabs(x) < 1048576.0 ? x : std::fmod(x, 1048576.0); };
  double x = limit(u) * width, y = limit(v) * height;
  auto texel = [&](int tx, int ty) {
    const float* p = &data[(size_t(ty) * size_t(width) + size_t(tx)) * size_t(channels)];
    glm::vec4 t(0, 0, 0, 1);
    if (alpha_only) {
      t = glm::vec4(1, 1, 1, p[0]);
    } else if (channels == 1) {
      t = glm::vec4(p[0], p[0], p[0], 1);
    } else {
      for (int c = 0; c < channels && c < 4; ++c) t[c] = p[c];
    }
    return t;
  };
  if (nearest) {
    return texel(wrap_index((long long)std::floor(x), width, wrap_s),
                 wrap_index((long long)std::floor(y), height, wrap_t));
  }
  double fx = x - 0.5, fy = y - 0.5;
  double x0 = std::floor(fx), y0 = std::floor(fy);
  float ax = float(fx - x0), ay = float(fy - y0);
  int ix0 = wrap_index((long long)x0, width, wrap_s),
      ix1 = wrap_index((long long)x0 + 1, width, wrap_s);
  int iy0 = wrap_index((long long)y0, height, wrap_t),
      iy1 = wrap_index((long long)y0 + 1, height, wrap_t);
  glm::vec4 top = texel(ix0, iy0) * (1 - ax) + texel(ix1, iy0) * ax;
  glm::vec4 bot = texel(ix0, iy1) * (1 - ax) + texel(ix1, iy1) * ax;
  return top * (1 - ay) + bot * ay;
}

}  // namespace pano
