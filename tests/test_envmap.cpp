// Environment layouts (envmap.hpp): equirect, OpenEXR latlong and OpenEXR cube. Solid angles
// tile the sphere; a band-limited environment written in each layout (directions computed
// here from the layouts' own definitions) projects back onto its coefficients; the layout is
// taken from the file's envmap attribute.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <functional>
#include <numbers>

#include "panorelight/core/error.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/cubemap.hpp"
#include "panorelight/math/envmap.hpp"
#include "panorelight/math/panorama.hpp"
#include "panorelight/math/sh.hpp"
#include "testutil.hpp"

using namespace pano;

namespace {

constexpr double kPi = std::numbers::pi;

double solid_angle_sum(EnvLayout l, int w, int h) {
  double s = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) s += env_pixel(l, x, y, w, h).solid_angle;
  return s;
}

// Directions from the layouts' definitions, not from env_pixel: equirect from panorama.hpp;
// OpenEXR latlong from ImfEnvmap.h's text (pixel (0, 0): latitude +π/2, longitude +π; pixel
// (W−1, H−1): −π/2, −π; latitude 0, longitude 0 = +Z; longitude π/2 = +X); the cube from
// exr_cube_pixel_direction (tested against ImfEnvmap's formulas in test_cubemap.cpp).
glm::dvec3 layout_direction(EnvLayout l, int x, int y, int w, int h) {
  switch (l) {
    case EnvLayout::Equirect:
      return PanoramaSpec{Mapping::Equirect, w, h}.pixel_direction(x, y);
    case EnvLayout::ExrLatLong: {
      double lat = kPi / 2 - kPi * y / (h - 1), lon = kPi - 2 * kPi * x / (w - 1);
      return {std::sin(lon) * std::cos(lat), std::sin(lat), std::cos(lon) * std::cos(lat)};
    }
    case EnvLayout::ExrCube:
      return glm::normalize(exr_cube_pixel_direction(w, x, y));
  }
  return {};
}

// E(ω) = Σ_i a_i Y_i(ω) (band ≤ 2, positive everywhere), one channel replicated as R, 2G, 3B.
const double kA[9] = {5.0, 0.3, -0.5, 0.2, 0.1, -0.2, 0.15, 0.05, -0.1};

Image band_limited_env(EnvLayout l, int w, int h) {
  Image env(w, h, {"R", "G", "B"});
  double Y[9];
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      sh_eval(layout_direction(l, x, y, w, h), 9, Y);
      double v = 0;
      for (int i = 0; i < 9; ++i) v += kA[i] * Y[i];
      for (int c = 0; c < 3; ++c) env.px(x, y)[c] = float(v * (c + 1));
    }
  return env;
}

}  // namespace

TEST(EnvLayout, SolidAnglesTileTheSphere) {
  for (int s : {1, 2, 3, 16, 64})
    EXPECT_NEAR(solid_angle_sum(EnvLayout::ExrCube, s, 6 * s), 4 * kPi, 1e-12) << "cube " << s;
  for (auto [w, h] : {std::pair{2, 2}, {9, 5}, {128, 64}})
    EXPECT_NEAR(solid_angle_sum(EnvLayout::ExrLatLong, w, h), 4 * kPi, 1e-12) << w << "x" << h;
  EXPECT_NEAR(solid_angle_sum(EnvLayout::Equirect, 64, 32), 4 * kPi, 1e-12);
  // s = 1: six texels at the face centres, a sixth of the sphere each.
  EXPECT_NEAR(env_pixel(EnvLayout::ExrCube, 0, 3, 1, 6).solid_angle, 4 * kPi / 6, 1e-12);
  // A cube corner texel holds a quarter cell; the same corner in three faces makes 3/4.
  EXPECT_GT(env_pixel(EnvLayout::ExrCube, 1, 1, 4, 24).solid_angle,
            4 * env_pixel(EnvLayout::ExrCube, 0, 0, 4, 24).solid_angle);
}

TEST(EnvLayout, PixelDirectionsAreTheLayoutsOwn) {
  for (EnvLayout l : {EnvLayout::Equirect, EnvLayout::ExrLatLong, EnvLayout::ExrCube}) {
    const int w = l == EnvLayout::ExrCube ? 5 : 12, h = l == EnvLayout::ExrCube ? 30 : 6;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        glm::dvec3 a = env_pixel(l, x, y, w, h).dir, b = layout_direction(l, x, y, w, h);
        // OpenEXR's LatLongMap::direction works in float.
        EXPECT_NEAR(glm::length(a - b), 0.0, 1e-6) << env_layout_name(l) << " " << x << "," << y;
      }
  }
}

// The quadratures' errors on a band-2 environment (relative to E_0 = 5): measured worst
// 2.0e-4 (exr-latlong 128x64), 3.4e-5 (exr-cube 32), 1.9e-4 (equirect 128x64); tolerance 1e-3.
TEST(EnvLayout, BandLimitedEnvironmentProjectsToItsCoefficients) {
  for (auto [l, w, h] : {std::tuple{EnvLayout::Equirect, 128, 64},
                         {EnvLayout::ExrLatLong, 128, 64},
                         {EnvLayout::ExrCube, 32, 192}}) {
    EnvCoeffs e = project_env(band_limited_env(l, w, h), 16, "env.exr", l);
    EXPECT_EQ(e.layout, l);
    double worst = 0;
    for (int i = 0; i < 16; ++i)
      for (int c = 0; c < 3; ++c) {
        double want = (i < 9 ? kA[i] : 0.0) * (c + 1);
        worst = std::max(worst, std::fabs(e.e[size_t(i) * 3 + c] - want) / (5.0 * (c + 1)));
      }
    std::printf("%s %dx%d: worst error / E_0 %.3g\n", env_layout_name(l), w, h, worst);
    EXPECT_LT(worst, 1e-3) << env_layout_name(l);
  }
  // Read with the wrong layout, the OpenEXR latlong image is the environment turned 180°
  // about +Y: the x and z (l = 1) coefficients change sign.
  EnvCoeffs wrong = project_env(band_limited_env(EnvLayout::ExrLatLong, 128, 64), 16, "env.exr",
                                EnvLayout::Equirect);
  EXPECT_NEAR(wrong.e[2 * 3], -kA[2], 0.02);
  EXPECT_NEAR(wrong.e[3 * 3], -kA[3], 0.02);
  EXPECT_NEAR(wrong.e[1 * 3], kA[1], 0.02);  // y is kept
}

TEST(EnvLayout, LoadEnvTakesTheLayoutFromTheEnvmapAttribute) {
  const std::string dir = test::temp_dir("envmap_layout");
  auto write = [&](const std::string& name, EnvLayout l, int w, int h, const char* format) {
    WriteOptions wo{PixelType::Float, "zip", {}};
    if (format) wo.attributes.push_back({"textureformat", format});
    write_image(dir + "/" + name, band_limited_env(l, w, h), wo);
    return dir + "/" + name;
  };
  std::string cube = write("cube.exr", EnvLayout::ExrCube, 16, 96, "CubeFace Environment");
  std::string latlong = write("latlong.exr", EnvLayout::ExrLatLong, 64, 32, "LatLong Environment");
  std::string plain = write("plain.exr", EnvLayout::Equirect, 64, 32, nullptr);
  EXPECT_EQ(read_exr_envmap(cube), "cube");
  EXPECT_EQ(read_exr_envmap(latlong), "latlong");
  EXPECT_EQ(read_exr_envmap(plain), "");
  for (auto [path, l] : {std::pair{cube, EnvLayout::ExrCube},
                         {latlong, EnvLayout::ExrLatLong},
                         {plain, EnvLayout::Equirect}}) {
    EnvCoeffs e = load_env(path, 9);
    EXPECT_EQ(e.layout, l) << path;
    EXPECT_NEAR(e.e[2 * 3], kA[2], 5e-3) << path;  // each read in its own layout
    EXPECT_NEAR(e.e[3 * 3], kA[3], 5e-3) << path;
  }
  // A cube attribute on an image that is not s x 6s is refused, naming the file.
  std::string bad = write("bad_cube.exr", EnvLayout::Equirect, 64, 32, "CubeFace Environment");
  try {
    load_env(bad, 9);
    ADD_FAILURE() << "loaded";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
    EXPECT_EQ(e.file(), bad);
    EXPECT_NE(std::string(e.what()).find("envmap cube: size 64x32 is not s x 6s"),
              std::string::npos)
        << e.what();
  }
}
