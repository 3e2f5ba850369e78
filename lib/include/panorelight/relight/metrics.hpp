// panorelight — image-comparison metrics for relit images against ground truth (DESIGN.md
// "Accuracy is measured"). Reused by pano-relight --compare, pano-glview --verify and
// pano-report.
//
// Conventions (stated once here, stamped into compare.json by metrics_conventions_json()):
//   * Images are compared on their first three channels (R G B, linear Rec.709), over the
//     pixels of a mask (1 = counted; an empty mask counts every pixel).
//   * rmse = sqrt(mean over counted pixels and the 3 channels of (a − b)²).
//   * relative rmse = rmse / rms(truth), rms over the same samples (0/0 → 0, x/0 → inf).
//   * psnr(rmse, peak) = 20·log10(peak / rmse) dB; linear PSNR uses peak = max of the truth
//     over the counted samples (recorded next to it); +inf when rmse = 0.
//   * sRGB PSNR: both images encoded with the IEC 61966-2-1 sRGB transfer after clamping to
//     [0, 1] (image.hpp linear_to_srgb), peak 1.
//   * SSIM (Wang, Bovik, Sheikh, Simoncelli 2004): on the luminance Y = 0.2126 R' + 0.7152 G'
//     + 0.0722 B' of the sRGB-encoded values R'G'B' ∈ [0, 1]; Gaussian window 11x11,
//     σ = 1.5, normalised; C1 = (0.01·1)², C2 = (0.03·1)² (dynamic range 1); borders by
//     clamp-to-edge (replicated) pixels so every pixel has a window; the mean SSIM is the
//     mean of the SSIM map over the counted pixels.
//   * min value: the smallest channel value of the relit image over counted pixels (negative
//     lobes); negative pixels: counted pixels with any of R, G, B < 0.
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "panorelight/io/image.hpp"

namespace pano {

// Per-pixel mask, W·H entries, 1 = counted. Empty = every pixel.
using PixelMask = std::vector<uint8_t>;

// The mask of hit pixels of an intersection map (channel "A" > 0.5). Throws Error BadInput
// naming `file` when the image has no A channel.
PixelMask hit_mask(const Image& points, const std::string& file);

// All functions below require a and b of equal size with ≥ 3 channels and a mask that is
// empty or W·H long; they throw Error BadInput naming `file` otherwise.
double rmse(const Image& a, const Image& b, const PixelMask& mask = {},
            const std::string& file = "");
double rms(const Image& a, const PixelMask& mask = {});
double max_value(const Image& a, const PixelMask& mask = {});
double min_value(const Image& a, const PixelMask& mask = {});
size_t negative_pixels(const Image& a, const PixelMask& mask = {});
// 20·log10(peak / rmse); +inf for rmse = 0.
double psnr(double rmse_value, double peak);
double srgb_psnr(const Image& a, const Image& b, const PixelMask& mask = {},
                 const std::string& file = "");
double ssim(const Image& a, const Image& b, const PixelMask& mask = {},
            const std::string& file = "");
// The SSIM map (W·H values, the per-pixel index of the mean above; every pixel).
std::vector<double> ssim_map(const Image& a, const Image& b, const std::string& file = "");
// |a − b| per channel (R G B), zero outside the mask.
Image error_map(const Image& a, const Image& b, const PixelMask& mask = {},
                const std::string& file = "");

struct CompareStats {
  size_t pixels = 0;  // counted pixels
  double rmse = 0, rel_rmse = 0, truth_rms = 0;
  double peak = 0, psnr = 0;  // linear PSNR against peak = max of truth
  double srgb_psnr = 0;       // peak 1
  double ssim = 0;
  double min_value = 0;  // of `relit`
  size_t negative_pixels = 0;
  double max_abs_error = 0;
};

// Per-tile sums of one comparison of a against b (the truth), for maps of the error over the
// panorama (pano-report's adaptive k): tiles of tile_w x tile_h pixels in row-major order (the
// last column and row of tiles short), over the counted pixels of each tile:
//   pixels; se = sum over R G B of (a - b)^2; srgb_se = the same on sRGB-encoded values clamped
//   to [0, 1] (as srgb_psnr); truth2 = sum over R G B of b^2; ssim = sum of ssim_map's values.
struct TileErrors {
  int tiles_x = 0, tiles_y = 0;
  std::vector<size_t> pixels;
  std::vector<double> se, srgb_se, truth2, ssim;
};
// tile_w, tile_h >= 1 (Error Usage otherwise).
TileErrors tile_errors(const Image& a, const Image& b, const PixelMask& mask, int tile_w,
                       int tile_h, const std::string& file = "");

// Every metric above for `relit` against `truth`.
CompareStats compare_images(const Image& relit, const Image& truth, const PixelMask& mask = {},
                            const std::string& file = "");
// JSON object of the stats; infinite PSNRs are written as null with "identical": true.
nlohmann::ordered_json stats_to_json(const CompareStats& s);
nlohmann::ordered_json metrics_conventions_json();

}  // namespace pano
