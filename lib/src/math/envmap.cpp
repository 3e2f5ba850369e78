// SH projection of environments in three layouts (envmap.hpp).
#include "panorelight/math/envmap.hpp"

#include <OpenEXR/ImfEnvmap.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "panorelight/core/error.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/math/cubemap.hpp"
#include "panorelight/math/panorama.hpp"
#include "panorelight/math/sh.hpp"

namespace pano {

double equirect_pixel_solid_angle(int y, int width, int height) {
  const double pi = std::numbers::pi;
  double e0 = pi / 2 - pi * y / height, e1 = pi / 2 - pi * (y + 1.0) / height;
  return 2.0 * pi / width * (std::sin(e0) - std::sin(e1));
}

namespace {

constexpr double kPi = std::numbers::pi;

// Solid angle of the rectangle [u0, u1] x [v0, v1] on the cube face z = 1 (seen from 0).
double face_rect_solid_angle(double u0, double u1, double v0, double v1) {
  auto F = [](double u, double v) { return std::atan2(u * v, std::sqrt(1 + u * u + v * v)); };
  return F(u1, v1) - F(u0, v1) - F(u1, v0) + F(u0, v0);
}

// The cell [c − h/2, c + h/2] ∩ [lo, hi] of sample c.
void clipped_cell(double c, double h, double lo, double hi, double& a, double& b) {
  a = std::max(lo, c - h / 2);
  b = std::min(hi, c + h / 2);
}

}  // namespace

const char* env_layout_name(EnvLayout l) {
  switch (l) {
    case EnvLayout::Equirect:
      return "equirect";
    case EnvLayout::ExrLatLong:
      return "exr-latlong";
    case EnvLayout::ExrCube:
      return "exr-cube";
  }
  return "";
}

void check_env_size(EnvLayout layout, int width, int height, const std::string& file) {
  if (width < 1 || height < 1) throw_input(file, "empty environment");
  if (layout == EnvLayout::ExrCube && height != 6 * width)
    throw_input(file, "envmap cube: size {}x{} is not s x 6s", width, height);
  if (layout == EnvLayout::ExrLatLong && (width < 2 || height < 2))
    throw_input(file, "envmap latlong: size {}x{} is below 2x2", width, height);
}

EnvPixel env_pixel(EnvLayout layout, int x, int y, int width, int height) {
  switch (layout) {
    case EnvLayout::Equirect: {
      PanoramaSpec spec{Mapping::Equirect, width, height};
      return {spec.pixel_direction(x, y), equirect_pixel_solid_angle(y, width, height)};
    }
    case EnvLayout::ExrLatLong: {
      const IMATH_NAMESPACE::Box2i dw({0, 0}, {width - 1, height - 1});
      IMATH_NAMESPACE::V3f d = Imf::LatLongMap::direction(dw, IMATH_NAMESPACE::V2f(x, y));
      double beta = kPi / 2 - kPi * y / (height - 1), b0, b1;
      clipped_cell(beta, kPi / (height - 1), -kPi / 2, kPi / 2, b0, b1);
      double dl = 2 * kPi / (width - 1) * (x == 0 || x == width - 1 ? 0.5 : 1.0);
      return {glm::normalize(glm::dvec3(d.x, d.y, d.z)), dl * (std::sin(b1) - std::sin(b0))};
    }
    case EnvLayout::ExrCube: {
      const int s = width;
      glm::dvec2 pif;
      exr_cube_face_of_pixel(s, glm::dvec2(x, y), pif);
      double u0 = -1, u1 = 1, v0 = -1, v1 = 1;
      if (s > 1) {
        const double h = 2.0 / (s - 1);
        clipped_cell(pif.x * h - 1, h, -1, 1, u0, u1);
        clipped_cell(pif.y * h - 1, h, -1, 1, v0, v1);
      }
      return {glm::normalize(exr_cube_pixel_direction(s, x, y)),
              face_rect_solid_angle(u0, u1, v0, v1)};
    }
  }
  return {};
}

EnvCoeffs project_env(const Image& env, int k, const std::string& file, EnvLayout layout) {
  if (k < 1 || k > kMaxCoeffs) throw_usage("k = {} out of range 1..{}", k, kMaxCoeffs);
  if (env.nch() < 1) throw_input(file, "empty environment");
  check_env_size(layout, env.width, env.height, file);
  const int nc = env.nch();
  const bool grey = nc < 3;
  for (size_t p = 0; p < env.npixels(); ++p)
    for (int c = 0; c < (grey ? 1 : 3); ++c) {
      float v = env.data[p * nc + c];
      if (!std::isfinite(v) || v < 0)
        throw_input(file, "radiance at pixel ({}, {}) is {} (must be finite and >= 0)",
                    p % env.width, p / env.width, v);
    }
  // Per-row partial sums in parallel, then rows summed in order: thread-count independent.
  std::vector<double> rows(size_t(env.height) * k * 3, 0.0);
  parallel_blocks(size_t(env.height), 1, [&](size_t y0, size_t y1) {
    double Y[kMaxCoeffs];
    for (size_t y = y0; y < y1; ++y) {
      double* row = &rows[y * k * 3];
      for (int x = 0; x < env.width; ++x) {
        const EnvPixel ep = env_pixel(layout, x, int(y), env.width, env.height);
        sh_eval(ep.dir, k, Y);
        const float* px = env.px(x, int(y));
        for (int c = 0; c < 3; ++c) {
          double e = double(px[grey ? 0 : c]) * ep.solid_angle;
          for (int i = 0; i < k; ++i) row[i * 3 + c] += e * Y[i];
        }
      }
    }
  });
  EnvCoeffs out;
  out.layout = layout;
  out.k = k;
  out.width = env.width;
  out.height = env.height;
  out.file = file;
  out.e.assign(size_t(k) * 3, 0.0);
  for (int y = 0; y < env.height; ++y)
    for (int j = 0; j < k * 3; ++j) out.e[j] += rows[size_t(y) * k * 3 + j];
  return out;
}

EnvImage read_env_image(const std::string& path) {
  EnvImage e;
  e.image = read_image(path);
  e.file = path;
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".exr") {
    std::string envmap = read_exr_envmap(path);
    if (envmap == "cube") e.layout = EnvLayout::ExrCube;
    if (envmap == "latlong") e.layout = EnvLayout::ExrLatLong;
  }
  check_env_size(e.layout, e.image.width, e.image.height, path);
  const int nc = e.image.nch();
  for (size_t p = 0; p < e.image.npixels(); ++p)
    for (int c = 0; c < (nc < 3 ? 1 : 3); ++c) {
      float v = e.image.data[p * nc + c];
      if (!std::isfinite(v) || v < 0)
        throw_input(path, "radiance at pixel ({}, {}) is {} (must be finite and >= 0)",
                    p % e.image.width, p / e.image.width, v);
    }
  e.hash = hash_file(path);
  return e;
}

EnvCoeffs project_env(const EnvImage& env, int k) {
  EnvCoeffs c = project_env(env.image, k, env.file, env.layout);
  c.hash = env.hash;
  return c;
}

EnvCoeffs load_env(const std::string& path, int k) {
  return project_env(read_env_image(path), k);
}

std::vector<float> env_weights(const EnvCoeffs& env) {
  std::vector<float> w(env.e.size());
  for (size_t j = 0; j < w.size(); ++j) w[j] = float(env.e[j] / std::numbers::pi);
  return w;
}

}  // namespace pano
