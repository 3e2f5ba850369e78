// The Preetham sun and sky (sky.hpp states the formulas, units and source).
#include "panorelight/math/sky.hpp"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "panorelight/core/error.hpp"
#include "panorelight/math/envmap.hpp"
#include "panorelight/math/panorama.hpp"

namespace pano {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kLumensPerWatt = 683.0;

// Appendix A.2 of Preetham et al. 1999: rows Y, x, y; columns (A, B, C, D, E) as a·T + b.
constexpr double kPerez[3][5][2] = {
    {{0.1787, -1.4630}, {-0.3554, 0.4275}, {-0.0227, 5.3251}, {0.1206, -2.5771}, {-0.0670, 0.3703}},
    {{-0.0193, -0.2592},
     {-0.0665, 0.0008},
     {-0.0004, 0.2125},
     {-0.0641, -0.8989},
     {-0.0033, 0.0452}},
    {{-0.0167, -0.2608},
     {-0.0950, 0.0092},
     {-0.0079, 0.2102},
     {-0.0441, -1.6537},
     {-0.0109, 0.0529}}};

constexpr double kZenithX[3][4] = {{0.00166, -0.00375, 0.00209, 0.0},
                                   {-0.02903, 0.06377, -0.03202, 0.00394},
                                   {0.11693, -0.21196, 0.06052, 0.25886}};
constexpr double kZenithY[3][4] = {{0.00275, -0.00610, 0.00317, 0.0},
                                   {-0.04214, 0.08970, -0.04153, 0.00516},
                                   {0.15346, -0.26756, 0.06670, 0.26688}};

double zenith_chroma(const double (&m)[3][4], double T, double ts) {
  const double t[3] = {T * T, T, 1.0}, s[4] = {ts * ts * ts, ts * ts, ts, 1.0};
  double v = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) v += t[i] * m[i][j] * s[j];
  return v;
}

// CIE XYZ → linear Rec.709 (IEC 61966-2-1, D65).
glm::dvec3 xyz_to_rec709(double X, double Y, double Z) {
  return {3.2404542 * X - 1.5371385 * Y - 0.4985314 * Z,
          -0.9692660 * X + 1.8760108 * Y + 0.0415560 * Z,
          0.0556434 * X - 0.2040259 * Y + 1.0572252 * Z};
}

double angle_between(const glm::dvec3& a, const glm::dvec3& b) {
  return std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0));
}

}  // namespace

double PerezCoeffs::F(double cos_theta, double gamma) const {
  const double cg = std::cos(gamma);
  return (1.0 + A * std::exp(B / cos_theta)) * (1.0 + C * std::exp(D * gamma) + E * cg * cg);
}

PerezCoeffs perez_coeffs(int q, double T) {
  const auto& k = kPerez[q];
  return {k[0][0] * T + k[0][1], k[1][0] * T + k[1][1], k[2][0] * T + k[2][1],
          k[3][0] * T + k[3][1], k[4][0] * T + k[4][1]};
}

PreethamSky::PreethamSky(const glm::dvec3& sun, double turbidity, double intensity,
                         const std::string& file)
    : t_(turbidity), intensity_(intensity) {
  const double n = glm::length(sun);
  if (!std::isfinite(n) || !(n > 1e-12))
    throw_input(file, "sky: 'sun' must be a finite non-zero vector");
  sun_ = sun / n;
  if (sun_.y < 0)
    throw_input(file,
                "sky: the sun ({:.6g}, {:.6g}, {:.6g}) is below the horizon (the Preetham model "
                "holds for a sun at or above it: sun.y >= 0)",
                sun_.x, sun_.y, sun_.z);
  if (!std::isfinite(turbidity) || turbidity < kSkyTurbidityMin || turbidity > kSkyTurbidityMax)
    throw_input(file, "sky: turbidity {} outside [{}, {}] (the Preetham model's range)", turbidity,
                kSkyTurbidityMin, kSkyTurbidityMax);
  if (!std::isfinite(intensity) || intensity < 0)
    throw_input(file, "sky: 'intensity' must be finite and >= 0");
  theta_s_ = std::acos(std::clamp(sun_.y, -1.0, 1.0));
  pY_ = perez_coeffs(0, t_);
  px_ = perez_coeffs(1, t_);
  py_ = perez_coeffs(2, t_);
  const double chi = (4.0 / 9.0 - t_ / 120.0) * (kPi - 2.0 * theta_s_);
  yz_ = 1000.0 * ((4.0453 * t_ - 4.9710) * std::tan(chi) - 0.2155 * t_ + 2.4192);
  xz_ = zenith_chroma(kZenithX, t_, theta_s_);
  yzc_ = zenith_chroma(kZenithY, t_, theta_s_);
  F0_ = {pY_.F(1.0, theta_s_), px_.F(1.0, theta_s_), py_.F(1.0, theta_s_)};
}

double PreethamSky::zenith_luminance() const {
  return yz_;
}

glm::dvec2 PreethamSky::zenith_chromaticity() const {
  return {xz_, yzc_};
}

glm::dvec3 PreethamSky::yxy(const glm::dvec3& w) const {
  if (!(w.y > 0)) return {0.0, xz_, yzc_};
  const double g = angle_between(w, sun_);
  return {yz_ * pY_.F(w.y, g) / F0_.x, xz_ * px_.F(w.y, g) / F0_.y, yzc_ * py_.F(w.y, g) / F0_.z};
}

glm::dvec3 PreethamSky::radiance(const glm::dvec3& w) const {
  const glm::dvec3 v = yxy(w);
  if (!(v.x > 0) || !(v.z > 0)) return glm::dvec3(0.0);
  const double X = v.y * v.x / v.z, Z = (1.0 - v.y - v.z) * v.x / v.z;
  const glm::dvec3 rgb = glm::max(xyz_to_rec709(X, v.x, Z), glm::dvec3(0.0));
  return rgb * (intensity_ / kLumensPerWatt);
}

double PreethamSky::sun_solid_angle() {
  return 2.0 * kPi * (1.0 - std::cos(kSunAngularRadius));
}

double PreethamSky::air_mass() const {
  const double deg = theta_s_ * 180.0 / kPi;
  return 1.0 / (std::cos(theta_s_) + 0.15 * std::pow(93.885 - deg, -1.253));
}

glm::dvec3 PreethamSky::sun_transmittance() const {
  const double m = air_mass(), beta = 0.04608 * t_ - 0.04586;
  const double lambda[3] = {0.680, 0.550, 0.440};  // µm
  glm::dvec3 tau;
  for (int c = 0; c < 3; ++c) {
    const double l = lambda[c];
    tau[c] = std::exp(-0.008735 * std::pow(l, -4.08) * m) * std::exp(-beta * std::pow(l, -1.3) * m);
  }
  return tau;
}

Light PreethamSky::sun_light() const {
  Light l;
  l.type = LightType::Directional;
  l.direction = sun_;
  l.color = sun_transmittance();
  l.intensity = kSolarIlluminance / (kLumensPerWatt * kPi) * intensity_;
  return l;
}

Image sky_equirect(const PreethamSky& sky, int width, bool with_sun, int ss) {
  if (width < 2 || width % 2 != 0) throw_usage("sky image width {} must be even and >= 2", width);
  ss = std::max(ss, 1);
  const int W = width, H = width / 2;
  PanoramaSpec spec{Mapping::Equirect, W, H};
  Image img(W, H, {"R", "G", "B"});
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      glm::dvec3 acc(0.0);
      for (int j = 0; j < ss; ++j)
        for (int i = 0; i < ss; ++i)
          acc +=
              sky.radiance(glm::normalize(spec.direction(x + (i + 0.5) / ss, y + (j + 0.5) / ss)));
      acc /= double(ss * ss);
      float* p = img.px(x, y);
      p[0] = float(acc.x), p[1] = float(acc.y), p[2] = float(acc.z);
    }
  if (with_sun) {
    const Light sun = sky.sun_light();
    if (auto uv = spec.project(sun.direction)) {
      const int x = std::clamp(int(std::floor(uv->x)), 0, W - 1);
      const int y = std::clamp(int(std::floor(uv->y)), 0, H - 1);
      const double s = kPi * sun.intensity / equirect_pixel_solid_angle(y, W, H);
      float* p = img.px(x, y);
      for (int c = 0; c < 3; ++c) p[c] += float(s * sun.color[c]);
    }
  }
  img.meta["content"] = "sky radiance (linear Rec.709, W/(m^2 sr) at 683 lm/W), equirect";
  img.meta["sky"] = {
      {"model", "Preetham, Shirley, Smits 1999"},
      {"sun", {sky.sun().x, sky.sun().y, sky.sun().z}},
      {"turbidity", sky.turbidity()},
      {"intensity", sky.intensity()},
      {"sun_disc", with_sun ? "in the pixel holding the sun, energy-preserving" : "left out"}};
  return img;
}

}  // namespace pano
