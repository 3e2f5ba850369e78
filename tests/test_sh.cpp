// SH basis against DESIGN.md's values, the addition theorem, and orthonormality.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>

#include "panorelight/math/lightgrid.hpp"
#include "panorelight/math/sh.hpp"

using namespace pano;

TEST(SH, DesignValues) {
  double y[64];
  const double tol = 1e-11;
  sh_eval(glm::dvec3(0, 0, 1), 64, y);
  EXPECT_NEAR(y[0], 0.282094791774, tol);
  EXPECT_NEAR(y[2], 0.488602511903, tol);
  EXPECT_NEAR(y[6], 0.630783130505, tol);
  EXPECT_NEAR(y[12], 0.746352665180, tol);
  EXPECT_NEAR(y[20], 0.846284375322, tol);
  sh_eval(glm::dvec3(1, 0, 0), 64, y);
  EXPECT_NEAR(y[3], -0.488602511903, tol);
  EXPECT_NEAR(y[8], 0.546274215296, tol);
  EXPECT_NEAR(y[15], -0.590043589927, tol);
  EXPECT_NEAR(y[24], 0.625835735449, tol);
  sh_eval(glm::dvec3(0, 1, 0), 64, y);
  EXPECT_NEAR(y[1], -0.488602511903, tol);
  EXPECT_NEAR(y[9], 0.590043589927, tol);
}

// Addition theorem: Σ_m Y_lm(a) Y_lm(b) = (2l+1)/(4π) P_l(a·b); with a = b, Σ_i Y_i² = k/4π.
TEST(SH, AdditionTheorem) {
  double ya[64], yb[64];
  glm::dvec3 dirs[] = {{0.3, -0.5, 0.81}, {-0.9, 0.1, -0.2}, {0, 0, -1}, {0.6, 0.8, 0}};
  for (auto a : dirs)
    for (auto b : dirs) {
      a = glm::normalize(a);
      b = glm::normalize(b);
      sh_eval(a, 64, ya);
      sh_eval(b, 64, yb);
      for (int l = 0; l <= kMaxBand; ++l) {
        double s = 0;
        for (int m = -l; m <= l; ++m) s += ya[sh_index(l, m)] * yb[sh_index(l, m)];
        double expect = (2 * l + 1) / (4 * std::numbers::pi) * legendre(l, glm::dot(a, b));
        EXPECT_NEAR(s, expect, 1e-12) << "l=" << l;
      }
    }
}

TEST(SH, OrthonormalOnGaussGrid) {
  LightGrid g = make_grid("gauss:16");
  std::vector<double> gram(64 * 64, 0.0);
  double y[64];
  for (size_t s = 0; s < g.size(); ++s) {
    sh_eval(g.dirs[s], 64, y);
    for (int i = 0; i < 64; ++i)
      for (int j = 0; j < 64; ++j) gram[i * 64 + j] += g.weights[s] * y[i] * y[j];
  }
  for (int i = 0; i < 64; ++i)
    for (int j = 0; j < 64; ++j) EXPECT_NEAR(gram[i * 64 + j], i == j ? 1.0 : 0.0, 1e-12);
}

TEST(SH, ClampedCosineBands) {
  const double pi = std::numbers::pi;
  EXPECT_NEAR(clamped_cosine_band(0), pi, 1e-14);
  EXPECT_NEAR(clamped_cosine_band(1), 2 * pi / 3, 1e-14);
  EXPECT_NEAR(clamped_cosine_band(2), pi / 4, 1e-14);
  EXPECT_NEAR(clamped_cosine_band(3), 0.0, 1e-14);
  EXPECT_NEAR(clamped_cosine_band(4), -pi / 24, 1e-14);
  EXPECT_NEAR(clamped_cosine_band(6), pi / 64, 1e-14);
}

TEST(SH, BandForCount) {
  EXPECT_EQ(sh_band_for_count(1), 0);
  EXPECT_EQ(sh_band_for_count(16), 3);
  EXPECT_EQ(sh_band_for_count(64), 7);
  EXPECT_EQ(sh_band_for_count(15), -1);
  EXPECT_EQ(sh_band_for_count(81), -1);
}
