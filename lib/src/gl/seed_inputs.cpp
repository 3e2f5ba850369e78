// Inputs of the seed GL path (gl/seed_inputs.hpp).
#include "panorelight/gl/seed_inputs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "panorelight/core/error.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/cubemap.hpp"
#include "panorelight/math/sh.hpp"
#include "panorelight/pack/ycube.hpp"

namespace pano::gl {

namespace fs = std::filesystem;

SeedMaps seed_maps_from_float(const ShMaps& maps) {
  SeedMaps s;
  s.width = maps.width;
  s.height = maps.height;
  s.k = maps.k;
  s.codes = pack_codes(maps, PackFormat::U8, PackScaleBias::PerMap);
  const size_t np = size_t(maps.width) * maps.height;
  s.q.resize(np * maps.k * 3);
  for (int i = 0; i < maps.k; ++i)
    for (size_t p = 0; p < np; ++p)
      for (int c = 0; c < 3; ++c)
        s.q[(size_t(i) * np + p) * 3 + c] =
            uint8_t(pack_quantise(maps.pixel(p)[i * 3 + c], s.codes[size_t(i) * 3 + c], 255));
  s.source = "quantised from " + maps.source;
  return s;
}

SeedMaps load_seed_maps(const PackInfo& info, const std::string& dir) {
  const std::string jf = (fs::path(dir) / "pack.json").string();
  if (info.basis != Basis::Sh)
    throw_input(jf, "the seed path relights SH maps, this pack is {}", basis_name(info.basis));
  if (info.format != PackFormat::U8)
    throw_input(jf,
                "the seed path needs u8 maps (pano-pack --format u8), this pack is {} ({}); "
                "use --path modern",
                pack_format_name(info.format), info.layout);
  SeedMaps s;
  s.k = info.k;
  s.width = info.width;
  s.height = info.height;
  // Map s = 3i + c (pack.hpp order): its file, that file's channel, scale and bias.
  s.codes.assign(size_t(s.k) * 3, MapCode{});
  const size_t np = size_t(s.width) * s.height;
  s.q.resize(np * s.k * 3);
  const int nch = info.layout == "rgba" ? 4 : 3;
  std::string cur;
  std::vector<uint16_t> img;
  for (size_t n = 0; n < info.maps.size(); ++n) {
    const PackMap& m = info.maps[n];
    MapCode code{float(m.scale), float(m.bias)};
    if (!std::isfinite(code.scale) || !std::isfinite(code.bias))
      throw_input(jf, "map {}: scale/bias not finite", n);
    s.codes[n] = code;
    if (m.channel < 0 || m.channel >= nch)
      throw_input(jf, "map {}: channel {} out of range", n, m.channel);
    if (m.file != cur) {
      // The stored bytes exactly (no colour or alpha conversion; size and depth checked).
      img = read_png_raw((fs::path(dir) / m.file).string(), s.width, s.height, nch, 8);
      cur = m.file;
    }
    const size_t i = n / 3, c = n % 3;
    for (size_t p = 0; p < np; ++p) s.q[(i * np + p) * 3 + c] = uint8_t(img[p * nch + m.channel]);
  }
  s.source = "pack:u8";
  return s;
}

namespace {

// Fills y_step's filter companion: second and first differences within faces.
void filter_bounds(SeedCubes& s) {
  const int n = s.size;
  s.filter_error.assign(size_t(s.k), 0.0);
  for (int i = 0; i < s.k; ++i) {
    double d2s = 0, d2t = 0, d1 = 0;
    for (int f = 0; f < 6; ++f) {
      const size_t base = (size_t(i) * 6 + f) * n * n;
      auto v = [&](int x, int j) { return s.value(i, base + size_t(j) * n + x); };
      for (int j = 0; j < n; ++j)
        for (int x = 0; x < n; ++x) {
          if (x + 1 < n) d1 = std::max(d1, std::abs(v(x + 1, j) - v(x, j)));
          if (j + 1 < n) d1 = std::max(d1, std::abs(v(x, j + 1) - v(x, j)));
          if (x > 0 && x + 1 < n)
            d2s = std::max(d2s, std::abs(v(x + 1, j) - 2 * v(x, j) + v(x - 1, j)));
          if (j > 0 && j + 1 < n)
            d2t = std::max(d2t, std::abs(v(x, j + 1) - 2 * v(x, j) + v(x, j - 1)));
        }
    }
    s.filter_error[size_t(i)] = 2.0 * (d2s + d2t) / 8.0 + d1 / 256.0;
  }
}

}  // namespace

SeedCubes make_seed_cubes(int k, int n, bool u8) {
  if (sh_band_for_count(k) < 0) throw_usage("k = {} is not a square 1..64", k);
  if (n < 2 || n > 4096) throw_usage("cube face size {} outside 2..4096", n);
  SeedCubes s;
  s.size = n;
  s.k = k;
  s.u8 = u8;
  const size_t per = size_t(6) * n * n;
  std::vector<double> all(per * k);
  for (int f = 0; f < 6; ++f)
    for (int j = 0; j < n; ++j)
      for (int x = 0; x < n; ++x) {
        double y[kMaxCoeffs];
        sh_eval(gl_cube_texel_direction(CubeFace(f), n, x, j), k, y);
        for (int i = 0; i < k; ++i) all[size_t(i) * per + (size_t(f) * n + j) * n + x] = y[i];
      }
  s.y_step.assign(size_t(k), 0.0);
  if (u8) {
    s.q.resize(per * k);
    s.codes.resize(size_t(k));
    for (int i = 0; i < k; ++i) {
      auto b = all.begin() + std::ptrdiff_t(size_t(i) * per);
      auto [lo, hi] = std::minmax_element(b, b + std::ptrdiff_t(per));
      MapCode code{float(*hi - *lo), float(*lo)};
      s.codes[size_t(i)] = code;
      for (size_t t = 0; t < per; ++t)
        s.q[size_t(i) * per + t] =
            uint8_t(pack_quantise(float(all[size_t(i) * per + t]), code, 255));
      // Half a step from rounding, plus float rounding of the decode (a few ulps of |Y| ≤ 1).
      s.y_step[size_t(i)] = code.scale / 510.0 + 1e-6;
    }
  } else {
    s.y.resize(per * k);
    for (size_t t = 0; t < all.size(); ++t) s.y[t] = float(all[t]);
    for (int i = 0; i < k; ++i) s.y_step[size_t(i)] = 1e-7;
  }
  s.source = fmt::format("generated {}x{} GL faces, {}", n, n, u8 ? "u8" : "float");
  filter_bounds(s);
  return s;
}

SeedCubes load_seed_cubes(const std::string& dir, int k) {
  const std::string jf = (fs::path(dir) / "ycube.json").string();
  const YcubeInfo cubes = read_ycube_info(dir);
  const int jk = cubes.options.k, n = cubes.options.size;
  const std::string format = ycube_format_name(cubes.options.format);
  if (jk < k) throw_input(jf, "holds k = {} basis cube-maps, the SH maps need {}", jk, k);
  if (cubes.maps.size() < size_t(k)) throw_input(jf, "'maps' lists fewer than {}", k);
  SeedCubes s;
  s.size = n;
  s.k = k;
  s.u8 = format == "u8";
  const size_t per = size_t(6) * n * n;
  if (s.u8) {
    s.q.resize(per * k);
    s.codes.resize(size_t(k));
  } else {
    s.y.resize(per * k);
  }
  s.y_step.assign(size_t(k), 0.0);
  for (int i = 0; i < k; ++i) {
    const YcubeMap& m = cubes.maps[size_t(i)];
    const std::string path = (fs::path(dir) / m.file).string();
    Image img = read_image(path);
    if (img.width != n || img.height != 6 * n || img.nch() != 1)
      throw_input(path, "is {}x{} with {} channels, want {}x{} one channel (cube layout)",
                  img.width, img.height, img.nch(), n, 6 * n);
    MapCode code;
    if (s.u8) {
      code = MapCode{float(m.scale), float(m.bias)};
      for (float& v : img.data) {
        uint32_t q = uint32_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
        v = pack_dequantise(q, code, 255);
      }
      s.codes[size_t(i)] = code;
    } else if (read_exr_envmap(path) != "cube") {
      throw_input(path, "has no envmap = cube attribute");
    }
    std::array<Image, 6> faces = cubemap_to_gl_faces(img, n);
    // Resampling error against Y_i itself (the OpenEXR texels are exact or quantised values
    // of Y_i; bilinear resampling adds an interpolation error): measured at every GL texel.
    double resample = 0;
    for (int f = 0; f < 6; ++f)
      for (int jj = 0; jj < n; ++jj)
        for (int x = 0; x < n; ++x) {
          double y[kMaxCoeffs];
          sh_eval(gl_cube_texel_direction(CubeFace(f), n, x, jj), i + 1, y);
          const float v = faces[size_t(f)].px(x, jj)[0];
          const size_t t = size_t(i) * per + (size_t(f) * n + jj) * n + x;
          if (s.u8) {
            s.q[t] = uint8_t(pack_quantise(v, code, 255));
            resample = std::max(resample, std::abs(s.value(i, t) - y[i]));
          } else {
            s.y[t] = v;
            resample = std::max(resample, std::abs(double(v) - y[i]));
          }
        }
    s.y_step[size_t(i)] = resample + 1e-6;
  }
  s.source = fmt::format("{} ({} {}x{})", dir, format, n, n);
  filter_bounds(s);
  return s;
}

}  // namespace pano::gl
