// Verification of GL frames (gl/verify.hpp).
#include "panorelight/gl/verify.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "panorelight/core/error.hpp"
#include "panorelight/math/grid_interp.hpp"

namespace pano::gl {

double image_peak(const Image& img) {
  double peak = 0;
  const int n = img.nch();
  for (size_t p = 0; p < img.npixels(); ++p)
    for (int c = 0; c < std::min(n, 3); ++c)
      peak = std::max(peak, double(std::abs(img.data[p * n + c])));
  return peak;
}

FrameCheck compare_frame(const Image& frame, const Image& ref, double tol,
                         const std::string& ref_file) {
  if (frame.width != ref.width || frame.height != ref.height)
    throw_input(ref_file, "is {}x{}, the GL frame {}x{}", ref.width, ref.height, frame.width,
                frame.height);
  if (ref.nch() < 3 || frame.nch() < 3) throw_input(ref_file, "needs R G B channels");
  FrameCheck r;
  r.tolerance = tol;
  r.peak = image_peak(ref);
  double sum2 = 0;
  const int nf = frame.nch(), nr = ref.nch();
  for (int y = 0; y < ref.height; ++y)
    for (int x = 0; x < ref.width; ++x) {
      const size_t p = size_t(y) * ref.width + x;
      for (int c = 0; c < 3; ++c) {
        const float g = frame.data[p * nf + c], v = ref.data[p * nr + c];
        // NaN in either counts as an infinite error.
        double e = std::abs(double(g) - double(v));
        if (!std::isfinite(e)) e = INFINITY;
        sum2 += std::isfinite(e) ? e * e : 0.0;
        if (e > r.max_error || r.x < 0) {
          r.max_error = e;
          r.x = x;
          r.y = y;
          r.channel = c;
          r.gl_value = g;
          r.ref_value = v;
        }
      }
    }
  r.rmse = std::sqrt(sum2 / double(std::max<size_t>(1, ref.npixels() * 3)));
  r.ok = r.max_error <= tol;
  return r;
}

namespace {

// The pixels with an RGB channel off the reference by more than tol (or not finite).
size_t pixels_over(const Image& frame, const Image& ref, double tol) {
  const int nf = frame.nch(), nr = ref.nch();
  size_t over = 0;
  for (size_t p = 0; p < ref.npixels(); ++p) {
    bool bad = false;
    for (int ch = 0; ch < 3; ++ch) {
      const double e = std::abs(double(frame.data[p * nf + ch]) - double(ref.data[p * nr + ch]));
      bad |= !(e <= tol);
    }
    over += bad;
  }
  return over;
}

}  // namespace

NearFieldCheck nearfield_frame_check(const Image& frame, const Image& ref,
                                     const std::string& ref_file) {
  NearFieldCheck c;
  const double peak = image_peak(ref);
  const double tol = peak > 0 ? 1e-3 * peak : 1e-6;
  c.frame = compare_frame(frame, ref, tol, ref_file);
  c.pixels = ref.npixels();
  c.over = pixels_over(frame, ref, tol);
  c.allowed = c.pixels / 1000;
  c.ok = c.over <= c.allowed && c.frame.rmse <= tol;
  return c;
}

NearFieldCheck traced_frame_check(const Image& frame, const Image& ref, double tolerance,
                                  const std::string& ref_file) {
  NearFieldCheck c;
  c.frame = compare_frame(frame, ref, tolerance, ref_file);
  c.pixels = ref.npixels();
  c.over = pixels_over(frame, ref, tolerance);
  c.allowed = size_t(std::ceil(kTracedEdgeFraction * double(c.pixels)));
  c.ok = c.over <= c.allowed;
  return c;
}

double frame_tolerance(RenderPath path, const Light& light, double peak, const SeedMaps* seed,
                       const SeedCubes* cubes, const Image* points) {
  const double base = peak > 0 ? 1e-3 * peak : 1e-6;
  if (path == RenderPath::Modern) return base;
  if (!seed || !cubes) throw_usage("seed tolerance needs the seed inputs");
  const double cmax = std::max({light.color.x, light.color.y, light.color.z});
  double smax = light.intensity * cmax;
  if (light.type == LightType::Point) {
    if (!points) throw_input("points.exr", "a point light needs the intersection map");
    const int ix = points->channel_index("P.X"), iy = points->channel_index("P.Y"),
              iz = points->channel_index("P.Z"), ia = points->channel_index("A");
    double fmax = 0;
    for (size_t p = 0; p < points->npixels(); ++p) {
      const float* v = &points->data[p * points->nch()];
      if (v[ia] <= 0.5f) continue;
      glm::dvec3 L = light.position - glm::dvec3(v[ix], v[iy], v[iz]);
      double d = std::sqrt(L.x * L.x + L.y * L.y + L.z * L.z);
      if (d <= 1e-6) continue;
      fmax = std::max(fmax, light.scale_toward(L, d));
    }
    smax = fmax * cmax;
  }
  double sum = 0;
  for (int i = 0; i < seed->k; ++i) {
    int l = 0;
    while ((l + 1) * (l + 1) <= i) ++l;
    const double ymax = std::sqrt((2.0 * l + 1.0) / (4.0 * std::numbers::pi));
    double dc = 0, cm = 0;
    for (int c = 0; c < 3; ++c) {
      const MapCode& code = seed->codes[size_t(i) * 3 + c];
      dc = std::max(dc, double(std::abs(code.scale)) / 510.0);
      cm = std::max({cm, double(std::abs(code.bias)), double(std::abs(code.bias + code.scale))});
    }
    const double dy = cubes->y_step[size_t(i)] + cubes->filter_error[size_t(i)];
    sum += dc * (ymax + dy) + cm * dy;
  }
  return smax * sum + base;
}

double cpca_frame_tolerance(const CpcaModel& m, const Light& light, double peak, bool filters,
                            const Image* points) {
  const double base = peak > 0 ? 1e-3 * peak : 1e-6;
  if (!filters) return base;
  const size_t P = m.npixels(), T = size_t(m.terms);
  const int np = m.grid.n_phi, nt = m.grid.n_theta;
  const GridInterpolator interp(m.grid);
  const double cmax = std::max({light.color.x, light.color.y, light.color.z});
  int ix = -1, iy = -1, iz = -1, ia = -1;
  if (light.type == LightType::Point) {
    if (!points) throw_input("points.exr", "a point light needs the intersection map");
    ix = points->channel_index("P.X"), iy = points->channel_index("P.Y"),
    iz = points->channel_index("P.Z"), ia = points->channel_index("A");
    if (ix < 0 || iy < 0 || iz < 0 || ia < 0 || points->npixels() != P)
      throw_input("points.exr",
                  "intersection map needs channels P.X P.Y P.Z A at the model's size");
  }
  double worst = 0;
  for (size_t p = 0; p < P; ++p) {
    double s = light.intensity * cmax;
    glm::dvec3 L = light.direction;
    if (light.type == LightType::Point) {
      const float* v = &points->data[p * size_t(points->nch())];
      if (v[ia] <= 0.5f) continue;
      L = light.position - glm::dvec3(v[ix], v[iy], v[iz]);
      const double d = std::sqrt(L.x * L.x + L.y * L.y + L.z * L.z);
      if (!(d > 1e-6)) continue;
      s = cmax * light.scale_toward(L, d);
    }
    // grid_interp.hpp's footprint of L.
    double u = 0, v = 0;
    interp.ring_coords(L, u, v);
    v = std::clamp(v, 0.0, double(nt - 1));
    int i0 = int(std::floor(u)) % np;
    if (i0 < 0) i0 += np;
    const int i1 = (i0 + 1) % np, j0 = std::min(int(std::floor(v)), nt - 1),
              j1 = std::min(j0 + 1, nt - 1);
    const float* w = &m.coeffs[p * T];
    auto g = [&](int i, int j) {
      const float* f = m.function_row(m.cluster[p], size_t(j) * size_t(np) + size_t(i));
      double x = f[T];
      for (size_t k = 0; k < T; ++k) x += double(w[k]) * f[k];
      return x;
    };
    const double g00 = g(i0, j0), g10 = g(i1, j0), g01 = g(i0, j1), g11 = g(i1, j1);
    const double e = (std::max(std::abs(g10 - g00), std::abs(g11 - g01)) +
                      std::max(std::abs(g01 - g00), std::abs(g11 - g10))) /
                     256.0;
    const double a = std::max(
        {std::abs(m.colour[p * 3]), std::abs(m.colour[p * 3 + 1]), std::abs(m.colour[p * 3 + 2])});
    worst = std::max(worst, std::abs(s) * a * e);
  }
  return worst + base;
}

std::string verify_reference_path(const std::string& dir, size_t i) {
  return (std::filesystem::path(dir) / fmt::format("{:04d}.exr", i)).string();
}

}  // namespace pano::gl
