// Real spherical harmonics by the standard associated-Legendre recurrences (sh.hpp).
#include "panorelight/math/sh.hpp"

#include <cmath>
#include <numbers>

namespace pano {

int sh_band_for_count(int k) {
  for (int l = 0; l <= kMaxBand; ++l)
    if ((l + 1) * (l + 1) == k) return l;
  return -1;
}

namespace {

// K_lm = sqrt((2l+1)/(4π) · (l−m)!/(l+m)!)
double norm_k(int l, int m) {
  double r = 1.0;
  for (int i = l - m + 1; i <= l + m; ++i) r /= double(i);
  return std::sqrt((2.0 * l + 1.0) / (4.0 * std::numbers::pi) * r);
}

struct NormTable {
  double k[kMaxBand + 1][kMaxBand + 1];
  NormTable() {
    for (int l = 0; l <= kMaxBand; ++l)
      for (int m = 0; m <= l; ++m) k[l][m] = norm_k(l, m);
  }
};
const NormTable& norms() {
  static const NormTable t;
  return t;
}

}  // namespace

void sh_eval(const glm::dvec3& d_in, int k, double* out) {
  // Highest band needed for k values (k need not be a square here).
  int L = 0;
  while ((L + 1) * (L + 1) < k && L < kMaxBand) ++L;
  double len = std::sqrt(d_in.x * d_in.x + d_in.y * d_in.y + d_in.z * d_in.z);
  glm::dvec3 d = len > 0 ? d_in / len : glm::dvec3(0, 0, 1);
  const double x = d.x, y = d.y, z = d.z;
  const double s = std::sqrt(std::max(0.0, 1.0 - z * z));  // sinθ
  const double phi = (s > 0) ? std::atan2(y, x) : 0.0;
  // P_l^m(z) with the Condon–Shortley phase, m ≤ l ≤ L.
  double P[kMaxBand + 1][kMaxBand + 1];
  P[0][0] = 1.0;
  for (int m = 1; m <= L; ++m) P[m][m] = -(2.0 * m - 1.0) * s * P[m - 1][m - 1];
  for (int m = 0; m < L; ++m) P[m + 1][m] = (2.0 * m + 1.0) * z * P[m][m];
  for (int m = 0; m <= L; ++m)
    for (int l = m + 2; l <= L; ++l)
      P[l][m] = ((2.0 * l - 1.0) * z * P[l - 1][m] - (l + m - 1.0) * P[l - 2][m]) / double(l - m);
  const NormTable& K = norms();
  const double sqrt2 = std::numbers::sqrt2;
  for (int l = 0; l <= L; ++l) {
    if (sh_index(l, -l) >= k) break;
    for (int m = -l; m <= l; ++m) {
      int i = sh_index(l, m);
      if (i >= k) break;
      double v;
      if (m == 0)
        v = K.k[l][0] * P[l][0];
      else if (m > 0)
        v = sqrt2 * K.k[l][m] * std::cos(m * phi) * P[l][m];
      else
        v = sqrt2 * K.k[l][-m] * std::sin(-m * phi) * P[l][-m];
      out[i] = v;
    }
  }
}

void sh_eval(const glm::vec3& d, int k, float* out) {
  double tmp[kMaxCoeffs];
  sh_eval(glm::dvec3(d), k, tmp);
  for (int i = 0; i < k; ++i) out[i] = float(tmp[i]);
}

double legendre(int l, double t) {
  if (l == 0) return 1.0;
  double p0 = 1.0, p1 = t;
  for (int n = 2; n <= l; ++n) {
    double p2 = ((2.0 * n - 1.0) * t * p1 - (n - 1.0) * p0) / double(n);
    p0 = p1;
    p1 = p2;
  }
  return p1;
}

double clamped_cosine_band(int l) {
  // Λ_l = 2π ∫_0^1 t P_l(t) dt. Bonnet: t P_l = ((l+1) P_{l+1} + l P_{l−1})/(2l+1), and
  // ∫_0^1 P_n dt = (P_{n−1}(0) − P_{n+1}(0))/(2n+1) for n ≥ 1. Gives π, 2π/3, π/4, 0, −π/24.
  auto int01 = [](int n) {
    if (n == 0) return 1.0;
    return (legendre(n - 1, 0.0) - legendre(n + 1, 0.0)) / (2.0 * n + 1.0);
  };
  double v = ((l + 1.0) * int01(l + 1) + l * int01(l - 1)) / (2.0 * l + 1.0);
  return 2.0 * std::numbers::pi * v;
}

}  // namespace pano
