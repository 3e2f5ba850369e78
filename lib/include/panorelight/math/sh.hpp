// panorelight — real spherical harmonics.
//
// Conventions (DESIGN.md), stated once here and stamped into outputs by conventions_json():
//   * orthonormal real SH on the unit sphere: ∫ Y_i Y_j dω = δ_ij;
//   * Condon–Shortley phase included (Y_1^{1} at +x is −0.4886);
//   * index i = l(l+1) + m, l = 0..L, m = −l..l; k = (L+1)²;
//   * evaluated on world-space (x, y, z) exactly as given: polar axis = world +Z,
//     θ = acos(z), φ = atan2(y, x);
//   * m > 0: Y_lm = √2 K_lm cos(mφ) P_l^m(cosθ); m < 0: √2 K_l|m| sin(|m|φ) P_l^|m|(cosθ);
//     m = 0: K_l0 P_l(cosθ), with K_lm = √((2l+1)/(4π) (l−m)!/(l+m)!) and P_l^m including
//     the (−1)^m Condon–Shortley factor.
// Test values: Y0 = 0.282094791774; at +z Y2 = 0.488602511903; at +x Y3 = −0.488602511903.
#pragma once
#include <glm/vec3.hpp>

#include <span>
#include <string>

namespace pano {

constexpr int kMaxBand = 7;                                  // L ≤ 7
constexpr int kMaxCoeffs = (kMaxBand + 1) * (kMaxBand + 1);  // k ≤ 64

inline constexpr int sh_index(int l, int m) {
  return l * (l + 1) + m;
}
// Band L for k = (L+1)²; −1 if k is not a square in [1, 64].
int sh_band_for_count(int k);

// Evaluates Y_0..Y_{k-1} at the unit direction d (double precision, recurrences).
// `out` must hold at least k values. d need not be normalised exactly; it is normalised.
void sh_eval(const glm::dvec3& d, int k, double* out);
void sh_eval(const glm::vec3& d, int k, float* out);

// Funk–Hecke / zonal kernel of the clamped cosine max(0, cosθ): Λ_l = 2π ∫ max(0,t) P_l(t) dt
// (π, 2π/3, π/4, 0, −π/24, 0, π/64, ...). C_lm of albedo·max(0, N·L) = albedo·Λ_l·Y_lm(N).
double clamped_cosine_band(int l);

// Legendre polynomial P_l(t).
double legendre(int l, double t);

}  // namespace pano
