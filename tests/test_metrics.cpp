// Metrics against hand-computed values (metrics.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "panorelight/core/error.hpp"
#include "panorelight/relight/metrics.hpp"

using namespace pano;

namespace {
Image constant(int w, int h, float v) {
  Image img(w, h, {"R", "G", "B"});
  for (float& x : img.data) x = v;
  return img;
}
}  // namespace

TEST(Metrics, RmseAndPsnrOfAKnownError) {
  // truth 0.5 everywhere, relit 0.6: RMSE 0.1, relative 0.2; peak = max truth = 0.5,
  // PSNR = 20·log10(0.5/0.1) = 13.9794 dB. Tolerances: double rounding of float inputs
  // (0.6f − 0.5f = 0.1000000238), 1e-6.
  Image t = constant(16, 8, 0.5f), r = constant(16, 8, 0.6f);
  EXPECT_NEAR(rmse(r, t), 0.1, 1e-6);
  CompareStats s = compare_images(r, t);
  EXPECT_NEAR(s.rel_rmse, 0.2, 1e-6);
  EXPECT_EQ(s.peak, 0.5);
  EXPECT_NEAR(s.psnr, 20 * std::log10(5.0), 1e-5);
  EXPECT_NEAR(psnr(0.1, 1.0), 20.0, 1e-12);
  EXPECT_EQ(s.pixels, 128u);
  EXPECT_NEAR(s.max_abs_error, 0.1, 1e-6);
}

TEST(Metrics, SrgbPsnrOfAKnownEncodedError) {
  // truth 0, relit = sRGB⁻¹(0.1): encoded difference 0.1 → PSNR 20 dB (peak 1), to 1e-4 dB
  // (float transfer functions).
  Image t = constant(8, 8, 0.0f), r = constant(8, 8, srgb_to_linear(0.1f));
  EXPECT_NEAR(srgb_psnr(r, t), 20.0, 1e-4);
  // Values above 1 are clamped before encoding: 5 vs 1 encode alike.
  EXPECT_TRUE(std::isinf(srgb_psnr(constant(8, 8, 5.0f), constant(8, 8, 1.0f))));
}

TEST(Metrics, MaskSelectsPixels) {
  // Only pixel 0 differs (by 1 in R); masked out it contributes nothing.
  Image t = constant(4, 2, 0.25f), r = t;
  r.data[0] = 1.25f;
  PixelMask all(8, 1), none0(8, 1);
  none0[0] = 0;
  EXPECT_NEAR(rmse(r, t, all), std::sqrt(1.0 / 24.0), 1e-12);  // one sample of 24 off by 1
  EXPECT_EQ(rmse(r, t, none0), 0.0);
  Image e = error_map(r, t, all);
  EXPECT_EQ(e.data[0], 1.0f);
  EXPECT_EQ(e.data[1], 0.0f);
}

TEST(Metrics, SsimIsOneForIdenticalAndBelowOneForNoise) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Image a(64, 32, {"R", "G", "B"});
  for (float& v : a.data) v = u(rng);
  EXPECT_NEAR(ssim(a, a), 1.0, 1e-12);  // exact up to double rounding
  Image b = a;
  std::normal_distribution<float> g(0.0f, 0.1f);
  for (float& v : b.data) v += g(rng);
  double s = ssim(a, b);
  EXPECT_LT(s, 0.95);  // σ = 0.1 noise on a uniform random image: clearly below 1
  EXPECT_GT(s, 0.0);
  // Luminance shift alone lowers SSIM through the luminance term only.
  Image c = constant(32, 32, 0.2f), d = constant(32, 32, 0.3f);
  double s2 = ssim(c, d);
  double yc = linear_to_srgb(0.2f), yd = linear_to_srgb(0.3f), C1 = 1e-4;
  EXPECT_NEAR(s2, (2 * yc * yd + C1) / (yc * yc + yd * yd + C1), 1e-6);  // σ terms are 1
}

TEST(Metrics, MinValueAndNegativePixels) {
  Image a = constant(4, 4, 0.5f);
  a.data[3 * 5 + 1] = -0.25f;
  a.data[3 * 9 + 2] = -0.5f;
  EXPECT_EQ(min_value(a), -0.5);
  EXPECT_EQ(negative_pixels(a), 2u);
  PixelMask m(16, 1);
  m[9] = 0;
  EXPECT_EQ(min_value(a, m), -0.25);
  EXPECT_EQ(negative_pixels(a, m), 1u);
}

TEST(Metrics, RefusesMismatchedSizes) {
  EXPECT_THROW(rmse(constant(4, 4, 0), constant(4, 3, 0)), Error);
  EXPECT_THROW(ssim(constant(4, 4, 0), constant(5, 4, 0)), Error);
  EXPECT_THROW(rmse(constant(4, 4, 0), constant(4, 4, 0), PixelMask(3, 1)), Error);
}

TEST(Metrics, JsonWritesInfiniteAsNull) {
  Image a = constant(4, 4, 0.5f);
  auto j = stats_to_json(compare_images(a, a));
  EXPECT_TRUE(j["psnr_linear"].is_null());
  EXPECT_TRUE(j["identical"].get<bool>());
}
