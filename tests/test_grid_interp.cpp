// Grid interpolation (grid_interp.hpp): the floor's and the data-adaptive bases' rule.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>
#include <random>

#include "panorelight/math/grid_interp.hpp"

namespace pano {
namespace {

constexpr double kPi = std::numbers::pi;

const char* kSpecs[] = {"latlong:16x32",    "latlong:5x7",    "latlong:1x8",   "hemi-latlong:8x32",
                        "hemi-latlong:3x5", "gauss:8",        "gauss:3",       "fibonacci:512",
                        "fibonacci:37",     "fibonacci:4096", "latlong:64x128"};

glm::dvec3 random_dir(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  glm::dvec3 d;
  do d = {n(rng), n(rng), n(rng)};
  while (glm::length(d) < 1e-6);
  return glm::normalize(d);
}

void check_valid(const GridTaps& t, size_t n, const std::string& what) {
  double sum = 0;
  for (int k = 0; k < 4; ++k) {
    EXPECT_GE(t.weight[k], 0.0f) << what;
    EXPECT_LT(t.index[k], n) << what;
    if (t.weight[k] == 0.0f) {
      EXPECT_EQ(t.index[k], 0u) << what;
    }
    sum += t.weight[k];
  }
  EXPECT_NEAR(sum, 1.0, 1e-6) << what;
}

double weight_of(const GridTaps& t, uint32_t i) {
  double w = 0;
  for (int k = 0; k < 4; ++k)
    if (t.index[k] == i) w += t.weight[k];
  return w;
}

TEST(GridInterp, WeightOneAtEveryGridLight) {
  for (const char* spec : kSpecs) {
    LightGrid g = make_grid(spec);
    GridInterpolator gi(g);
    EXPECT_EQ(gi.bilinear(), g.kind == GridKind::LatLong || g.kind == GridKind::HemiLatLong);
    for (uint32_t i = 0; i < g.size(); ++i) {
      GridTaps t = gi.taps(g.dirs[i]);
      ASSERT_NEAR(weight_of(t, i), 1.0, 1e-6) << spec << " light " << i;
      check_valid(t, g.size(), spec);
    }
  }
}

TEST(GridInterp, WeightsNonNegativeSumToOne) {
  std::mt19937_64 rng(14);
  for (const char* spec : kSpecs) {
    LightGrid g = make_grid(spec);
    GridInterpolator gi(g);
    for (int q = 0; q < 10000; ++q) check_valid(gi.taps(random_dir(rng)), g.size(), spec);
    // Axes and poles exactly.
    for (glm::dvec3 d : {glm::dvec3(0, 0, 1), glm::dvec3(0, 0, -1), glm::dvec3(1, 0, 0),
                         glm::dvec3(-1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, -1, 0)})
      check_valid(gi.taps(d), g.size(), spec);
  }
}

TEST(GridInterp, PointGridHullIsClosedTriangulation) {
  for (const char* spec : {"gauss:8", "gauss:3", "fibonacci:512", "fibonacci:37"}) {
    LightGrid g = make_grid(spec);
    GridInterpolator gi(g);
    EXPECT_EQ(gi.triangles().size(), 2 * g.size() - 4) << spec;
    for (const auto& t : gi.triangles()) {
      double det = glm::dot(g.dirs[t[0]], glm::cross(g.dirs[t[1]], g.dirs[t[2]]));
      EXPECT_GT(det, 0.0) << spec;  // outward, not degenerate
    }
  }
  EXPECT_TRUE(GridInterpolator(make_grid("latlong:4x8")).triangles().empty());
}

// Bilinear in (u, v): a function linear in (u, v) over the grid's lights is reproduced exactly
// wherever no wrap or clamp is involved (u in [0, n_φ − 1], v in [0, n_θ − 1]).
TEST(GridInterp, LatLongReproducesLinearInUV) {
  for (const char* spec : {"latlong:16x32", "latlong:5x7", "hemi-latlong:8x32"}) {
    LightGrid g = make_grid(spec);
    GridInterpolator gi(g);
    auto f = [](double u, double v) { return 0.3 + 1.7 * u - 0.9 * v; };
    std::vector<double> vals(g.size());
    for (int j = 0; j < g.n_theta; ++j)
      for (int i = 0; i < g.n_phi; ++i) vals[j * g.n_phi + i] = f(i, j);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> U(0, g.n_phi - 1), V(0, g.n_theta - 1);
    bool hemi = g.kind == GridKind::HemiLatLong;
    for (int q = 0; q < 2000; ++q) {
      double u = U(rng), v = V(rng);
      double phi = (u + 0.5) / g.n_phi * 2 * kPi, t = (v + 0.5) / g.n_theta;
      double theta = hemi ? std::acos((std::cos(t * kPi) + 1) / 2) : t * kPi;
      glm::dvec3 d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                   std::cos(theta));
      double uu, vv;
      gi.ring_coords(d, uu, vv);
      ASSERT_NEAR(uu, u, 1e-9);
      ASSERT_NEAR(vv, v, 1e-9);
      GridTaps tp = gi.taps(d);
      double got = 0;
      for (int k = 0; k < 4; ++k) got += tp.weight[k] * vals[tp.index[k]];
      ASSERT_NEAR(got, f(u, v), 2e-5 * (1 + std::abs(f(u, v)))) << spec;
    }
  }
}

// φ wraps between the last and the first light of a ring: halfway between them, ½ each.
TEST(GridInterp, LatLongWrapsInPhi) {
  LightGrid g = make_grid("latlong:4x8");
  GridInterpolator gi(g);
  double theta = (1 + 0.5) * kPi / 4;  // ring 1
  for (double phi : {0.0, 2 * kPi - 1e-12, 1e-12}) {
    glm::dvec3 d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
    GridTaps t = gi.taps(d);
    EXPECT_NEAR(weight_of(t, 1 * 8 + 7), 0.5, 1e-6);
    EXPECT_NEAR(weight_of(t, 1 * 8 + 0), 0.5, 1e-6);
  }
}

// Beyond the first/last ring centre, that ring's values: no pole point; at the pole the
// ring's lights interpolated in φ = atan2(0, 0) = 0 (lights n_φ−1 and 0).
TEST(GridInterp, PolesClampToRing) {
  LightGrid g = make_grid("latlong:4x8");
  GridInterpolator gi(g);
  std::mt19937_64 rng(5);
  for (int q = 0; q < 1000; ++q) {
    glm::dvec3 d = random_dir(rng);
    double theta = std::acos(d.z);
    GridTaps t = gi.taps(d);
    double w_ring0 = 0, w_ring3 = 0;
    for (uint32_t i = 0; i < 8; ++i) w_ring0 += weight_of(t, i), w_ring3 += weight_of(t, 24 + i);
    if (theta < kPi / 8) {
      EXPECT_NEAR(w_ring0, 1.0, 1e-6);
    }
    if (theta > kPi - kPi / 8) {
      EXPECT_NEAR(w_ring3, 1.0, 1e-6);
    }
  }
  GridTaps n = gi.taps({0, 0, 1}), s = gi.taps({0, 0, -1});
  EXPECT_NEAR(weight_of(n, 7) + weight_of(n, 0), 1.0, 1e-6);
  EXPECT_NEAR(weight_of(s, 31) + weight_of(s, 24), 1.0, 1e-6);
}

// hemi-latlong: below the horizon, the last ring (nearest the horizon) at the same φ.
TEST(GridInterp, HemisphereBelowHorizonClampsToLastRing) {
  LightGrid g = make_grid("hemi-latlong:8x32");
  GridInterpolator gi(g);
  std::mt19937_64 rng(6);
  for (int q = 0; q < 2000; ++q) {
    glm::dvec3 d = random_dir(rng);
    GridTaps t = gi.taps(d);
    check_valid(t, g.size(), "hemi");
    double last = 0;
    for (uint32_t i = 0; i < 32; ++i) last += weight_of(t, 7 * 32 + i);
    if (d.z <= g.dirs[7 * 32].z) {
      EXPECT_NEAR(last, 1.0, 1e-6) << d.z;
    }
    // Below the horizon: the same taps as the horizon direction at that φ.
    if (d.z < 0) {
      GridTaps h = gi.taps({d.x, d.y, 0.0});
      for (int k = 0; k < 4; ++k) {
        EXPECT_EQ(t.index[k], h.index[k]);
        EXPECT_NEAR(t.weight[k], h.weight[k], 1e-6);
      }
    }
  }
}

// Point grids: the planar barycentric of f(d) = a·d + b at the ray–plane intersection point
// p = d·(n·v0)/(n·d) equals f(p).
TEST(GridInterp, PointGridReproducesLinearAtIntersection) {
  std::mt19937_64 rng(7);
  const glm::dvec3 a(0.7, -1.3, 2.1);
  const double b = 0.4;
  for (const char* spec : {"gauss:8", "fibonacci:512", "fibonacci:37"}) {
    LightGrid g = make_grid(spec);
    GridInterpolator gi(g);
    for (int q = 0; q < 10000; ++q) {
      glm::dvec3 d = random_dir(rng);
      GridTaps t = gi.taps(d);
      EXPECT_EQ(t.weight[3], 0.0f);
      // The triangle: the (up to 3) lights with weight; if fewer (edge/vertex) any plane
      // through them works, so use the found slots' triangle from the table.
      double got = 0;
      for (int k = 0; k < 3; ++k) got += t.weight[k] * (glm::dot(a, g.dirs[t.index[k]]) + b);
      // Find the containing triangle independently (brute force).
      double best = -1;
      glm::dvec3 p{};
      for (const auto& tr : gi.triangles()) {
        const glm::dvec3 &A = g.dirs[tr[0]], &B = g.dirs[tr[1]], &C = g.dirs[tr[2]];
        double s0 = glm::dot(d, glm::cross(B, C)), s1 = glm::dot(A, glm::cross(d, C)),
               s2 = glm::dot(A, glm::cross(B, d));
        double m = std::min({s0, s1, s2});
        if (m > best) {
          best = m;
          glm::dvec3 n = glm::cross(B - A, C - A);
          p = d * (glm::dot(n, A) / glm::dot(n, d));
        }
      }
      ASSERT_GE(best, -1e-12);
      ASSERT_NEAR(got, glm::dot(a, p) + b, 1e-5) << spec;
    }
  }
}

TEST(GridInterp, DeterministicAndFast) {
  LightGrid g = make_grid("fibonacci:4096");
  GridInterpolator g1(g), g2(g);
  EXPECT_EQ(g1.triangles(), g2.triangles());
  std::mt19937_64 rng(8);
  std::vector<glm::dvec3> q(200000);
  for (auto& d : q) d = random_dir(rng);
  auto t0 = std::chrono::steady_clock::now();
  double acc = 0;
  for (const auto& d : q) {
    GridTaps a = g1.taps(d), b = g2.taps(d);
    for (int k = 0; k < 4; ++k) {
      ASSERT_EQ(a.index[k], b.index[k]);
      ASSERT_EQ(a.weight[k], b.weight[k]);
    }
    acc += a.weight[0];
  }
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GT(acc, 0);
  // 4·10^5 queries; generous for sanitizer builds on a shared 2-core machine.
  EXPECT_LT(s, 20.0);
  std::printf("fibonacci:4096: %.2f us per query\n", s / 4e5 * 1e6);
}

TEST(GridInterp, NonUnitAndZeroDirections) {
  GridInterpolator gi(make_grid("fibonacci:64"));
  GridTaps a = gi.taps({0.3, 0.4, 0.5}), b = gi.taps({3, 4, 5});
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(a.index[k], b.index[k]);
    EXPECT_NEAR(a.weight[k], b.weight[k], 1e-6);
  }
  check_valid(gi.taps({0, 0, 0}), 64, "zero");
}

}  // namespace
}  // namespace pano
