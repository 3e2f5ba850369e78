// CPU relighting against closed forms (relight.hpp, envmap.hpp): a Lambertian sphere's SH maps
// relit by directional, point and environment lights; the fast SH evaluator against sh_eval;
// thread-count independence; the 8-bit path.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <numbers>
#include <random>

#include "panorelight/core/error.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/math/envmap.hpp"
#include "panorelight/relight/relight.hpp"
#include "test_relight_sphere.hpp"

using namespace pano;
using pano::test::Sphere;

namespace {

Image relight_one(const ShMaps& maps, const Light& l, const PointMap* pts = nullptr) {
  BlockedShMaps b = block_shmaps(maps);
  RelightAccum acc(maps.width, maps.height);
  if (l.type == LightType::Directional) {
    std::vector<float> w = directional_weights(l, maps.k);
    relight_weights(b, w.data(), acc);
  } else {
    relight_point(b, *pts, l, acc);
  }
  return acc.to_image(maps.emissive, false);
}

Light directional(glm::dvec3 d, glm::dvec3 col = {1, 1, 1}, double intensity = 1) {
  Light l;
  l.direction = glm::normalize(d);
  l.color = col;
  l.intensity = intensity;
  return l;
}

// Off-grid directions, including exactly at and very near the SH poles ±Z.
const std::vector<glm::dvec3> kDirs = {{0.3, -0.5, 0.8},       {1e-4, 2e-4, 1.0}, {0, 0, -1},
                                       {0.01, 0, -0.99995},    {0, 0, 1},         {-0.7, 0.2, 0.1},
                                       {0.577, 0.577, -0.577}, {0, 1, 0}};

}  // namespace

TEST(FastSh, MatchesShEval) {
  // Tolerance 1e-5 absolute (|Y_i| ≤ 1.2 for L ≤ 7; float evaluation rounds to ~1e-7).
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  std::vector<glm::dvec3> dirs = kDirs;
  dirs.push_back({1, 0, 0});
  dirs.push_back({-1, 0, 0});
  dirs.push_back({0, -1, 0});
  for (int i = 0; i < 400; ++i) dirs.push_back({g(rng), g(rng), g(rng)});
  double worst = 0;
  for (size_t j = 0; j + 8 <= dirs.size(); j += 8) {
    float x[8], y[8], z[8], out8[kMaxCoeffs * 8];
    for (int t = 0; t < 8; ++t) {
      glm::dvec3 d = glm::normalize(dirs[j + t]);
      x[t] = float(d.x), y[t] = float(d.y), z[t] = float(d.z);
    }
    for (int k : {1, 4, 9, 16, 25, 36, 49, 64, 10}) {
      sh_eval_fast8(x, y, z, k, out8);
      for (int t = 0; t < 8; ++t) {
        double ref[kMaxCoeffs];
        float one[kMaxCoeffs];
        // Reference at the same float direction the fast path saw.
        sh_eval(glm::dvec3(x[t], y[t], z[t]), k, ref);
        sh_eval_fast(glm::vec3(x[t], y[t], z[t]), k, one);
        for (int i = 0; i < k; ++i) {
          worst = std::max(worst, std::fabs(out8[i * 8 + t] - ref[i]));
          ASSERT_NEAR(out8[i * 8 + t], ref[i], 1e-5) << "k " << k << " i " << i;
          ASSERT_NEAR(one[i], ref[i], 1e-5) << "k " << k << " i " << i;
        }
      }
    }
  }
  RecordProperty("worst_abs_error", std::to_string(worst));
}

TEST(Relight, DirectionalSphereMatchesTruncatedClosedForm) {
  // |I − I_k| ≤ 1e-5·albedo_c: float maps and weights (rounding ~1e-7 per term, ≤ 64 terms).
  Sphere s;
  for (int k : {9, 16, 25, 64}) {
    ShMaps maps = test::sphere_maps(s, k);
    for (const glm::dvec3& d : kDirs) {
      Light l = directional(d, {1.0, 0.5, 2.0}, 1.5);
      Image img = relight_one(maps, l);
      for (size_t p = 0; p < img.npixels(); ++p) {
        double t = glm::dot(s.normal(p), l.direction);
        for (int c = 0; c < 3; ++c) {
          double want = s.albedo[c] * test::lambert_kernel(k, t) * l.color[c] * l.intensity;
          double tol = 1e-5 * s.albedo[c] * l.color[c] * l.intensity;
          ASSERT_NEAR(img.data[p * 3 + c], want, tol) << "k " << k << " pixel " << p;
        }
      }
    }
  }
}

TEST(Relight, FacingPixelIsNearAlbedo) {
  // Sanity of the unit convention: a surface facing a unit white light gives ≈ albedo; for
  // k = 25 the truncated kernel at N·L = 1 is Σ_{l≤4} Λ_l (2l+1)/(4π) = 0.96875 exactly
  // (1/4 + 1/2 + 5/16 + 0 − 3/32 = 31/32), so the pixel is 0.96875·albedo (to 1e-5).
  Sphere s;
  ShMaps maps = test::sphere_maps(s, 25);
  size_t p = size_t(16) * s.spec.width + 32;  // row 16, column 32: looks down ≈ −Z
  Light l = directional(s.normal(p));
  Image img = relight_one(maps, l);
  EXPECT_NEAR(test::lambert_kernel(25, 1.0), 31.0 / 32.0, 1e-12);
  EXPECT_NEAR(img.data[p * 3], 31.0 / 32.0 * s.albedo[0], 1e-5);
}

TEST(Relight, PointLightSphereMatchesClosedForm) {
  // L(p) = S − P(p) from the intersection map; tolerance 1e-5·albedo·falloff (float L and the
  // fast SH evaluator); miss pixels exactly 0 (+ emissive, here 0.25 in G).
  Sphere s;
  Image pts = test::sphere_points(s);
  PointMap pm = block_points(pts, "points.exr");
  for (int k : {9, 25}) {
    ShMaps maps = test::sphere_maps(s, k);
    for (size_t p = 0; p < maps.emissive.size() / 3; ++p) maps.emissive[p * 3 + 1] = 0.25f;
    // shape 0: plain; 1: KHR_lights_punctual spot cone aimed at the sphere's centre, cutting
    // through it; 2: range window shorter than the farthest pixel; 3: a 0.8 x 0.5 rect facing
    // the sphere's centre (lights.hpp; its falloff is its own: once).
    for (int shape = 0; shape < 4; ++shape)
      for (Falloff f : {Falloff::InverseSquare, Falloff::Inverse, Falloff::None}) {
        if (shape == 3 && f != Falloff::InverseSquare) continue;
        for (glm::dvec3 S : {glm::dvec3(0.5, 1.0, 4.0), glm::dvec3(0.5, -0.25, -3.0)}) {
          Light l;
          l.type = LightType::Point;
          l.position = S;
          l.falloff = f;
          l.intensity = 10;
          l.color = {1, 0.5, 0.25};
          if (shape == 1) {
            l.spot = true;
            l.cone.axis = glm::normalize(-S);
            l.cone.inner = 0.05;
            l.cone.outer = 0.15;
          }
          if (shape == 2) l.range = glm::length(S) + 0.3;
          if (shape == 3) {  // u × v along −S: it faces the sphere
            l.rect = true;
            const glm::dvec3 n = glm::normalize(-S);
            const glm::dvec3 a = glm::normalize(glm::cross(n, glm::dvec3(1, 0, 0)));
            l.rect_u = 0.8 * a;
            l.rect_v = 0.5 * glm::cross(n, a);
            EXPECT_GT(glm::dot(glm::cross(l.rect_u, l.rect_v), n), 0.0);
          }
          Image img = relight_one(maps, l, &pm);
          for (size_t p = 0; p < img.npixels(); ++p) {
            const float* P = &pts.data[p * 4];
            glm::dvec3 L = S - glm::dvec3(P[0], P[1], P[2]);
            double dist = glm::length(L);
            for (int c = 0; c < 3; ++c) {
              double em = c == 1 ? 0.25 : 0.0;
              if (Sphere::miss(p)) {
                ASSERT_EQ(img.data[p * 3 + c], float(em)) << "miss pixel " << p;
                continue;
              }
              double t = glm::dot(s.normal(p), L / dist);
              double scale = l.scale_toward(L, dist) * l.color[c];
              double want = s.albedo[c] * test::lambert_kernel(k, t) * scale + em;
              // The cone's slope (angle_scale ≈ 100 here) magnifies float rounding of L.
              double cone_tol = l.spot ? 1e-6 * l.cone.angle_scale() * l.scale_at(dist) : 0.0;
              ASSERT_NEAR(img.data[p * 3 + c], want,
                          1e-5 * s.albedo[c] * scale + cone_tol * s.albedo[c] * l.color[c] + 1e-7)
                  << "k " << k << " pixel " << p << " falloff " << falloff_name(f);
            }
          }
        }
      }
  }
}

TEST(Relight, PointLightOnTheSurfaceGivesZeroNotNaN) {
  // |L| ≤ 1e-6 is defined as unlit (0) rather than dividing by zero.
  Sphere s;
  ShMaps maps = test::sphere_maps(s, 9);
  Image pts = test::sphere_points(s);
  PointMap pm = block_points(pts, "points.exr");
  Light l;
  l.type = LightType::Point;
  l.position = glm::dvec3(pts.data[0], pts.data[1], pts.data[2]);
  Image img = relight_one(maps, l, &pm);
  for (float v : img.data) ASSERT_TRUE(std::isfinite(v));
  EXPECT_EQ(img.data[0], 0.0f);
}

namespace {

Image env_image(int w, int h, const std::function<double(glm::dvec3)>& E) {
  Image env(w, h, {"R", "G", "B"});
  PanoramaSpec spec{Mapping::Equirect, w, h};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double v = E(spec.pixel_direction(x, y));
      for (int c = 0; c < 3; ++c) env.px(x, y)[c] = float(v * (c + 1) / 3.0);
    }
  return env;
}

Image relight_env(const ShMaps& maps, const EnvCoeffs& e) {
  BlockedShMaps b = block_shmaps(maps);
  RelightAccum acc(maps.width, maps.height);
  std::vector<float> w = env_weights(e);
  relight_weights(b, w.data(), acc);
  return acc.to_image(maps.emissive, false);
}

}  // namespace

TEST(Env, SolidAnglesSumToFourPi) {
  double s = 0;
  for (int y = 0; y < 32; ++y) s += 64 * equirect_pixel_solid_angle(y, 64, 32);
  EXPECT_NEAR(s, 4 * std::numbers::pi, 1e-12);  // exact per-row formula; double rounding
}

TEST(Env, WhiteFurnaceGivesAlbedo) {
  // Constant E = 1 (scaled 1/3, 2/3, 1 per channel): I = albedo·E. Exact in the continuum;
  // the 256x128 pixel quadrature of the l > 0 coefficients (which should be 0) leaves
  // small nonzero E_i; tolerance 1e-4 relative (measured worst 3.2e-5).
  Sphere s;
  Image env = env_image(256, 128, [](glm::dvec3) { return 1.0; });
  double worst = 0;
  for (int k : {9, 25}) {
    ShMaps maps = test::sphere_maps(s, k);
    EnvCoeffs e = project_env(env, k, "env.exr");
    EXPECT_NEAR(e.e[0 * 3 + 2], std::sqrt(4 * std::numbers::pi), 1e-9);  // ∫ Y_0 = √(4π)
    Image img = relight_env(maps, e);
    for (size_t p = 0; p < img.npixels(); ++p)
      for (int c = 0; c < 3; ++c) {
        double want = s.albedo[c] * (c + 1) / 3.0;
        worst = std::max(worst, std::fabs(img.data[p * 3 + c] - want) / want);
        ASSERT_NEAR(img.data[p * 3 + c], want, 1e-4 * want) << "k " << k << " pixel " << p;
      }
  }
  std::printf("white furnace: worst relative error %.3g\n", worst);
}

TEST(Env, ClampedCosineLobeMatchesClosedForm) {
  // E(ω) = max(0, ω·z): E_lm = Λ_l Y_lm(+z) (Funk–Hecke), so
  // I = (albedo/π) Σ_{l≤L} Λ_l² (2l+1)/(4π) P_l(N_z). The kink of max(0, ·) on a great circle
  // limits the 512x256 pixel quadrature; tolerance 2e-5·albedo (measured worst 3.7e-6).
  Sphere s;
  Image env = env_image(512, 256, [](glm::dvec3 w) { return std::max(0.0, w.z); });
  double worst = 0;
  for (int k : {9, 16, 25}) {
    ShMaps maps = test::sphere_maps(s, k);
    EnvCoeffs e = project_env(env, k, "env.exr");
    Image img = relight_env(maps, e);
    int L = sh_band_for_count(k);
    for (size_t p = 0; p < img.npixels(); ++p) {
      double nz = s.normal(p).z, ker = 0;
      for (int l = 0; l <= L; ++l)
        ker += clamped_cosine_band(l) * clamped_cosine_band(l) * (2 * l + 1) /
               (4 * std::numbers::pi) * legendre(l, nz);
      for (int c = 0; c < 3; ++c) {
        double want = s.albedo[c] * (c + 1) / 3.0 * ker / std::numbers::pi;
        worst = std::max(worst, std::fabs(img.data[p * 3 + c] - want) / s.albedo[c]);
        ASSERT_NEAR(img.data[p * 3 + c], want, 2e-5 * s.albedo[c]) << "k " << k << " p " << p;
      }
    }
  }
  std::printf("cosine lobe: worst error / albedo %.3g\n", worst);
}

TEST(Env, RefusesNegativeOrNonFiniteRadiance) {
  Image env = env_image(8, 4, [](glm::dvec3) { return 1.0; });
  env.data[5] = -1;
  EXPECT_THROW(project_env(env, 9, "env.exr"), Error);
  env.data[5] = NAN;
  EXPECT_THROW(project_env(env, 9, "env.exr"), Error);
}

TEST(Relight, OddSizesAndSummedLightsMatchNaive) {
  // 13x7 (91 pixels: a partial last 8-pixel block) against a naive double loop; two lights
  // accumulated; tolerance 1e-5 absolute (values ≤ 1, float sums of 16 terms).
  ShMaps m;
  m.width = 13, m.height = 7, m.k = 16;
  m.pano = {Mapping::Equirect, 13, 7};
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  m.coeffs.resize(size_t(91) * 16 * 3);
  for (float& v : m.coeffs) v = u(rng);
  m.emissive.assign(91 * 3, 0.125f);
  Light a = directional({0.2, 0.9, -0.3}, {1, 0.5, 0.2}), b = directional({-1, 0, 0.1});
  BlockedShMaps bl = block_shmaps(m);
  RelightAccum acc(13, 7);
  for (const Light& l : {a, b}) {
    std::vector<float> w = directional_weights(l, 16);
    relight_weights(bl, w.data(), acc);
  }
  Image img = acc.to_image(m.emissive, false);
  Image clamped = acc.to_image(m.emissive, true);
  for (size_t p = 0; p < 91; ++p)
    for (int c = 0; c < 3; ++c) {
      double want = 0.125;
      for (const Light& l : {a, b}) {
        double y[16];
        sh_eval(l.direction, 16, y);
        for (int i = 0; i < 16; ++i) want += m.coeffs[(p * 16 + i) * 3 + c] * y[i] * l.color[c];
      }
      ASSERT_NEAR(img.data[p * 3 + c], want, 1e-5);
      ASSERT_EQ(clamped.data[p * 3 + c], std::max(0.0f, img.data[p * 3 + c]));
    }
}

TEST(Relight, SameBytesAtOneAndTwoThreads) {
  Sphere s;
  s.spec = {Mapping::Equirect, 256, 128};  // 4096 blocks: many tasks
  ShMaps maps = test::sphere_maps(s, 16);
  Image pts = test::sphere_points(s);
  PointMap pm = block_points(pts, "points.exr");
  Light d = directional({0.3, 0.4, 0.5});
  Light pl;
  pl.type = LightType::Point;
  pl.position = {0.1, 0.2, 3.0};
  std::vector<std::vector<float>> runs;
  for (int t : {1, 2, 1}) {
    set_threads(t);
    Image a = relight_one(maps, d), b = relight_one(maps, pl, &pm);
    a.data.insert(a.data.end(), b.data.begin(), b.data.end());
    runs.push_back(a.data);
  }
  set_threads(0);
  ASSERT_EQ(runs[0].size(), runs[1].size());
  EXPECT_EQ(std::memcmp(runs[0].data(), runs[1].data(), runs[0].size() * 4), 0);
  EXPECT_EQ(std::memcmp(runs[0].data(), runs[2].data(), runs[0].size() * 4), 0);
}

TEST(Relight, U8MapsWithinQuantisationBound) {
  // Per map the 8-bit error is ≤ scale/(2·255); the relit error ≤ Σ_ic |w_ic|·scale_ic/510
  // (+1e-5 for float rounding).
  Sphere s;
  ShMaps maps = test::sphere_maps(s, 16);
  BlockedShMapsU8 q = quantise_u8(maps);
  Light l = directional({0.3, -0.2, 0.7}, {1, 0.7, 0.4});
  std::vector<float> w = directional_weights(l, 16);
  double bound[3] = {1e-5, 1e-5, 1e-5};
  for (int j = 0; j < 48; ++j) bound[j % 3] += std::fabs(w[j]) * q.scale[j] / 510.0;
  RelightAccum acc(maps.width, maps.height);
  relight_weights(q, w.data(), acc);
  Image img8 = acc.to_image({}, false);
  Image ref = relight_one(maps, l);
  double worst = 0;
  for (size_t p = 0; p < ref.npixels(); ++p)
    for (int c = 0; c < 3; ++c) {
      double e = std::fabs(img8.data[p * 3 + c] - ref.data[p * 3 + c]);
      worst = std::max(worst, e / bound[c]);
      ASSERT_LE(e, bound[c]) << "pixel " << p;
    }
  EXPECT_EQ(q.bytes(), size_t(maps.width) * maps.height * 48);  // 64x32: no padding
}

TEST(Relight, PointMapRejectsMissingChannels) {
  Image img(4, 2, {"P.X", "P.Y", "P.Z"});
  EXPECT_THROW(block_points(img, "p.exr"), Error);
}
