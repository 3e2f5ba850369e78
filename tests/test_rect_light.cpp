// The rectangular area light (lights.hpp "rect") against closed forms, its light-list entry, and
// bad input. The relighters' own checks with a rect light are in their tests (test_relight: SH;
// test_cpca_relight: cpca; test_vis: vis; test_pointlight: near-field; test_gl_*: GLSL).
//   - On the axis of a W×H rectangle at height h the factor L·W is the irradiance over the
//     emitted radiance: 4π times the corner form factor of a differential area under a parallel
//     W/2 × H/2 rectangle, F = (1/2π)[a/√(1+a²) atan(b/√(1+a²)) + b/√(1+b²) atan(a/√(1+b²))],
//     a = W/(2h), b = H/(2h) (Howell's catalogue, C-11), to 1e-12.
//   - Off axis, tilted and as a parallelogram it is L·∫ω dω over the rectangle, here a
//     400×400 midpoint quadrature of cos θ_e ω / r² dA (error ≲ 1e-5 relative).
//   - Far from the light it is a point light of intensity · area · cos θ_e / d² (to (size/d)²);
//     behind it and in its plane it is 0; on the surface it is finite.
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cmath>
#include <string>

#include "panorelight/core/error.hpp"
#include "panorelight/math/lights.hpp"

using namespace pano;

namespace {

constexpr double kPi = 3.14159265358979323846;

double corner_form_factor(double a, double b) {
  const double sa = std::sqrt(1 + a * a), sb = std::sqrt(1 + b * b);
  return (a / sa * std::atan(b / sa) + b / sb * std::atan(a / sb)) / (2 * kPi);
}

// L·∫ cos θ_e ω / r² dA over the parallelogram S + s·u + t·v, s, t ∈ [−½, ½], seen from P.
double quadrature(const glm::dvec3& S, const glm::dvec3& u, const glm::dvec3& v,
                  const glm::dvec3& P) {
  const int n = 400;
  const glm::dvec3 c = glm::cross(u, v);
  const double area = glm::length(c);
  const glm::dvec3 ne = c / area;
  glm::dvec3 w(0.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const glm::dvec3 x = S + ((i + 0.5) / n - 0.5) * u + ((j + 0.5) / n - 0.5) * v;
      const glm::dvec3 r = x - P;
      const double d = glm::length(r);
      const double ce = std::max(0.0, -glm::dot(ne, r / d));
      w += (ce / (d * d) * area / (double(n) * n)) * (r / d);
    }
  return glm::dot(w, glm::normalize(S - P));
}

Light rect(const glm::dvec3& S, const glm::dvec3& u, const glm::dvec3& v) {
  Light l;
  l.type = LightType::Point;
  l.rect = true;
  l.position = S;
  l.rect_u = u;
  l.rect_v = v;
  l.intensity = 3;
  return l;
}

}  // namespace

TEST(RectLight, OnItsAxisIsFourCornerFormFactors) {
  for (double h : {0.05, 0.3, 1.0, 7.0})
    for (double W : {0.2, 1.0})
      for (double H : {0.2, 2.5}) {
        const glm::dvec3 S(0.3, h, -0.1), u(W, 0, 0), v(0, 0, H);  // u × v = −y: faces down
        const glm::dvec3 P(0.3, 0, -0.1);
        const double want = 4 * kPi * corner_form_factor(W / (2 * h), H / (2 * h));
        EXPECT_NEAR(rect_factor(u, v, S - P, h), want, 1e-12 * std::max(1.0, want))
            << "h " << h << " W " << W << " H " << H;
        EXPECT_NEAR(rect(S, u, v).scale_toward(S - P, h), 3 * want, 3e-12 * std::max(1.0, want));
      }
}

TEST(RectLight, OffAxisTiltedAndSkewedIsTheQuadrature) {
  const glm::dvec3 S(0.2, 1.1, 0.4);
  const glm::dvec3 shapes[3][2] = {{{0.6, 0, 0}, {0, 0, 0.3}},           // a rectangle facing down
                                   {{0.5, 0.3, 0}, {0, -0.2, 0.4}},      // tilted
                                   {{0.5, 0, 0.1}, {0.25, 0.1, 0.45}}};  // a parallelogram
  for (const auto& sh : shapes) {
    const glm::dvec3 u = sh[0], v = sh[1];
    for (const glm::dvec3& P : {glm::dvec3(0, 0, 0), glm::dvec3(1.5, 0.2, -0.7),
                                glm::dvec3(0.3, 0.9, 0.5), glm::dvec3(-2, -1, 3)}) {
      const glm::dvec3 to = S - P;
      const double d = glm::length(to);
      const double got = rect_factor(u, v, to, d);
      if (glm::dot(glm::cross(u, v), to) >= 0) {
        EXPECT_EQ(got, 0.0) << "lit from behind";
        continue;
      }
      const double want = quadrature(S, u, v, P);
      EXPECT_NEAR(got, want, 2e-5 * want) << "P " << P.x << " " << P.y << " " << P.z;
    }
  }
}

TEST(RectLight, FarAwayIsAPointLightOfItsAreaAndCosine) {
  const glm::dvec3 u(0.4, 0, 0), v(0, 0.1, 0.3);
  const glm::dvec3 n = glm::normalize(glm::cross(u, v));
  const double area = glm::length(glm::cross(u, v)), size = 0.5;
  for (double d : {5.0, 20.0, 100.0}) {
    const glm::dvec3 dir = glm::normalize(glm::dvec3(0.3, -0.4, 1.0));
    ASSERT_GT(glm::dot(dir, n), 0.0);
    const glm::dvec3 to = -d * dir;  // P = S + d·dir, in front
    const double want = area * glm::dot(n, dir) / (d * d);
    EXPECT_NEAR(rect_factor(u, v, to, d), want, want * 2 * (size / d) * (size / d)) << d;
  }
}

TEST(RectLight, ZeroBehindAndInItsPlaneFiniteOnIt) {
  const glm::dvec3 u(1, 0, 0), v(0, 0, 1);                  // faces −y
  EXPECT_EQ(rect_factor(u, v, {0, -1, 0}, 1.0), 0.0);       // P above: behind
  EXPECT_EQ(rect_factor(u, v, {2, 0, 0}, 2.0), 0.0);        // in its plane
  const double on = rect_factor(u, v, {0, 1e-9, 0}, 1e-9);  // just under its centre
  EXPECT_TRUE(std::isfinite(on));
  EXPECT_NEAR(on, kPi, 1e-6);  // a half-space of radiance: E = π·L
  Light l = rect({0, 1, 0}, u, v);
  l.range = 1.5;
  EXPECT_EQ(l.scale_toward({0, 2, 0}, 2.0), 0.0);  // beyond the range window
  EXPECT_FALSE(l.plain_point());
}

TEST(RectLight, LightListRoundTripsAndBadEntriesAreRefused) {
  const std::string good =
      R"({"lights": [{"type": "rect", "position": [0, 2, 0], "u": [0.5, 0, 0],
                      "v": [0, 0, 0.25], "intensity": 4, "color": [1, 0.5, 0.5], "range": 6}]})";
  const std::vector<Light> ls = parse_lights(nlohmann::ordered_json::parse(good), "lights.json");
  ASSERT_EQ(ls.size(), 1u);
  EXPECT_TRUE(ls[0].rect);
  EXPECT_EQ(ls[0].type, LightType::Point);
  EXPECT_EQ(ls[0].rect_v, glm::dvec3(0, 0, 0.25));
  const std::vector<Light> again = parse_lights(lights_to_json(ls), "again.json");
  EXPECT_TRUE(same_light(ls[0], again[0]));
  Light other = ls[0];
  other.rect_u.x = 0.6;
  EXPECT_FALSE(same_light(ls[0], other));

  const struct {
    const char* json;
    const char* what;
  } bad[] = {
      {R"({"lights": [{"type": "rect", "position": [0, 2, 0], "u": [1, 0, 0]}]})", "missing 'v'"},
      {R"({"lights": [{"type": "rect", "position": [0, 2, 0], "u": [1, 0, 0], "v": [2, 0, 0]}]})",
       "span no area"},
      {R"({"lights": [{"type": "rect", "position": [0, 2, 0], "u": [1, 0, 0], "v": [0, 0, 1],
                       "falloff": "inverse"}]})",
       "has no 'falloff'"},
      {R"({"lights": [{"type": "rect", "position": [0, 2, 0], "u": [1, 0, "x"], "v": [0, 0, 1]}]})",
       "'u' must be an array of 3 numbers"},
  };
  for (const auto& c : bad) {
    try {
      parse_lights(nlohmann::ordered_json::parse(c.json), "bad.json");
      ADD_FAILURE() << "accepted " << c.json;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), Exit::BadInput);
      EXPECT_NE(std::string(e.what()).find(c.what), std::string::npos) << e.what();
    }
  }
}
