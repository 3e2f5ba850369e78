// Float SH evaluation by the Cartesian recurrences, one body over the lane type (math/lanes.hpp):
// scalar and 8-wide AVX2 (relight.hpp).
// No trigonometry: the azimuthal factors are C_m + i·S_m = (x + iy)^m and the polar factors
// the polynomials Q_l^m(z) = P_l^m(cosθ) / sin^m θ, so for unit d, sin^m θ·cos(mφ) = C_m.
#include <immintrin.h>

#include <cmath>
#include <numbers>

#include "panorelight/math/lanes.hpp"
#include "panorelight/math/sh.hpp"
#include "panorelight/relight/relight.hpp"

namespace pano {
namespace {

struct FastShTable {
  float norm[kMaxBand + 1][kMaxBand + 1];  // √2·K_lm (m > 0), K_l0 (m = 0)
  float qmm[kMaxBand + 1];                 // Q_m^m = (−1)^m (2m−1)!!
  float a[kMaxBand + 1][kMaxBand + 1];     // (2l−1)/(l−m)
  float b[kMaxBand + 1][kMaxBand + 1];     // (l+m−1)/(l−m)
  FastShTable() {
    for (int l = 0; l <= kMaxBand; ++l)
      for (int m = 0; m <= l; ++m) {
        double r = 1.0;
        for (int i = l - m + 1; i <= l + m; ++i) r /= double(i);
        double K = std::sqrt((2.0 * l + 1.0) / (4.0 * std::numbers::pi) * r);
        norm[l][m] = float(m == 0 ? K : std::numbers::sqrt2 * K);
        a[l][m] = l > m ? float((2.0 * l - 1.0) / (l - m)) : 0.0f;
        b[l][m] = l > m ? float((l + m - 1.0) / (l - m)) : 0.0f;
      }
    double q = 1.0;
    for (int m = 0; m <= kMaxBand; ++m) {
      qmm[m] = float(q);
      q *= -(2.0 * m + 1.0);
    }
  }
};
const FastShTable& table() {
  static const FastShTable t;
  return t;
}

template <typename T>
void eval(T x, T y, T z, int k, T* out) {
  const FastShTable& t = table();
  int L = 0;
  while ((L + 1) * (L + 1) < k && L < kMaxBand) ++L;
  T c = T(1.0f), s = T(0.0f);  // C_0, S_0
  for (int m = 0; m <= L; ++m) {
    if (m > 0) {
      T cn = x * c - y * s;
      s = x * s + y * c;
      c = cn;
    }
    T qm2 = T(0.0f), qm1 = qm2;  // Q_{l-2}^m, Q_{l-1}^m
    for (int l = m; l <= L; ++l) {
      T q;
      if (l == m)
        q = T(t.qmm[m]);
      else if (l == m + 1)
        q = T(float(2 * m + 1)) * z * qm1;
      else
        q = T(t.a[l][m]) * z * qm1 - T(t.b[l][m]) * qm2;
      qm2 = qm1;
      qm1 = q;
      T nq = T(t.norm[l][m]) * q;
      int ip = sh_index(l, m), in = sh_index(l, -m);
      if (m == 0) {
        if (ip < k) out[ip] = nq;
      } else {
        if (ip < k) out[ip] = nq * c;
        if (in < k) out[in] = nq * s;
      }
    }
  }
}

}  // namespace

void sh_eval_fast(const glm::vec3& d, int k, float* out) {
  eval<float>(d.x, d.y, d.z, k, out);
}

void sh_eval_fast8(const float* x, const float* y, const float* z, int k, float* out) {
  F8 tmp[kMaxCoeffs];
  eval<F8>(F8::load(x), F8::load(y), F8::load(z), k, tmp);
  for (int i = 0; i < k; ++i) _mm256_storeu_ps(out + i * kLanes, tmp[i].v);
}

}  // namespace pano
