// Perspective views out of a panorama (view.hpp).
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>

#include "panorelight/core/error.hpp"
#include "panorelight/math/view.hpp"

using namespace pano;

namespace {
// A panorama whose pixels hold their own view direction (a smooth function to sample).
Image direction_pano(const PanoramaSpec& spec) {
  Image img(spec.width, spec.height, {"X", "Y", "Z"});
  for (int y = 0; y < spec.height; ++y)
    for (int x = 0; x < spec.width; ++x) {
      glm::dvec3 d = spec.pixel_direction(x, y);
      for (int c = 0; c < 3; ++c) img.px(x, y)[c] = float(d[c]);
    }
  return img;
}

glm::dvec3 ray(const ViewSpec& v, int x, int y) {
  const double deg = std::numbers::pi / 180, yaw = v.yaw_deg * deg, pitch = v.pitch_deg * deg;
  glm::dvec3 f(std::sin(yaw) * std::cos(pitch), std::sin(pitch), -std::cos(yaw) * std::cos(pitch));
  glm::dvec3 r(std::cos(yaw), 0, std::sin(yaw)), u = glm::cross(r, f);
  double t = std::tan(v.fov_deg * deg / 2);
  return glm::normalize(f + t * (2.0 * (x + 0.5) / v.width - 1) * r +
                        t * double(v.height) / v.width * (1 - 2.0 * (y + 0.5) / v.height) * u);
}
}  // namespace

TEST(View, SamplesThePanoramaAlongEachRay) {
  // Bilinear lookup of a smooth function on a 512x256 equirect: error O(h²) with h = π/256;
  // tolerance 2e-3 (measured ≈ 1e-4 away from the poles; pitch keeps rays below 70°).
  PanoramaSpec spec{Mapping::Equirect, 512, 256};
  Image pano = direction_pano(spec);
  for (ViewSpec v : {ViewSpec{0, 0, 90, 33, 25}, ViewSpec{30, -10, 60, 40, 30},
                     ViewSpec{-170, 20, 100, 21, 21}, ViewSpec{180, 0, 45, 16, 9}}) {
    Image img = render_view(pano, spec, v);
    ASSERT_EQ(img.width, v.width);
    ASSERT_EQ(img.height, v.height);
    for (int y = 0; y < v.height; ++y)
      for (int x = 0; x < v.width; ++x) {
        glm::dvec3 d = ray(v, x, y);
        for (int c = 0; c < 3; ++c)
          ASSERT_NEAR(img.px(x, y)[c], d[c], 2e-3) << view_to_string(v) << " " << x << "," << y;
      }
  }
}

TEST(View, CentreOfTheDefaultViewLooksDownMinusZ) {
  PanoramaSpec spec{Mapping::Equirect, 256, 128};
  Image img = render_view(direction_pano(spec), spec, {0, 0, 90, 31, 31});
  EXPECT_NEAR(img.px(15, 15)[2], -1.0, 1e-3);  // bilinear between centres at the equator
  EXPECT_NEAR(img.px(15, 15)[0], 0.0, 1e-3);
}

TEST(View, OutsideACylindricalPanoramaIsBlack) {
  // The seed's 1024x256 cylinder spans elevation ±38.1°: looking straight up sees nothing.
  PanoramaSpec spec{Mapping::Cylindrical, 128, 32};
  Image pano(128, 32, {"R", "G", "B"});
  for (float& v : pano.data) v = 1.0f;
  Image img = render_view(pano, spec, {0, 90, 30, 8, 8});
  for (float v : img.data) EXPECT_EQ(v, 0.0f);
  img = render_view(pano, spec, {0, 0, 30, 8, 8});
  for (float v : img.data) EXPECT_FLOAT_EQ(v, 1.0f);  // within range: bilinear of ones
}

TEST(View, ParseRefusesBadSpecs) {
  ViewSpec v = parse_view("30,-10,90,640x480");
  EXPECT_EQ(v.yaw_deg, 30);
  EXPECT_EQ(v.pitch_deg, -10);
  EXPECT_EQ(v.width, 640);
  EXPECT_EQ(v.height, 480);
  for (const char* bad : {"", "1,2,3", "a,0,90,8x8", "0,0,180,8x8", "0,0,0,8x8", "0,91,90,8x8",
                          "0,0,90,8", "0,0,90,8x8,1", "0,0,nan,8x8"})
    EXPECT_THROW(parse_view(bad), Error) << bad;
}
