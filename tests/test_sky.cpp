// Sky light as held-out truth (sky.hpp, env_light.hpp, bake_env.hpp):
//   - the Preetham model against its closed forms: at the zenith the sky is Y_z (F/F(0, θs) = 1),
//     the zenith chromaticity at θs = 0 is the constant column of the appendix's matrices,
//     symmetry about the sun's vertical plane, the brightest direction at the sun, positivity
//     over the fitted range, the sun's transmittance;
//   - the furnace: a white Lambertian floor under a constant environment E has the value E
//     (the cosine-weighted estimate is exact: every sample is E), with and without bounces;
//   - an equirect environment file round-trips texel by texel; the sky's equirect image holds
//     its energy (sun disc included);
//   - the noise of the bake's estimate (two seeds) under the sky, and the same bytes at any
//     thread count;
//   - bad light lists exit 2 through pano-bake.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "bake_testscenes.hpp"
#include "panorelight/bake/bake.hpp"
#include "panorelight/bake/bake_env.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/env_light.hpp"
#include "panorelight/math/envmap.hpp"
#include "panorelight/math/sh.hpp"
#include "panorelight/math/sky.hpp"
#include "testutil.hpp"

using namespace pano;
using namespace pano::test;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = std::numbers::pi;

glm::dvec3 from_angles(double zenith, double azimuth) {
  return {std::sin(zenith) * std::cos(azimuth), std::cos(zenith),
          std::sin(zenith) * std::sin(azimuth)};
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

// A white Lambertian floor (y = 0, 400 m square, front face up), optionally with a unit box on
// it and a wall, seen from 1.5 m above the origin.
Scene floor_scene(bool clutter) {
  Scene s;
  const uint32_t white = add_material(s, lambert(glm::vec3(1.0f)));
  add_quad(s, {-200, 0, 200}, {400, 0, 0}, {0, 0, -400}, white);
  if (clutter) {
    const uint32_t grey = add_material(s, lambert(glm::vec3(0.5f, 0.6f, 0.7f)));
    // A box 1 x 1 x 1 at (1.5, 0, -1) (outward faces) and a wall 4 m high at z = -4.
    const glm::vec3 o(1.0f, 0.0f, -1.5f);
    add_quad(s, o + glm::vec3(0, 1, 0), {0, 0, 1}, {1, 0, 0}, grey);  // top (+Y)
    add_quad(s, o + glm::vec3(0, 0, 1), {1, 0, 0}, {0, 1, 0}, grey);  // +Z
    add_quad(s, o, {0, 1, 0}, {1, 0, 0}, grey);                       // −Z
    add_quad(s, o + glm::vec3(1, 0, 0), {0, 1, 0}, {0, 0, 1}, grey);  // +X
    add_quad(s, o, {0, 0, 1}, {0, 1, 0}, grey);                       // −X
    add_quad(s, {-6, 0, -4}, {12, 0, 0}, {0, 4, 0}, grey);            // wall facing +Z
  }
  finish(s, clutter ? "sky-clutter" : "sky-floor");
  return s;
}

PanoramaSpec small_pano(int w = 128) {
  PanoramaSpec p;
  p.mapping = Mapping::Equirect;
  p.width = w;
  p.height = w / 2;
  return p;
}

EnvLight sky_light(glm::dvec3 sun, double t, int samples = 256, uint64_t seed = 1) {
  EnvLight e;
  e.kind = EnvKind::Sky;
  e.sun = glm::normalize(sun);
  e.turbidity = t;
  e.samples = samples;
  e.seed = seed;
  return e;
}

}  // namespace

// ---- the model -------------------------------------------------------------------------------

TEST(Preetham, ZenithIsTheZenithLuminance) {
  for (double T : {1.7, 2.0, 3.0, 6.0, 10.0})
    for (double ts : {0.0, 0.3, 0.8, 1.2, 1.5}) {
      PreethamSky sky(from_angles(ts, 0.4), T);
      const glm::dvec3 z = sky.yxy({0, 1, 0});
      // Y_z (kcd/m²) from the appendix's formula, computed here independently.
      const double chi = (4.0 / 9.0 - T / 120.0) * (kPi - 2.0 * ts);
      const double yz = 1000.0 * ((4.0453 * T - 4.9710) * std::tan(chi) - 0.2155 * T + 2.4192);
      EXPECT_NEAR(z.x, yz, 1e-9 * yz) << T << " " << ts;
      EXPECT_NEAR(z.y, sky.zenith_chromaticity().x, 1e-12);
      EXPECT_NEAR(z.z, sky.zenith_chromaticity().y, 1e-12);
    }
  // At θs = 0 only the matrices' constant column remains: x_z = 0.00394T + 0.25886,
  // y_z = 0.00516T + 0.26688; and χ = (4/9 − T/120)π.
  PreethamSky s(glm::dvec3(0, 1, 0), 2.0);
  EXPECT_NEAR(s.zenith_chromaticity().x, 0.26674, 1e-12);
  EXPECT_NEAR(s.zenith_chromaticity().y, 0.27720, 1e-12);
  // T = 3, θs = 30°: χ = 0.419444·2.094395 = 0.878482, tan χ = 1.205933,
  // Y_z = (7.1649·1.205933 − 0.6465 + 2.4192) kcd/m² = 10.41309 kcd/m².
  PreethamSky s30(from_angles(kPi / 6, 0), 3.0);
  EXPECT_NEAR(s30.zenith_luminance(), 10413.09, 0.01);
}

TEST(Preetham, SymmetricAboutTheSunsVerticalPlane) {
  // Sun in the x-y plane: the sky at (x, y, z) equals the sky at (x, y, −z).
  PreethamSky sky(from_angles(1.0, 0.0), 4.0);
  for (double th : {0.1, 0.7, 1.3, 1.55})
    for (double ph : {0.2, 1.0, 2.0, 3.0}) {
      const glm::dvec3 a = from_angles(th, ph), b(a.x, a.y, -a.z);
      const glm::dvec3 ra = sky.radiance(a), rb = sky.radiance(b);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(ra[c], rb[c], 1e-12 * std::max(1.0, ra[c]));
    }
}

TEST(Preetham, PositiveAboveTheHorizonBlackBelow) {
  for (double T : {1.7, 3.0, 6.0, 10.0})
    for (double ts : {0.0, 0.5, 1.0, 1.4, kPi / 2}) {
      PreethamSky sky(from_angles(ts, 1.0), T);
      for (int i = 0; i < 40; ++i)
        for (int j = 0; j < 80; ++j) {
          const glm::dvec3 w = from_angles((i + 0.5) / 40 * kPi / 2, (j + 0.5) / 80 * 2 * kPi);
          const glm::dvec3 v = sky.yxy(w), r = sky.radiance(w);
          ASSERT_GT(v.x, 0) << T << " " << ts;
          ASSERT_GT(v.y, 0);
          ASSERT_GT(v.z, 0);
          ASSERT_TRUE(r.x >= 0 && r.y >= 0 && r.z >= 0 && r.x + r.y + r.z > 0);
          ASSERT_TRUE(std::isfinite(r.x + r.y + r.z));
          const glm::dvec3 below = sky.radiance(glm::dvec3(w.x, -w.y, w.z));
          ASSERT_EQ(below, glm::dvec3(0.0));
        }
    }
}

// From T = 3 up the brightest sky is at the sun (the circumsolar term C·e^{Dγ}). At low
// turbidity the model brightens the horizon strongly (at T = 2 the gradation factor
// 1 + A_Y e^{B_Y} is 0.17 at the zenith against 1 at the horizon), so the horizon under a high
// sun is brighter than the sun's surroundings; the maximum then still lies in the sun's
// vertical plane.
TEST(Preetham, BrightestAtTheSun) {
  for (double T : {2.0, 3.0, 4.5, 6.0, 10.0})
    for (double ts : {0.3, 0.9, 1.3}) {
      const glm::dvec3 sun = from_angles(ts, 0.7);
      PreethamSky sky(sun, T);
      double best = -1;
      glm::dvec3 arg(0);
      for (int i = 0; i < 180; ++i)
        for (int j = 0; j < 720; ++j) {
          const glm::dvec3 w = from_angles((i + 0.5) / 180 * kPi / 2, (j + 0.5) / 720 * 2 * kPi);
          const double y = sky.yxy(w).x;
          if (y > best) best = y, arg = w;
        }
      if (T >= 3) {
        EXPECT_LT(std::acos(std::min(1.0, glm::dot(arg, sun))), 0.02) << T << " " << ts;
      } else {
        const double az = std::atan2(arg.z, arg.x), saz = std::atan2(sun.z, sun.x);
        EXPECT_LT(std::fabs(std::remainder(az - saz, 2 * kPi)), 0.02) << T << " " << ts;
      }
      // And the sky opposite the sun is darker than the zenith is bright.
      EXPECT_GT(best, sky.zenith_luminance());
    }
}

TEST(Preetham, SunTransmittanceAndUnits) {
  PreethamSky high(from_angles(0.2, 0), 3.0), low(from_angles(1.45, 0), 3.0);
  const glm::dvec3 th = high.sun_transmittance(), tl = low.sun_transmittance();
  for (int c = 0; c < 3; ++c) {
    EXPECT_GT(th[c], tl[c]);
    EXPECT_LE(th[c], 1.0);
    EXPECT_GT(tl[c], 0.0);
  }
  EXPECT_GT(th.x, th.z);                // blue is scattered most
  EXPECT_GT(tl.x / tl.z, th.x / th.z);  // the low sun is redder
  // Air mass at the zenith: 1/(1 + 0.15·93.885^−1.253) = 0.999494.
  EXPECT_NEAR(PreethamSky({0, 1, 0}, 3.0).air_mass(), 0.999494, 1e-6);
  const Light sun = high.sun_light();
  EXPECT_EQ(sun.type, LightType::Directional);
  EXPECT_NEAR(sun.intensity, 128000.0 / (683.0 * kPi), 1e-9);
  EXPECT_NEAR(glm::length(sun.direction - high.sun()), 0.0, 1e-12);
  EXPECT_NEAR(PreethamSky::sun_solid_angle(), 6.80e-5, 0.01e-5);
}

TEST(Preetham, RefusesBadParameters) {
  EXPECT_THROW(PreethamSky({0, 1, 0}, 1.6), Error);
  EXPECT_THROW(PreethamSky({0, 1, 0}, 10.5), Error);
  EXPECT_THROW(PreethamSky({0, -0.1, 1}, 3.0), Error);
  EXPECT_THROW(PreethamSky({0, 0, 0}, 3.0), Error);
  EXPECT_NO_THROW(PreethamSky({1, 0, 0}, 3.0));  // at the horizon: allowed
  try {
    PreethamSky({0, 1, 0}, 11, 1, "x.json");
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
    EXPECT_EQ(e.file(), "x.json");
  }
}

// ---- images ---------------------------------------------------------------------------------

TEST(SkyImage, HoldsTheSkyAndTheSunsEnergy) {
  PreethamSky sky(from_angles(0.8, 2.0), 3.0);
  const Image with = sky_equirect(sky, 256, true), without = sky_equirect(sky, 256, false);
  ASSERT_EQ(with.width, 256);
  ASSERT_EQ(with.height, 128);
  // Σ E ΔΩ differs by the sun's π·I·τ exactly (to float rounding).
  glm::dvec3 diff(0.0);
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 256; ++x)
      for (int c = 0; c < 3; ++c)
        diff[c] += (double(with.px(x, y)[c]) - without.px(x, y)[c]) *
                   equirect_pixel_solid_angle(y, 256, 128);
  const Light sun = sky.sun_light();
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(diff[c], kPi * sun.intensity * sun.color[c], 1e-4 * diff[c]);
  // Its SH projection: E_0 = Y0·(∫ sky + π I τ); the sky's integral by a finer quadrature.
  const EnvCoeffs e = project_env(with, 1, "sky");
  glm::dvec3 fine(0.0);
  const int n = 1024;
  for (int i = 0; i < n / 2; ++i)
    for (int j = 0; j < n; ++j) {
      const double th = (i + 0.5) / (n / 2) * kPi / 2, dA = (kPi / 2 / (n / 2)) * (2 * kPi / n);
      fine += sky.radiance(from_angles(th, (j + 0.5) / n * 2 * kPi)) * std::sin(th) * dA;
    }
  for (int c = 0; c < 3; ++c) {
    const double want = 0.282094791774 * (fine[c] + kPi * sun.intensity * sun.color[c]);
    EXPECT_NEAR(e.e[c], want, 2e-3 * want) << c;
  }
}

TEST(EnvFile, EquirectRoundTripsTexelByTexel) {
  const std::string dir = temp_dir("sky-roundtrip");
  Image img(32, 16, {"R", "G", "B"});
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 32; ++x) {
      float* p = img.px(x, y);
      p[0] = float(x), p[1] = float(y), p[2] = float(x * 100 + y);
    }
  write_image(dir + "/env.exr", img, WriteOptions{PixelType::Float});
  write_text(dir + "/lights.json",
             R"({"lights": [{"type": "environment", "file": "env.exr", "intensity": 2}]})");
  const LightList ll = read_light_list(dir + "/lights.json");
  ASSERT_EQ(ll.envs.size(), 1u);
  ASSERT_TRUE(ll.lights.empty());
  EXPECT_EQ(ll.envs[0].layout, EnvLayout::Equirect);
  const EnvRadiance E(ll.envs[0]);
  const PanoramaSpec spec{Mapping::Equirect, 32, 16};
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 32; ++x) {
      // The pixel's centre and a point near its corner both find the pixel.
      for (double du : {0.5, 0.05, 0.95}) {
        const glm::vec3 v = E(glm::vec3(glm::normalize(spec.direction(x + du, y + du))));
        ASSERT_EQ(v, glm::vec3(2.0f * x, 2.0f * y, 2.0f * (x * 100 + y))) << x << " " << y;
      }
    }
  // And the bake's record of it.
  const nlohmann::ordered_json j = env_light_to_json(ll.envs[0]);
  EXPECT_EQ(j["type"], "environment");
  EXPECT_EQ(j["layout"], "equirect");
  EXPECT_EQ(j["intensity"], 2.0);
}

TEST(EnvFile, MixedListsKeepIndicesInMessages) {
  const std::string dir = temp_dir("sky-mixed");
  write_text(dir + "/a.json", R"({"lights": [{"type": "sky", "sun": [0, 1, 1]},
      {"type": "directional", "direction": [0, 0, 0]}]})");
  try {
    read_light_list(dir + "/a.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
    EXPECT_EQ(std::string(e.what()), "light 1: zero-length 'direction'");
  }
  write_text(dir + "/b.json", R"({"lights": [{"type": "sky", "sun": [0, 1, 1], "turbidity": 5},
      {"type": "point", "position": [0, 2, 0]}]})");
  const LightList ll = read_light_list(dir + "/b.json");
  ASSERT_EQ(ll.lights.size(), 1u);
  ASSERT_EQ(ll.envs.size(), 1u);
  EXPECT_NEAR(ll.envs[0].sun.y, std::sqrt(0.5), 1e-12);
  EXPECT_EQ(ll.envs[0].turbidity, 5.0);
}

// ---- the bake ---------------------------------------------------------------------------------

TEST(EnvBake, FurnaceFloorHasTheEnvironmentsValue) {
  const std::string dir = temp_dir("sky-furnace");
  Image c(16, 8, {"R", "G", "B"});
  for (size_t i = 0; i < c.npixels(); ++i)
    c.data[3 * i] = 0.7f, c.data[3 * i + 1] = 0.5f, c.data[3 * i + 2] = 0.25f;
  write_image(dir + "/const.exr", c, WriteOptions{PixelType::Float});
  write_text(dir + "/l.json",
             R"({"lights": [{"type": "environment", "file": "const.exr", "samples": 64}]})");
  const LightList ll = read_light_list(dir + "/l.json");
  const Scene scene = floor_scene(false);
  for (int bounces : {0, 1}) {
    Baker baker(scene, small_pano(), glm::dvec3(0, 1.5, 0));
    GiOptions gi;
    gi.bounces = bounces;
    gi.cache_points = 4096;
    baker.enable_indirect(scene, gi);
    const PrimaryData& d = baker.primary();
    std::vector<float> rgb(3 * d.count);
    const EnvRenderStats st = render_env(baker, ll.envs[0], rgb.data());
    EXPECT_EQ(st.samples, 64);
    size_t lit = 0;
    for (size_t i = 0; i < d.count; ++i) {
      if (!d.hit[i]) continue;
      ++lit;
      ASSERT_NEAR(rgb[3 * i], 0.7f, 1e-5f) << i << " bounces " << bounces;
      ASSERT_NEAR(rgb[3 * i + 1], 0.5f, 1e-5f);
      ASSERT_NEAR(rgb[3 * i + 2], 0.25f, 1e-5f);
    }
    EXPECT_GT(lit, d.count / 3);
  }
}

TEST(EnvBake, SkyFileAndProceduralSkyAgree) {
  // The bake under the analytic sky and under its own equirect image (sun splatted into a
  // pixel is noisy under cosine sampling, so compare the sky alone: sun left out of both).
  const std::string dir = temp_dir("sky-agree");
  PreethamSky sky(from_angles(0.9, 1.0), 3.0);
  write_image(dir + "/sky.exr", sky_equirect(sky, 512, false), WriteOptions{PixelType::Float});
  write_text(dir + "/l.json", R"({"lights": [{"type": "environment", "file": "sky.exr"}]})");
  const LightList ll = read_light_list(dir + "/l.json");
  const Scene scene = floor_scene(false);
  Baker baker(scene, small_pano(), glm::dvec3(0, 1.5, 0));
  const PrimaryData& d = baker.primary();
  std::vector<float> a(3 * d.count), b(3 * d.count);
  render_env(baker, ll.envs[0], a.data());
  EnvLight s = sky_light(sky.sun(), 3.0);
  s.intensity = 1.0;
  // Sky without its sun: sun intensity 0 via a zero-intensity copy is not expressible, so
  // subtract the sun's closed form: white floor, unoccluded: I·τ·cos θs.
  render_env(baker, s, b.data());
  const Light sun = sky.sun_light();
  const double sun_val = sun.intensity * sun.direction.y;
  double se = 0, s2 = 0;
  for (size_t i = 0; i < d.count; ++i) {
    if (!d.hit[i]) continue;
    for (int c = 0; c < 3; ++c) {
      const double want = b[3 * i + c] - sun_val * sun.color[c];
      se += (a[3 * i + c] - want) * (a[3 * i + c] - want);
      s2 += want * want;
    }
  }
  EXPECT_LT(std::sqrt(se / s2), 0.01);
}

TEST(EnvBake, NoiseBelowOnePercentAndThreadIndependent) {
  const Scene scene = floor_scene(true);
  for (int bounces : {0, 1}) {
    Baker baker(scene, small_pano(256), glm::dvec3(0, 1.5, 0));
    GiOptions gi;
    gi.bounces = bounces;
    gi.cache_points = 16384;
    baker.enable_indirect(scene, gi);
    const PrimaryData& d = baker.primary();
    std::vector<float> a(3 * d.count), b(3 * d.count), a1(3 * d.count);
    const glm::dvec3 sun = from_angles(0.9, 2.2);
    const EnvRenderStats st = render_env(baker, sky_light(sun, 3.0, 256, 1), a.data());
    render_env(baker, sky_light(sun, 3.0, 256, 2), b.data());
    double se = 0, s2 = 0;
    size_t n = 0;
    for (size_t i = 0; i < d.count; ++i) {
      if (!d.hit[i]) continue;
      ++n;
      for (int c = 0; c < 3; ++c) {
        se += 0.5 * double(a[3 * i + c] - b[3 * i + c]) * (a[3 * i + c] - b[3 * i + c]);
        s2 += double(a[3 * i + c]) * a[3 * i + c];
      }
    }
    const double noise = std::sqrt(se / s2);
    std::printf("bounces %d: %d samples/pixel, noise %.4f%% of the image RMS, %.2f s, %llu rays\n",
                bounces, st.samples, 100 * noise, st.seconds, (unsigned long long)st.rays);
    EXPECT_LT(noise, 0.01) << "bounces " << bounces;
    // The same bytes on one thread.
    const int threads = thread_count();
    set_threads(1);
    render_env(baker, sky_light(sun, 3.0, 256, 1), a1.data());
    set_threads(threads);
    EXPECT_EQ(std::memcmp(a.data(), a1.data(), a.size() * sizeof(float)), 0);
  }
}

// The sky alone (its equirect image without the sun disc, as an environment file): all of the
// image is Monte-Carlo, none of it the noiseless sun.
TEST(EnvBake, SkyAloneNoise) {
  const std::string dir = temp_dir("sky-alone");
  PreethamSky sky(from_angles(0.9, 2.2), 3.0);
  write_image(dir + "/sky.exr", sky_equirect(sky, 512, false), WriteOptions{PixelType::Float});
  const Scene scene = floor_scene(true);
  Baker baker(scene, small_pano(256), glm::dvec3(0, 1.5, 0));
  const PrimaryData& d = baker.primary();
  for (int samples : {64, 256}) {
    std::vector<float> a(3 * d.count), b(3 * d.count);
    for (int seed : {1, 2}) {
      write_text(dir + "/l.json", fmt::format(R"({{"lights": [{{"type": "environment", "file":
          "sky.exr", "samples": {}, "seed": {}}}]}})",
                                              samples, seed));
      const LightList ll = read_light_list(dir + "/l.json");
      render_env(baker, ll.envs[0], seed == 1 ? a.data() : b.data());
    }
    double se = 0, s2 = 0;
    for (size_t i = 0; i < d.count; ++i)
      for (int c = 0; c < 3 && d.hit[i]; ++c) {
        se += 0.5 * double(a[3 * i + c] - b[3 * i + c]) * (a[3 * i + c] - b[3 * i + c]);
        s2 += double(a[3 * i + c]) * a[3 * i + c];
      }
    const double noise = std::sqrt(se / s2);
    std::printf("sky alone, %d samples/pixel: noise %.4f%% of the image RMS\n", samples,
                100 * noise);
    if (samples >= 256) {
      EXPECT_LT(noise, 0.01);
    }
  }
}

// ---- pano-bake -----------------------------------------------------------------------------

TEST(EnvBakeCli, WritesTruthSkyAndHeldoutJson) {
  const std::string dir = temp_dir("sky-cli");
  write_text(dir + "/l.json", R"({"lights": [
      {"type": "directional", "direction": [0, 1, 0]},
      {"type": "sky", "sun": [0.5, 0.6, 0.3], "turbidity": 2.5, "samples": 16}]})");
  auto r =
      run_tool("pano-bake", {data_path("good/triangle.gltf"), "-o", dir + "/bake", "--size", "32x8",
                             "--grid", "latlong:2x4", "--lights", dir + "/l.json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::ordered_json hj = read_json_file(dir + "/bake/heldout/heldout.json");
  ASSERT_EQ(hj["lights"].size(), 1u);
  ASSERT_EQ(hj["environments"].size(), 1u);
  const auto& e = hj["environments"][0];
  EXPECT_EQ(e["file"], "heldout/env-0000.exr");
  EXPECT_EQ(e["env"], "heldout/env-0000.sky.exr");
  EXPECT_EQ(e["light"]["type"], "sky");
  EXPECT_EQ(e["samples"], 16);
  EXPECT_TRUE(fs::exists(dir + "/bake/heldout/env-0000.exr"));
  const Image sky = read_image(dir + "/bake/heldout/env-0000.sky.exr");
  EXPECT_EQ(sky.width, kHeldoutSkyWidth);
  EXPECT_EQ(sky.height, kHeldoutSkyWidth / 2);
  // pano-relight --env takes the sky image as it is.
  EXPECT_NO_THROW(load_env(dir + "/bake/heldout/env-0000.sky.exr", 9));
}

// bake (a sky only, with a bounce) → rebin → SH fit → pano-relight --compare: the environment
// truth is relit from its own sky image and compared (compare.json "environments"). A unit or
// scale slip (π, the sun's pixel) would show as a relative RMSE near or above 1; on this
// open, gently lit floor SH k = 9 holds the sky's light to well under 0.2.
TEST(EnvBakeCli, RelightCompareMeasuresEnvironmentTruths) {
  const std::string dir = temp_dir("sky-compare");
  write_text(dir + "/l.json", R"({"lights": [
      {"type": "sky", "sun": [0.4, 0.8, 0.3], "turbidity": 3, "samples": 64}]})");
  auto r = run_tool("pano-bake", {data_path("good/fold.gltf"), "-o", dir + "/bake", "--size",
                                  "64x32", "--mapping", "equirect", "--grid", "latlong:6x12",
                                  "--lights", dir + "/l.json", "--bounces", "1", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(run_tool("pano-rebin", {dir + "/bake", "-o", dir + "/tiles", "-q"}).exit_code, 0);
  ASSERT_EQ(run_tool("pano-shfit", {dir + "/tiles", "-o", dir + "/fit", "-k", "9", "-q"}).exit_code,
            0);
  r = run_tool("pano-relight",
               {dir + "/fit", "-o", dir + "/relit", "--compare", dir + "/bake/heldout", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::ordered_json c = read_json_file(dir + "/relit/compare.json");
  EXPECT_TRUE(c["lights"].empty());
  ASSERT_EQ(c["environments"].size(), 1u);
  const double rel = c["environments"][0]["rel_rmse"].get<double>();
  std::printf("sky relit from its image, k = 9: relative RMSE %.4f\n", rel);
  EXPECT_LT(rel, 0.2);
  EXPECT_TRUE(fs::exists(dir + "/relit/env-0000.exr"));
  EXPECT_TRUE(fs::exists(dir + "/relit/error/env-0000.exr"));
  // pano-report measures the same: report.json's evaluation of fit/ lists the environment.
  r = run_tool("pano-report", {dir, "-o", dir + "/report", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::ordered_json rep = read_json_file(dir + "/report/report.json");
  bool found = false;
  for (const auto& sc : rep["scenes"])
    for (const auto& ev : sc["evaluations"])
      if (ev["dir"] == "fit") {
        ASSERT_EQ(ev["environments"].size(), 1u);
        EXPECT_NEAR(ev["environments"][0]["rel_rmse"].get<double>(), rel, 1e-9);
        EXPECT_NEAR(ev["rel_rmse_environment_mean"].get<double>(), rel, 1e-9);
        found = true;
      }
  EXPECT_TRUE(found) << rep.dump(1).substr(0, 2000);
}

TEST(EnvBakeCli, BadEnvironmentListsExit2) {
  const std::string dir = temp_dir("sky-bad");
  struct Case {
    const char* name;
    const char* json;
    const char* says;
  } cases[] = {
      {"turbidity", R"({"lights": [{"type": "sky", "sun": [0, 1, 0], "turbidity": 12}]})",
       "turbidity 12 outside [1.7, 10]"},
      {"below", R"({"lights": [{"type": "sky", "sun": [0, -1, 1]}]})", "below the horizon"},
      {"nosun", R"({"lights": [{"type": "sky", "turbidity": 3}]})", "needs 'sun'"},
      {"missing", R"({"lights": [{"type": "environment", "file": "nope.exr"}]})",
       "environment file 'nope.exr' not found"},
      {"nofile", R"({"lights": [{"type": "environment"}]})", "needs 'file'"},
      {"samples", R"({"lights": [{"type": "sky", "sun": [0, 1, 0], "samples": 3}]})",
       "'samples' must be an integer in 16..65536"},
      {"key", R"({"lights": [{"type": "sky", "sun": [0, 1, 0], "turbidty": 3}]})",
       "unknown key 'turbidty'"},
      {"type", R"({"lights": [{"type": "area"}]})",
       "(directional, point, spot, rect, sun-path, environment or sky)"},
      {"sun-latitude",
       R"({"lights": [{"type": "sun-path", "latitude": 91, "longitude": 0, "date": "2026-06-21",
                        "hours": [6, 18, 1]}]})",
       "sun-path 'latitude' 91 out of range [-90, 90]"},
      {"sun-date",
       R"({"lights": [{"type": "sun-path", "latitude": 35, "longitude": 0, "date": "2026-13-01",
                        "hours": [6, 18, 1]}]})",
       "sun-path 'date' must be a YYYY-MM-DD date"},
      {"sun-hours",
       R"({"lights": [{"type": "sun-path", "latitude": 35, "longitude": 0, "date": "2026-06-21",
                        "hours": []}]})",
       "sun-path 'hours' must be [start, end, step]"},
      {"sun-sky",
       R"({"lights": [{"type": "sun-path", "latitude": 35, "longitude": 0, "date": "2026-06-21",
                        "hours": [10, 14, 1], "sky": {"turbidity": 12}}]})",
       "turbidity 12 outside [1.7, 10]"},
  };
  for (const Case& c : cases) {
    const std::string lj = dir + "/" + c.name + ".json";
    write_text(lj, c.json);
    auto r =
        run_tool("pano-bake", {data_path("good/triangle.gltf"), "-o", dir + "/bake-" + c.name,
                               "--size", "8x4", "--grid", "latlong:2x4", "--lights", lj, "-q"});
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
    EXPECT_EQ(r.err.rfind("pano-bake: error: " + lj + ": light 0: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.name << ": " << r.err;
  }
}
