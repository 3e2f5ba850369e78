// Image-comparison metrics (metrics.hpp).
#include "panorelight/relight/metrics.hpp"

#include <algorithm>
#include <cmath>

#include "panorelight/core/error.hpp"

namespace pano {
namespace {

void check_one(const Image& a, const PixelMask& mask, const std::string& file) {
  if (a.nch() < 3) throw_input(file, "image has {} channels, need R G B", a.nch());
  if (!mask.empty() && mask.size() != a.npixels())
    throw_input(file, "mask is {} pixels, image {}x{}", mask.size(), a.width, a.height);
}

void check_pair(const Image& a, const Image& b, const PixelMask& mask, const std::string& file) {
  if (a.width != b.width || a.height != b.height)
    throw_input(file, "size mismatch: {}x{} against {}x{}", a.width, a.height, b.width, b.height);
  check_one(a, mask, file);
  check_one(b, mask, file);
}

inline bool counted(const PixelMask& m, size_t p) {
  return m.empty() || m[p];
}

// sRGB-encoded value in [0, 1].
inline double enc(float v) {
  return double(linear_to_srgb(std::clamp(v, 0.0f, 1.0f)));
}

std::vector<double> srgb_luma(const Image& a) {
  std::vector<double> y(a.npixels());
  const int nc = a.nch();
  for (size_t p = 0; p < y.size(); ++p) {
    const float* px = &a.data[p * nc];
    y[p] = 0.2126 * enc(px[0]) + 0.7152 * enc(px[1]) + 0.0722 * enc(px[2]);
  }
  return y;
}

// Separable normalised Gaussian (11 taps, σ = 1.5) with clamp-to-edge borders.
std::vector<double> gauss11(const std::vector<double>& src, int w, int h) {
  double g[11], sum = 0;
  for (int i = 0; i < 11; ++i) sum += g[i] = std::exp(-double((i - 5) * (i - 5)) / (2 * 1.5 * 1.5));
  for (double& v : g) v /= sum;
  std::vector<double> tmp(src.size()), out(src.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0;
      for (int i = 0; i < 11; ++i) s += g[i] * src[size_t(y) * w + std::clamp(x + i - 5, 0, w - 1)];
      tmp[size_t(y) * w + x] = s;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0;
      for (int i = 0; i < 11; ++i) s += g[i] * tmp[size_t(std::clamp(y + i - 5, 0, h - 1)) * w + x];
      out[size_t(y) * w + x] = s;
    }
  return out;
}

}  // namespace

PixelMask hit_mask(const Image& points, const std::string& file) {
  int a = points.channel_index("A");
  if (a < 0) throw_input(file, "intersection map has no A channel");
  PixelMask m(points.npixels());
  for (size_t p = 0; p < m.size(); ++p) m[p] = points.data[p * points.nch() + a] > 0.5f ? 1 : 0;
  return m;
}

// RMS over counted pixels and RGB of f(a) − f(b), f applied per value.
template <typename F>
double masked_rms_difference(const Image& a, const Image& b, const PixelMask& mask, F f) {
  double s = 0;
  size_t n = 0;
  for (size_t p = 0; p < a.npixels(); ++p) {
    if (!counted(mask, p)) continue;
    for (int c = 0; c < 3; ++c) {
      double d = f(a.data[p * a.nch() + c]) - f(b.data[p * b.nch() + c]);
      s += d * d;
    }
    n += 3;
  }
  return n ? std::sqrt(s / double(n)) : 0.0;
}

double rmse(const Image& a, const Image& b, const PixelMask& mask, const std::string& file) {
  check_pair(a, b, mask, file);
  return masked_rms_difference(a, b, mask, [](float v) { return double(v); });
}

double rms(const Image& a, const PixelMask& mask) {
  check_one(a, mask, "");
  double s = 0;
  size_t n = 0;
  for (size_t p = 0; p < a.npixels(); ++p) {
    if (!counted(mask, p)) continue;
    for (int c = 0; c < 3; ++c) s += double(a.data[p * a.nch() + c]) * a.data[p * a.nch() + c];
    n += 3;
  }
  return n ? std::sqrt(s / double(n)) : 0.0;
}

double max_value(const Image& a, const PixelMask& mask) {
  check_one(a, mask, "");
  double m = -INFINITY;
  for (size_t p = 0; p < a.npixels(); ++p)
    if (counted(mask, p))
      for (int c = 0; c < 3; ++c) m = std::max(m, double(a.data[p * a.nch() + c]));
  return std::isfinite(m) ? m : 0.0;
}

double min_value(const Image& a, const PixelMask& mask) {
  check_one(a, mask, "");
  double m = INFINITY;
  for (size_t p = 0; p < a.npixels(); ++p)
    if (counted(mask, p))
      for (int c = 0; c < 3; ++c) m = std::min(m, double(a.data[p * a.nch() + c]));
  return std::isfinite(m) ? m : 0.0;
}

size_t negative_pixels(const Image& a, const PixelMask& mask) {
  check_one(a, mask, "");
  size_t n = 0;
  for (size_t p = 0; p < a.npixels(); ++p) {
    if (!counted(mask, p)) continue;
    const float* px = &a.data[p * a.nch()];
    if (px[0] < 0 || px[1] < 0 || px[2] < 0) ++n;
  }
  return n;
}

double psnr(double rmse_value, double peak) {
  if (rmse_value == 0) return INFINITY;
  return 20.0 * std::log10(peak / rmse_value);
}

double srgb_psnr(const Image& a, const Image& b, const PixelMask& mask, const std::string& file) {
  check_pair(a, b, mask, file);
  return psnr(masked_rms_difference(a, b, mask, [](float v) { return double(enc(v)); }), 1.0);
}

std::vector<double> ssim_map(const Image& a, const Image& b, const std::string& file) {
  check_pair(a, b, {}, file);
  const int w = a.width, h = a.height;
  std::vector<double> x = srgb_luma(a), y = srgb_luma(b);
  std::vector<double> xx(x.size()), yy(x.size()), xy(x.size());
  for (size_t p = 0; p < x.size(); ++p) {
    xx[p] = x[p] * x[p];
    yy[p] = y[p] * y[p];
    xy[p] = x[p] * y[p];
  }
  std::vector<double> mx = gauss11(x, w, h), my = gauss11(y, w, h), sxx = gauss11(xx, w, h),
                      syy = gauss11(yy, w, h), sxy = gauss11(xy, w, h);
  const double C1 = 0.01 * 0.01, C2 = 0.03 * 0.03;  // (K·L)², K1 = 0.01, K2 = 0.03, L = 1
  std::vector<double> m(x.size());
  for (size_t p = 0; p < x.size(); ++p) {
    double vx = sxx[p] - mx[p] * mx[p], vy = syy[p] - my[p] * my[p], cxy = sxy[p] - mx[p] * my[p];
    m[p] = ((2 * mx[p] * my[p] + C1) * (2 * cxy + C2)) /
           ((mx[p] * mx[p] + my[p] * my[p] + C1) * (vx + vy + C2));
  }
  return m;
}

double ssim(const Image& a, const Image& b, const PixelMask& mask, const std::string& file) {
  check_pair(a, b, mask, file);
  const std::vector<double> m = ssim_map(a, b, file);
  double s = 0;
  size_t n = 0;
  for (size_t p = 0; p < m.size(); ++p) {
    if (!counted(mask, p)) continue;
    s += m[p];
    ++n;
  }
  return n ? s / double(n) : 1.0;
}

Image error_map(const Image& a, const Image& b, const PixelMask& mask, const std::string& file) {
  check_pair(a, b, mask, file);
  Image e(a.width, a.height, {"R", "G", "B"});
  for (size_t p = 0; p < a.npixels(); ++p) {
    if (!counted(mask, p)) continue;
    for (int c = 0; c < 3; ++c)
      e.data[p * 3 + c] = std::fabs(a.data[p * a.nch() + c] - b.data[p * b.nch() + c]);
  }
  return e;
}

TileErrors tile_errors(const Image& a, const Image& b, const PixelMask& mask, int tile_w,
                       int tile_h, const std::string& file) {
  check_pair(a, b, mask, file);
  if (tile_w < 1 || tile_h < 1)
    throw_usage("tile size {}x{}: must be at least 1x1", tile_w, tile_h);
  TileErrors t;
  t.tiles_x = (a.width + tile_w - 1) / tile_w;
  t.tiles_y = (a.height + tile_h - 1) / tile_h;
  const size_t n = size_t(t.tiles_x) * size_t(t.tiles_y);
  t.pixels.assign(n, 0);
  t.se.assign(n, 0.0);
  t.srgb_se.assign(n, 0.0);
  t.truth2.assign(n, 0.0);
  t.ssim.assign(n, 0.0);
  const std::vector<double> smap = ssim_map(a, b, file);
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const size_t p = size_t(y) * a.width + x;
      if (!counted(mask, p)) continue;
      const float* pa = &a.data[p * a.nch()];
      const float* pb = &b.data[p * b.nch()];
      const size_t i = size_t(y / tile_h) * t.tiles_x + x / tile_w;
      for (int c = 0; c < 3; ++c) {
        const double d = double(pa[c]) - pb[c], e = enc(pa[c]) - enc(pb[c]);
        t.se[i] += d * d;
        t.srgb_se[i] += e * e;
        t.truth2[i] += double(pb[c]) * pb[c];
      }
      t.ssim[i] += smap[p];
      ++t.pixels[i];
    }
  return t;
}

CompareStats compare_images(const Image& relit, const Image& truth, const PixelMask& mask,
                            const std::string& file) {
  check_pair(relit, truth, mask, file);
  CompareStats s;
  for (size_t p = 0; p < relit.npixels(); ++p)
    if (counted(mask, p)) ++s.pixels;
  s.rmse = rmse(relit, truth, mask, file);
  s.truth_rms = rms(truth, mask);
  s.rel_rmse = s.truth_rms > 0 ? s.rmse / s.truth_rms : (s.rmse > 0 ? INFINITY : 0.0);
  s.peak = max_value(truth, mask);
  s.psnr = psnr(s.rmse, s.peak);
  s.srgb_psnr = srgb_psnr(relit, truth, mask, file);
  s.ssim = ssim(relit, truth, mask, file);
  s.min_value = min_value(relit, mask);
  s.negative_pixels = negative_pixels(relit, mask);
  for (size_t p = 0; p < relit.npixels(); ++p)
    if (counted(mask, p))
      for (int c = 0; c < 3; ++c)
        s.max_abs_error = std::max(
            s.max_abs_error,
            std::fabs(double(relit.data[p * relit.nch() + c]) - truth.data[p * truth.nch() + c]));
  return s;
}

nlohmann::ordered_json stats_to_json(const CompareStats& s) {
  auto num = [](double v) -> nlohmann::ordered_json {
    if (std::isfinite(v)) return v;
    return nullptr;
  };
  nlohmann::ordered_json j;
  j["pixels"] = s.pixels;
  j["rmse"] = s.rmse;
  j["rel_rmse"] = num(s.rel_rmse);
  j["truth_rms"] = s.truth_rms;
  j["psnr_linear"] = num(s.psnr);
  j["psnr_linear_peak"] = s.peak;
  j["psnr_srgb"] = num(s.srgb_psnr);
  j["ssim"] = s.ssim;
  j["min_value"] = s.min_value;
  j["negative_pixels"] = s.negative_pixels;
  j["max_abs_error"] = s.max_abs_error;
  j["identical"] = s.rmse == 0;
  return j;
}

nlohmann::ordered_json metrics_conventions_json() {
  return {
      {"samples", "R G B of the counted (hit, A = 1) pixels"},
      {"rmse", "sqrt(mean((relit - truth)^2)) over counted pixels and 3 channels"},
      {"rel_rmse", "rmse / rms(truth)"},
      {"psnr_linear", "20 log10(peak / rmse), peak = max of truth (psnr_linear_peak)"},
      {"psnr_srgb", "on sRGB-encoded values clamped to [0,1], peak 1"},
      {"ssim",
       "Wang et al. 2004 on luminance 0.2126R'+0.7152G'+0.0722B' of sRGB values; "
       "Gaussian 11x11 sigma 1.5; C1=(0.01)^2, C2=(0.03)^2; clamp-to-edge borders; "
       "mean over counted pixels"},
      {"min_value", "smallest relit channel value over counted pixels (negative lobes)"},
      {"negative_pixels", "counted pixels with any channel < 0"},
      {"psnr_null", "null = infinite (identical images)"},
  };
}

}  // namespace pano
