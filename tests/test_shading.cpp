// glTF 2.0 Appendix B BRDF with KHR_materials_specular (shading.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>

#include "panorelight/bake/shading.hpp"

using namespace pano;

namespace {

const double kPi = 3.14159265358979323846;

// Independent double-precision transcription of the specification's pseudo-code.
glm::dvec3 reference(const BrdfParams& p, glm::dvec3 n, glm::dvec3 v, glm::dvec3 l) {
  double nl = glm::dot(n, l), nv = glm::dot(n, v);
  if (nl <= 0) return glm::dvec3(0);
  glm::dvec3 h = glm::normalize(l + v);
  double nh = glm::dot(n, h), vh = std::abs(glm::dot(v, h));
  double a2 = p.alpha2;
  double dd = nh * nh * (a2 - 1) + 1;
  double D = nh > 0 ? a2 / (kPi * dd * dd) : 0;
  double Vis = 1.0 / ((std::abs(nl) + std::sqrt(a2 + (1 - a2) * nl * nl)) *
                      (std::abs(nv) + std::sqrt(a2 + (1 - a2) * nv * nv)));
  double sp = Vis * D;
  glm::dvec3 f0(p.f0), base(p.base_color);
  glm::dvec3 fr = f0 + (1.0 - f0) * std::pow(1 - vh, 5.0);
  double frmax = std::max(fr.x, std::max(fr.y, fr.z));
  glm::dvec3 diel = (1 - double(p.specular) * frmax) * base / kPi + double(p.specular) * fr * sp;
  glm::dvec3 metal = sp * (base + (1.0 - base) * std::pow(1 - vh, 5.0));
  glm::dvec3 f = diel * (1 - double(p.metallic)) + metal * double(p.metallic);
  return kPi * f * nl;
}

glm::vec3 dir(double th, double ph) {
  return glm::vec3(float(std::sin(th) * std::cos(ph)), float(std::sin(th) * std::sin(ph)),
                   float(std::cos(th)));
}

}  // namespace

TEST(Shading, LambertIsAlbedoTimesCosine) {
  SurfacePoint s;
  s.base_color = {0.8f, 0.5f, 0.25f};
  s.specular = 0;
  s.metallic = 0;
  BrdfParams p = brdf_params(s);
  glm::vec3 n(0, 0, 1), v = dir(0.3, 1.0);
  for (double th : {0.0, 0.4, 1.0, 1.5}) {
    glm::vec3 l = dir(th, 2.0);
    glm::vec3 c = brdf_cos(p, n, v, l);
    // Exact up to float rounding of cos θ (1e-6 absolute).
    EXPECT_NEAR(c.x, 0.8 * std::cos(th), 1e-6);
    EXPECT_NEAR(c.z, 0.25 * std::cos(th), 1e-6);
  }
  EXPECT_EQ(brdf_cos(p, n, v, dir(1.7, 0.0)), glm::vec3(0.0f));  // back-lit: 0
}

TEST(Shading, MetalAtNormalIncidenceIsClosedForm) {
  // L = V = N: D = 1/(π α²), V = 1/4, F = baseColor -> π f cos = baseColor/(4 α²).
  SurfacePoint s;
  s.base_color = {0.9f, 0.6f, 0.3f};
  s.metallic = 1;
  s.roughness = 0.5f;
  BrdfParams p = brdf_params(s);
  glm::vec3 n(0, 0, 1);
  glm::vec3 c = brdf_cos(p, n, n, n);
  double a = 0.25;
  // float evaluation: relative 1e-5.
  EXPECT_NEAR(c.x, 0.9 / (4 * a * a), 1e-5 * 0.9 / (4 * a * a));
  EXPECT_NEAR(c.z, 0.3 / (4 * a * a), 1e-5 * 0.3 / (4 * a * a));
}

TEST(Shading, SpecularExtensionF0AndWeight) {
  SurfacePoint s;
  s.ior = 1.5f;
  s.specular_color = {2.0f, 1.0f, 0.5f};
  s.specular = 0.7f;
  BrdfParams p = brdf_params(s);
  // f0 = min(0.04 · specularColor, 1) (the factor weights the mix, not f0).
  EXPECT_NEAR(p.f0.x, 0.08f, 1e-7);
  EXPECT_NEAR(p.f0.y, 0.04f, 1e-7);
  EXPECT_NEAR(p.f0.z, 0.02f, 1e-7);
  EXPECT_FLOAT_EQ(p.specular, 0.7f);
  s.specular_color = glm::vec3(100.0f);
  EXPECT_FLOAT_EQ(brdf_params(s).f0.x, 1.0f);  // clamped to 1
  s.ior = std::numeric_limits<float>::infinity();
  s.specular_color = glm::vec3(0.3f);
  EXPECT_NEAR(brdf_params(s).f0.x, 0.3f, 1e-7);  // ior ∞: reflectance 1 · specularColor
}

TEST(Shading, MatchesSpecificationTranscription) {
  // Float evaluation against the double transcription: relative 2e-4 + absolute 1e-6 (the
  // GGX peak at α = 0.0625² amplifies float rounding of N·H).
  int checked = 0;
  for (float rough : {0.25f, 0.5f, 1.0f})
    for (float metal : {0.0f, 0.3f, 1.0f})
      for (float spec : {0.0f, 0.5f, 1.0f}) {
        SurfacePoint s;
        s.base_color = {0.7f, 0.4f, 0.2f};
        s.roughness = rough;
        s.metallic = metal;
        s.specular = spec;
        s.specular_color = {1.0f, 0.8f, 1.2f};
        BrdfParams p = brdf_params(s);
        glm::vec3 n = glm::normalize(glm::vec3(0.1f, -0.2f, 1.0f));
        for (double vt : {0.1, 0.8, 1.3})
          for (double lt : {0.0, 0.5, 1.2})
            for (double lp : {0.0, 1.5, 3.0}) {
              glm::vec3 v = dir(vt, 0.4), l = dir(lt, lp);
              glm::vec3 c = brdf_cos(p, n, v, l);
              glm::dvec3 r = reference(p, glm::dvec3(n), glm::dvec3(v), glm::dvec3(l));
              for (int k = 0; k < 3; ++k)
                EXPECT_NEAR(c[k], r[k], 2e-4 * std::abs(r[k]) + 1e-6)
                    << "rough " << rough << " metal " << metal << " spec " << spec;
              ++checked;
            }
      }
  EXPECT_EQ(checked, 27 * 27);
}

TEST(Shading, DirectionalAlbedoAtMostOne) {
  // Energy: ∫ f_r cos dω ≤ 1 for a white dielectric (midpoint quadrature over 200x400 cells;
  // the bound holds with 1e-3 slack for the quadrature error).
  for (float rough : {0.3f, 1.0f}) {
    SurfacePoint s;
    s.base_color = glm::vec3(1.0f);
    s.roughness = rough;
    s.metallic = 0;
    BrdfParams p = brdf_params(s);
    glm::vec3 n(0, 0, 1), v = dir(0.5, 0.0);
    double sum = 0;
    const int nt = 200, np = 400;
    for (int i = 0; i < nt; ++i)
      for (int j = 0; j < np; ++j) {
        double th = (i + 0.5) * (kPi / 2) / nt, ph = (j + 0.5) * 2 * kPi / np;
        glm::vec3 c = brdf_cos(p, n, v, dir(th, ph));
        sum += c.x / kPi * std::sin(th) * (kPi / 2 / nt) * (2 * kPi / np);
      }
    EXPECT_LE(sum, 1.0 + 1e-3) << rough;
    EXPECT_GT(sum, 0.8) << rough;  // mostly diffuse white: close to 1
  }
}

// brdf_cos over F8 lanes is the float one bit for bit on every branch: random unit N, V, L (half of
// them behind the surface), pure diffuse, dielectric, metal and mixed lanes, α² from 1e-4 to 1,
// plus the degenerate cases: L = −V (no half vector), N·H ≤ 0, N·L = 0 exactly.
TEST(Shading, EightLaneBrdfIsTheScalarOneBitForBit) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), w(0.0f, 1.0f);
  auto unit = [&] {
    for (;;) {
      glm::vec3 d(u(rng), u(rng), u(rng));
      const float len = glm::length(d);
      if (len > 0.1f && len <= 1.0f) return d / len;
    }
  };
  auto params = [&](int kind) {
    BrdfParams p;
    p.base_color = {w(rng), w(rng), w(rng)};
    p.f0 = {0.04f * w(rng), 0.04f, std::min(1.0f, 0.1f * w(rng))};
    p.specular = kind == 0 ? 0.0f : w(rng);
    p.metallic = kind == 0 ? 0.0f : (kind == 1 ? 0.0f : (kind == 2 ? 1.0f : w(rng)));
    p.alpha2 = kind == 3 ? 1e-4f : std::max(1e-4f, w(rng) * w(rng));
    return p;
  };
  size_t lanes = 0, lit = 0, mismatches = 0;
  for (int group = 0; group < 4000; ++group) {
    BrdfLanes in;
    BrdfParams p[8];
    glm::vec3 n[8], v[8], l[8];
    for (int i = 0; i < 8; ++i) {
      p[i] = params((group + i) % 4);
      n[i] = unit(), v[i] = unit(), l[i] = unit();
      if (group % 50 == 1 && i == 0) l[i] = -v[i];  // L + V = 0
      if (group % 50 == 2 && i == 0) l[i] = glm::vec3(1, 0, 0), n[i] = glm::vec3(0, 0, 1);
      if (group % 50 == 3 && i == 0) v[i] = -n[i], l[i] = n[i];  // H = 0 as well
      in.set(i, p[i], n[i], v[i], l[i]);
    }
    float out[3][8];
    store3(brdf_cos(in), out);
    for (int i = 0; i < 8; ++i) {
      const glm::vec3 ref = brdf_cos(p[i], n[i], v[i], l[i]);
      ++lanes;
      if (ref != glm::vec3(0.0f)) ++lit;
      for (int c = 0; c < 3; ++c)
        if (std::memcmp(&ref[c], &out[c][i], sizeof(float)) != 0) {
          if (++mismatches <= 5)
            ADD_FAILURE() << "group " << group << " lane " << i << " channel " << c << ": "
                          << out[c][i] << " against " << ref[c];
        }
    }
  }
  EXPECT_EQ(mismatches, 0u) << "of " << lanes * 3 << " values";
  // Both branches were exercised: lit and unlit lanes.
  EXPECT_GT(lit, lanes / 4);
  EXPECT_LT(lit, lanes * 3 / 4);
}
