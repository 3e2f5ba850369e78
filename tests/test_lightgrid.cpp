// Light grids: weights sum to 4π (2π hemisphere) and integrate Y_i Y_j exactly in band.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>

#include "panorelight/core/error.hpp"
#include "panorelight/math/lightgrid.hpp"
#include "panorelight/math/sh.hpp"

using namespace pano;
constexpr double kPi = std::numbers::pi;

static double max_gram_error(const LightGrid& g, int k) {
  std::vector<double> gram(k * k, 0.0);
  double y[64];
  for (size_t s = 0; s < g.size(); ++s) {
    sh_eval(g.dirs[s], k, y);
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j) gram[i * k + j] += g.weights[s] * y[i] * y[j];
  }
  double e = 0;
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) e = std::max(e, std::abs(gram[i * k + j] - (i == j)));
  return e;
}

TEST(LightGrid, WeightsSum) {
  for (const char* s : {"latlong:16x32", "latlong:7x9", "gauss:8", "fibonacci:512"}) {
    LightGrid g = make_grid(s);
    double sum = 0;
    for (double w : g.weights) sum += w;
    EXPECT_NEAR(sum, 4 * kPi, 1e-12) << s;
    for (auto& d : g.dirs) EXPECT_NEAR(glm::length(d), 1.0, 1e-14);
  }
  LightGrid h = make_grid("hemi-latlong:8x32");
  double sum = 0;
  for (double w : h.weights) sum += w;
  EXPECT_NEAR(sum, 2 * kPi, 1e-12);
  for (auto& d : h.dirs) EXPECT_GT(d.z, 0.0);
}

TEST(LightGrid, FejerExactToBandLimit) {
  // 16x32 integrates every product of band ≤ 7 (k = 64) exactly.
  LightGrid g = make_grid("latlong:16x32");
  EXPECT_EQ(g.size(), 512u);
  EXPECT_EQ(g.exact_band(), 7);
  EXPECT_LT(max_gram_error(g, 64), 1e-12);
  // Plain sin θ weights (the naive rule) leave errors near 1e-2 on the same grid.
  LightGrid naive = g;
  double sum = 0;
  for (size_t s = 0; s < g.size(); ++s) {
    double th = std::acos(g.dirs[s].z);
    naive.weights[s] = std::sin(th) * (kPi / 16) * (2 * kPi / 32);
    sum += naive.weights[s];
  }
  EXPECT_GT(max_gram_error(naive, 64), 1e-3);
}

TEST(LightGrid, GaussExact) {
  LightGrid g = make_grid("gauss:8");
  EXPECT_EQ(g.exact_band(), 7);
  EXPECT_LT(max_gram_error(g, 64), 1e-12);
}

TEST(LightGrid, BadSpecs) {
  for (const char* s : {"latlong", "latlong:16", "latlong:0x32", "latlong:16x", "cube:6",
                        "fibonacci:-3", "gauss:99999", "latlong:16x32x2", "fibonacci:1e3"}) {
    try {
      make_grid(s);
      ADD_FAILURE() << "accepted " << s;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), Exit::Usage) << s;
    }
  }
}

TEST(LightGrid, JsonRoundTrip) {
  LightGrid g = make_grid("latlong:8x16");
  LightGrid r = grid_from_json(grid_to_json(g), "m.json");
  EXPECT_EQ(r.spec(), g.spec());
  ASSERT_EQ(r.size(), g.size());
  auto j = grid_to_json(g);
  j["directions"][3][0] = 0.5;
  EXPECT_THROW(grid_from_json(j, "m.json"), Error);
}

// Fibonacci grids count lights, not rings: up to the 65536-light cap (fibonacci:8192 is a dense
// grid the fits stream), one more is refused.
TEST(LightGrid, FibonacciUpToTheLightCap) {
  EXPECT_EQ(make_grid("fibonacci:8192").size(), 8192u);
  EXPECT_EQ(make_grid("fibonacci:65536").size(), 65536u);
  EXPECT_THROW(make_grid("fibonacci:65537"), Error);
  EXPECT_THROW(make_grid("gauss:4097"), Error);
}

// Found by fuzz_spec: huge grids must be refused before their directions are built.
TEST(LightGrid, TooManyLightsRefusedUpFront) {
  for (const char* s : {"gauss:822", "latlong:4096x4096", "hemi-latlong:300x300"}) {
    try {
      make_grid(s);
      ADD_FAILURE() << "accepted " << s;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), Exit::Usage) << s;
      EXPECT_NE(std::string(e.what()).find("more than 65536"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(make_grid("gauss:181").size(), 181u * 362u);
}
