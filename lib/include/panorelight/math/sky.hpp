// panorelight — a procedural sun and sky: the Preetham model, for held-out environment truths
// (lights JSON {"type": "sky", "sun": [x, y, z], "turbidity": 3}, env_light.hpp) and as an
// equirect EXR that pano-relight --env relights with.
//
// Source: A. J. Preetham, P. Shirley, B. Smits, "A Practical Analytic Model for Daylight",
// SIGGRAPH 1999 (section 3 and appendix A.2). World frame glTF's (+Y up); `sun` is the unit
// vector toward the sun, θs = acos(sun.y) its zenith angle (0 ≤ θs ≤ π/2: a sun below the
// horizon is refused, the model is not fitted there). For a view direction ω (toward the sky)
// θ = acos(ω.y), γ = acos(ω·sun), and for each of Y (luminance), x, y (CIE chromaticity):
//   Perez:       F(θ, γ) = (1 + A e^{B / cos θ}) (1 + C e^{D γ} + E cos² γ)
//   value:       Y(ω) = Y_z F_Y(θ, γ) / F_Y(0, θs)   (likewise x, y with x_z, y_z)
//   coefficients (turbidity T, the paper's appendix A.2):
//     Y: A = 0.1787T − 1.4630, B = −0.3554T + 0.4275, C = −0.0227T + 5.3251,
//        D = 0.1206T − 2.5771, E = −0.0670T + 0.3703
//     x: A = −0.0193T − 0.2592, B = −0.0665T + 0.0008, C = −0.0004T + 0.2125,
//        D = −0.0641T − 0.8989, E = −0.0033T + 0.0452
//     y: A = −0.0167T − 0.2608, B = −0.0950T + 0.0092, C = −0.0079T + 0.2102,
//        D = −0.0441T − 1.6537, E = −0.0109T + 0.0529
//   zenith luminance (kcd/m²): χ = (4/9 − T/120)(π − 2θs),
//                              Y_z = (4.0453T − 4.9710) tan χ − 0.2155T + 2.4192
//   zenith chromaticity: x_z = [T² T 1] Mx [θs³ θs² θs 1]ᵀ, y_z likewise with My,
//     Mx = [[0.00166, −0.00375, 0.00209, 0], [−0.02903, 0.06377, −0.03202, 0.00394],
//           [0.11693, −0.21196, 0.06052, 0.25886]]
//     My = [[0.00275, −0.00610, 0.00317, 0], [−0.04214, 0.08970, −0.04153, 0.00516],
//           [0.15346, −0.26756, 0.06670, 0.26688]]
// Turbidity T ∈ [1.7, 10] (the range the paper fits; below 1.7 B_Y turns positive and the sky
// brightens toward the horizon without bound). Below the horizon (ω.y ≤ 0) the sky is black:
// the ground is the scene's geometry, not the model's.
//
// Units (the project's, lights.hpp): Yxy → CIE XYZ (X = xY/y, Z = (1 − x − y)Y/y) → linear
// Rec.709 (IEC 61966-2-1 matrix; negative components clamped to 0) in cd/m², then ÷ 683 lm/W
// as the KHR lights (scene.hpp): radiance E(ω) in W/(m² sr), so a white Lambertian surface has
// the value (1/π) ∫ E cos dω = illuminance (lux) / (683 π), as a KHR directional light of that
// illuminance has; × `intensity` (default 1).
//
// The sun disc (angular radius 0.2667°, solid angle Ω☉ = 2π(1 − cos 0.2667°) = 6.80e-5 sr) is
// not in the Perez sky; it is a directional light (sun_light()) of intensity
// E☉ / (683 π) · `intensity` and colour τ_c: E☉ = 128,000 lux, the extraterrestrial solar
// illuminance (IES), τ_c the transmittance of the paper's appendix A.2 at λ_c = 0.680, 0.550,
// 0.440 µm (R, G, B): Rayleigh exp(−0.008735 λ^−4.08 m) times aerosol exp(−β λ^−1.3 m),
// β = 0.04608T − 0.04586, relative air mass m = 1 / (cos θs + 0.15 (93.885 − θs°)^−1.253)
// (ozone, mixed gases and water vapour are left out). Its radiance is π·intensity·τ_c / Ω☉:
// a directional light of intensity I is an environment of radiance πI/Ω over a solid angle Ω.
#pragma once
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <string>

#include "panorelight/io/image.hpp"
#include "panorelight/math/lights.hpp"

namespace pano {

constexpr double kSunAngularRadius = 0.0046547;  // radians (0.2667°)
constexpr double kSolarIlluminance = 128000.0;   // lux, outside the atmosphere
constexpr double kSkyTurbidityMin = 1.7, kSkyTurbidityMax = 10.0;

// The five Perez coefficients A..E of one quantity (Y, x or y) at turbidity T.
struct PerezCoeffs {
  double A, B, C, D, E;
  double F(double cos_theta, double gamma) const;  // F(θ, γ) for cos θ > 0
};

class PreethamSky {
 public:
  // Throws Error BadInput naming `file` unless T ∈ [1.7, 10], sun is finite, non-zero and at
  // or above the horizon (sun.y ≥ 0 after normalising), intensity finite and ≥ 0.
  PreethamSky(const glm::dvec3& sun, double turbidity, double intensity = 1.0,
              const std::string& file = "");
  const glm::dvec3& sun() const { return sun_; }
  double turbidity() const { return t_; }
  double intensity() const { return intensity_; }
  double sun_zenith() const { return theta_s_; }  // θs, radians
  double zenith_luminance() const;                // Y_z, cd/m²
  glm::dvec2 zenith_chromaticity() const;         // (x_z, y_z)
  // (Y in cd/m², x, y) toward unit ω; Y = 0 below the horizon.
  glm::dvec3 yxy(const glm::dvec3& w) const;
  // Radiance (linear Rec.709, the project's units above, × intensity) toward unit ω, without
  // the sun disc.
  glm::dvec3 radiance(const glm::dvec3& w) const;
  // The sun disc as a directional light (see above).
  Light sun_light() const;
  static double sun_solid_angle();  // Ω☉
  // Sun transmittance τ_c (R, G, B) and the relative air mass m.
  glm::dvec3 sun_transmittance() const;
  double air_mass() const;

 private:
  glm::dvec3 sun_;
  double t_, intensity_, theta_s_;
  PerezCoeffs pY_, px_, py_;
  double yz_, xz_, yzc_;  // zenith Y (cd/m²), x, y
  glm::dvec3 F0_;         // F(0, θs) for Y, x, y
};

// PerezCoeffs of Y (0), x (1) or y (2) at turbidity T.
PerezCoeffs perez_coeffs(int quantity, double turbidity);

// The sky as a W x W/2 equirect radiance image (envmap.hpp's equirect layout, channels R G B,
// float): each pixel the mean of ss x ss sub-pixel samples of radiance(); with_sun adds the sun
// disc into the pixel holding the sun's direction, energy-preserving (π·I·τ / ΔΩ_pixel), so
// the image's SH projection (load_env) holds the sun as a directional light. Metadata
// (Image::meta) records the model and its parameters.
Image sky_equirect(const PreethamSky& sky, int width, bool with_sun = true, int ss = 4);

}  // namespace pano
