// SH projection of equirectangular environments (envmap.hpp).
#include "panorelight/envmap.hpp"

#include <cmath>
#include <numbers>

#include "panorelight/error.hpp"
#include "panorelight/hash.hpp"
#include "panorelight/panorama.hpp"
#include "panorelight/parallel.hpp"
#include "panorelight/sh.hpp"

namespace pano {

double equirect_pixel_solid_angle(int y, int width, int height) {
  const double pi = std::numbers::pi;
  double e0 = pi / 2 - pi * y / height, e1 = pi / 2 - pi * (y + 1.0) / height;
  return 2.0 * pi / width * (std::sin(e0) - std::sin(e1));
}

EnvCoeffs project_env(const Image& env, int k, const std::string& file) {
  if (k < 1 || k > kMaxCoeffs) throw_usage("k = {} out of range 1..{}", k, kMaxCoeffs);
  if (env.width < 1 || env.height < 1 || env.nch() < 1) throw_input(file, "empty environment");
  const int nc = env.nch();
  const bool grey = nc < 3;
  for (size_t p = 0; p < env.npixels(); ++p)
    for (int c = 0; c < (grey ? 1 : 3); ++c) {
      float v = env.data[p * nc + c];
      if (!std::isfinite(v) || v < 0)
        throw_input(file, "radiance at pixel ({}, {}) is {} (must be finite and >= 0)",
                    p % env.width, p / env.width, v);
    }
  PanoramaSpec spec{Mapping::Equirect, env.width, env.height};
  // Per-row partial sums in parallel, then rows summed in order: thread-count independent.
  std::vector<double> rows(size_t(env.height) * k * 3, 0.0);
  parallel_blocks(size_t(env.height), 1, [&](size_t y0, size_t y1) {
    double Y[kMaxCoeffs];
    for (size_t y = y0; y < y1; ++y) {
      double dw = equirect_pixel_solid_angle(int(y), env.width, env.height);
      double* row = &rows[y * k * 3];
      for (int x = 0; x < env.width; ++x) {
        sh_eval(spec.pixel_direction(x, int(y)), k, Y);
        const float* px = env.px(x, int(y));
        for (int c = 0; c < 3; ++c) {
          double e = double(px[grey ? 0 : c]) * dw;
          for (int i = 0; i < k; ++i) row[i * 3 + c] += e * Y[i];
        }
      }
    }
  });
  EnvCoeffs out;
  out.k = k;
  out.width = env.width;
  out.height = env.height;
  out.file = file;
  out.e.assign(size_t(k) * 3, 0.0);
  for (int y = 0; y < env.height; ++y)
    for (int j = 0; j < k * 3; ++j) out.e[j] += rows[size_t(y) * k * 3 + j];
  return out;
}

EnvCoeffs load_env(const std::string& path, int k) {
  Image env = read_image(path);
  EnvCoeffs e = project_env(env, k, path);
  e.hash = hash_file(path);
  return e;
}

std::vector<float> env_weights(const EnvCoeffs& env) {
  std::vector<float> w(env.e.size());
  for (size_t j = 0; j < w.size(); ++j) w[j] = float(env.e[j] / std::numbers::pi);
  return w;
}

}  // namespace pano
