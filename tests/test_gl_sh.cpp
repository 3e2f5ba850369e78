// The GLSL SH basis (gl/sh_glsl.hpp) against sh_eval (sh.hpp) on llvmpipe or any GL 4.5.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <random>

#include "panorelight/gl/context.hpp"
#include "panorelight/gl/sh_glsl.hpp"
#include "panorelight/math/sh.hpp"

using namespace pano;

TEST(GlSh, MatchesShEvalAtManyDirections) {
  gl::HeadlessContext ctx;
  std::vector<glm::vec3> dirs = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0},     {-1, 0, 0},
                                 {0, 1, 0}, {0, -1, 0}, {1e-4f, 0, 1}, {0.6f, -0.8f, 0}};
  std::mt19937 rng(7);
  std::normal_distribution<float> g;
  while (dirs.size() < 500) {
    glm::vec3 d(g(rng), g(rng), g(rng));
    if (glm::length(d) > 1e-3f) dirs.push_back(glm::normalize(d));
  }
  // Non-unit inputs are normalised, as sh_eval does.
  dirs.push_back({0, 0, 3.0f});
  dirs.push_back({-2.0f, 1.0f, 0.5f});
  for (int k : {1, 4, 9, 16, 25, 64}) {
    std::vector<float> y = gl::gpu_sh_eval(dirs, k);
    ASSERT_EQ(y.size(), dirs.size() * size_t(k));
    double worst = 0;
    for (size_t d = 0; d < dirs.size(); ++d) {
      double ref[kMaxCoeffs];
      sh_eval(glm::dvec3(dirs[d]), k, ref);
      for (int i = 0; i < k; ++i) worst = std::max(worst, std::abs(double(y[d * k + i]) - ref[i]));
    }
    // Float32 polynomial evaluation of |Y| ≤ 0.85 (L ≤ 7): errors of a few ulps, well under
    // the stated 1e-5 absolute tolerance.
    EXPECT_LT(worst, 1e-5) << "k = " << k;
  }
}

TEST(GlSh, DesignValues) {
  gl::HeadlessContext ctx;
  std::vector<float> y = gl::gpu_sh_eval({{0, 0, 1}, {1, 0, 0}, {0, 1, 0}}, 25);
  // DESIGN.md's values, float precision (1e-6 absolute).
  EXPECT_NEAR(y[0 * 25 + 0], 0.282094791774, 1e-6);
  EXPECT_NEAR(y[0 * 25 + 2], 0.488602511903, 1e-6);
  EXPECT_NEAR(y[0 * 25 + 12], 0.746352665180, 1e-6);
  EXPECT_NEAR(y[1 * 25 + 3], -0.488602511903, 1e-6);
  EXPECT_NEAR(y[1 * 25 + 24], 0.625835735449, 1e-6);
  EXPECT_NEAR(y[2 * 25 + 1], -0.488602511903, 1e-6);
  EXPECT_NEAR(y[2 * 25 + 9], 0.590043589927, 1e-6);
}
