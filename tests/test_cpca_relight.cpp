// The CPCA relighter's vector kernels (cpca_relight.cpp) against the model's definition
// (cpca.hpp) evaluated in double with GridInterpolator's taps (grid_interp.hpp), and the
// 8-wide atan2 they use (simd_atan.hpp) against std::atan2.
//   atan2_8: ≤ 3e-7 rad from std::atan2 in double, over every octant, the axes and zeros.
//   relight: ≤ 2e-5 of the frame's peak per pixel for directional, point (inverse-square,
//   inverse, spot with a range), on a full and a hemisphere lat-long grid and a Fibonacci
//   grid, at a size that leaves padding lanes and with pixels that miss (A = 0) or sit on the
//   light.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <random>

#include "panorelight/fit/cpca.hpp"
#include "panorelight/math/cubemap.hpp"
#include "panorelight/math/grid_interp.hpp"
#include "panorelight/math/simd_atan.hpp"
#include "panorelight/pack/cpca_cube.hpp"
#include "panorelight/relight/model.hpp"
#include "panorelight/relight/relight.hpp"

namespace pano {
namespace {

TEST(SimdAtan, MatchesStdAtan2) {
  std::vector<float> ys, xs;
  const float special[] = {0.0f, -0.0f, 1.0f, -1.0f, 1e-30f, -1e-30f, 3e30f, -3e30f};
  for (float a : special)
    for (float b : special) ys.push_back(a), xs.push_back(b);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> ang(-3.2f, 3.2f), mag(-20.0f, 20.0f);
  for (int i = 0; i < 200000; ++i) {
    const float a = ang(rng), r = std::exp2(mag(rng));
    ys.push_back(r * std::sin(a)), xs.push_back(r * std::cos(a));
  }
  while (ys.size() % 8) ys.push_back(1.0f), xs.push_back(1.0f);
  double worst = 0;
  for (size_t i = 0; i < ys.size(); i += 8) {
    alignas(32) float out[8];
    _mm256_store_ps(out, atan2_8(_mm256_loadu_ps(&ys[i]), _mm256_loadu_ps(&xs[i])));
    for (size_t l = 0; l < 8; ++l) {
      const float y = ys[i + l], x = xs[i + l];
      double ref = std::atan2(double(y), double(x));
      if (y == 0.0f) ref = x < 0.0f ? std::numbers::pi : 0.0;  // sign of a zero y ignored
      ASSERT_TRUE(std::isfinite(out[l])) << y << " " << x;
      worst = std::max(worst, std::abs(double(out[l]) - ref));
    }
  }
  EXPECT_LE(worst, 3e-7);
}

CpcaModel random_model(const std::string& grid, int w, int h, int clusters, int terms) {
  CpcaModel m;
  m.width = w, m.height = h, m.clusters = clusters, m.terms = terms;
  m.grid = make_grid(grid);
  m.pano = {Mapping::Cylindrical, w, h};
  const size_t P = m.npixels();
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  m.cluster.resize(P);
  for (auto& c : m.cluster) c = uint32_t(rng() % uint32_t(clusters));
  m.colour.resize(P * 3);
  for (float& v : m.colour) v = u(rng);
  m.coeffs.resize(P * size_t(terms));
  for (float& v : m.coeffs) v = u(rng) - 0.4f;
  m.basis.resize(size_t(clusters) * m.grid.size() * size_t(terms + 1));
  for (float& v : m.basis) v = u(rng) - 0.3f;
  m.emissive.assign(P * 3, 0.0f);
  m.source = "fit";
  return m;
}

// The model's value at pixel p under a unit white directional light from `dir`.
double reference(const CpcaModel& m, const GridInterpolator& gi, size_t p, glm::dvec3 dir, int ch) {
  const GridTaps tp = gi.taps(dir);
  double s = 0;
  for (int k = 0; k < 4; ++k) {
    if (tp.weight[k] == 0.0f) continue;
    const float* f = m.function_row(m.cluster[p], tp.index[k]);
    double v = f[m.terms];
    for (int j = 0; j < m.terms; ++j) v += double(m.coeffs[p * size_t(m.terms) + size_t(j)]) * f[j];
    s += double(tp.weight[k]) * v;
  }
  return double(m.colour[p * 3 + size_t(ch)]) * s;
}

void check_grid(const std::string& spec) {
  SCOPED_TRACE(spec);
  const int W = 37, H = 11;  // 407 pixels: the last 8-pixel block is padded
  const CpcaModel m = random_model(spec, W, H, 5, 3);
  const GridInterpolator gi(m.grid);
  auto model = make_model(m);
  // Hit points around the origin; every 7th pixel a miss, pixel 5 on the point light.
  Image img(W, H, {"P.X", "P.Y", "P.Z", "A"});
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  const glm::dvec3 S(0.3, 0.4, -0.2);
  for (int i = 0; i < W * H; ++i) {
    float* q = img.px(i % W, i / W);
    q[0] = u(rng), q[1] = u(rng), q[2] = u(rng), q[3] = i % 7 == 3 ? 0.0f : 1.0f;
    if (i == 5) q[0] = float(S.x), q[1] = float(S.y), q[2] = float(S.z);
  }
  const PointMap pts = block_points(img, "test");

  std::vector<Light> lights(5);
  lights[0].direction = glm::normalize(glm::dvec3(0.2, 0.9, -0.3));
  lights[0].color = {1.0, 0.5, 0.25};
  lights[0].intensity = 3;
  for (int i = 1; i < 5; ++i) {
    lights[i].type = LightType::Point;
    lights[i].position = S;
    lights[i].color = {0.5, 1.0, 2.0};
    lights[i].intensity = 2;
  }
  lights[2].falloff = Falloff::Inverse;
  lights[3].spot = true;
  lights[3].range = 3.0;
  lights[3].cone.axis = glm::normalize(glm::dvec3(0.0, -1.0, 0.3));
  lights[3].cone.inner = 0.3, lights[3].cone.outer = 0.9;
  lights[4].rect = true;  // a 0.6 x 0.4 rect facing −y (lights.hpp)
  lights[4].rect_u = {0.6, 0.0, 0.0};
  lights[4].rect_v = {0.0, 0.0, 0.4};

  for (size_t li = 0; li < lights.size(); ++li) {
    SCOPED_TRACE(li);
    const Light& L = lights[li];
    RelightAccum acc(W, H);
    if (L.type == LightType::Directional)
      model->add_directional(L, acc);
    else
      model->add_point(pts, L, acc);
    const Image out = acc.to_image({}, false);
    std::vector<double> ref(size_t(W) * H * 3, 0.0);
    double peak = 0;
    for (size_t p = 0; p < size_t(W) * H; ++p) {
      const float* q = img.px(int(p % W), int(p / W));
      glm::dvec3 dir = L.direction;
      double scale = L.intensity;
      if (L.type == LightType::Point) {
        const glm::dvec3 d = S - glm::dvec3(q[0], q[1], q[2]);
        const double r = glm::length(d);
        if (q[3] < 0.5f || r < 1e-6) continue;
        dir = d / r;
        scale = L.scale_toward(d, r);
      }
      const double lc[3] = {L.color.x, L.color.y, L.color.z};
      for (int c = 0; c < 3; ++c) {
        ref[p * 3 + size_t(c)] = reference(m, gi, p, dir, c) * scale * lc[c];
        peak = std::max(peak, std::abs(ref[p * 3 + size_t(c)]));
      }
    }
    ASSERT_GT(peak, 0.1);
    double worst = 0;
    for (size_t p = 0; p < size_t(W) * H; ++p)
      for (int c = 0; c < 3; ++c)
        worst = std::max(
            worst, std::abs(double(out.px(int(p % W), int(p / W))[c]) - ref[p * 3 + size_t(c)]));
    EXPECT_LE(worst, 2e-5 * peak) << "peak " << peak;
    if (L.type == LightType::Point) {
      EXPECT_EQ(out.px(5, 0)[0], 0.0f);  // on the light: black
    }
  }
}

TEST(CpcaRelight, MatchesTheGridInterpolationOnAFullGrid) {
  check_grid("latlong:8x16");
}

TEST(CpcaRelight, MatchesTheGridInterpolationOnAHemisphereGrid) {
  check_grid("hemi-latlong:4x16");
}

// The cube-maps' contract (cpca_cube.hpp): a pixel's directional relight at a texel's direction
// is a'(p)·(Σ w_j B_j + B_t) with B read from its cluster's cube-map texel, on a lat-long and a
// Fibonacci grid (float maps: ≤ 1e-5 relative; the files hold them as half).
TEST(CpcaCube, TexelsRelightAsTheModel) {
  for (const char* spec : {"latlong:8x16", "fibonacci:64"}) {
    SCOPED_TRACE(spec);
    const CpcaModel m = random_model(spec, 16, 4, 3, 2);
    auto model = make_model(m);
    const int s = 6;
    for (uint32_t c = 0; c < 3; ++c) {
      const Image cube = make_cpca_cube(m, c, s);
      ASSERT_EQ(cube.width, s);
      ASSERT_EQ(cube.height, 6 * s);
      ASSERT_EQ(cube.nch(), 3);
      size_t p = 0;
      while (m.cluster[p] != c) ++p;
      for (int y = 0; y < 6 * s; y += 5)
        for (int x = 0; x < s; x += 2) {
          Light L;
          L.direction = glm::normalize(exr_cube_pixel_direction(s, x, y));
          RelightAccum acc(16, 4);
          model->add_directional(L, acc);
          const float got = acc.to_image({}, false).px(int(p % 16), int(p / 16))[1];
          const float* B = cube.px(x, y);
          const double want = double(m.colour[p * 3 + 1]) *
                              (m.coeffs[p * 2] * B[0] + m.coeffs[p * 2 + 1] * double(B[1]) + B[2]);
          EXPECT_NEAR(got, want, 1e-5 * std::max(1.0, std::abs(want))) << x << "," << y;
        }
    }
  }
}

// Point lights on a Fibonacci grid take GridInterpolator's taps per pixel (no vector path).
TEST(CpcaRelight, MatchesTheGridInterpolationOnAFibonacciGrid) {
  check_grid("fibonacci:64");
}

}  // namespace
}  // namespace pano
