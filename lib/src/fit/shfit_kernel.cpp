// The SH fit's float kernels (shfit.hpp): per pixel, C (k×3) = P (k×N) · T (N×3) with AVX2
// FMA, coefficients in the vector lanes, each sample broadcast, two pixels at a time sharing
// each load of P (12 accumulators); and the
// residual sums via T̂ = Y C. Every lane sums over j in increasing order, so the result of a
// pixel depends neither on its neighbours in the batch nor on the thread that computes it.
#include <immintrin.h>

#include <cstring>

#include "panorelight/fit/shfit.hpp"

namespace pano {
namespace {

// Deinterleaves one pixel's N×3 samples into planar[c·np + j] (pad lanes stay zero).
inline void deinterleave(const uint16_t* in, size_t N, size_t np, float* planar) {
  float* r = planar;
  float* g = planar + np;
  float* b = planar + 2 * np;
  size_t j = 0;
  for (; j + 8 <= N; j += 8) {
    // 24 halves -> 24 floats, then a scalar shuffle (cheap next to the FMAs).
    alignas(32) float f[24];
    _mm256_store_ps(f, _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(in))));
    _mm256_store_ps(f + 8,
                    _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(in + 8))));
    _mm256_store_ps(f + 16,
                    _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(in + 16))));
    for (int q = 0; q < 8; ++q) {
      r[j + q] = f[3 * q];
      g[j + q] = f[3 * q + 1];
      b[j + q] = f[3 * q + 2];
    }
    in += 24;
  }
  for (; j < N; ++j, in += 3) {
    r[j] = _cvtsh_ss(in[0]);
    g[j] = _cvtsh_ss(in[1]);
    b[j] = _cvtsh_ss(in[2]);
  }
}

// Converts one pixel's N×3 samples to float, keeping the interleaved order (the projection
// broadcasts single samples, so it needs no deinterleaving).
inline void to_float(const uint16_t* in, size_t n, float* out) {
  size_t q = 0;
  for (; q + 8 <= n; q += 8)
    _mm256_storeu_ps(out + q,
                     _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(in + q))));
  for (; q < n; ++q) out[q] = _cvtsh_ss(in[q]);
}

inline void to_float(const float* in, size_t n, float* out) {
  std::memcpy(out, in, n * sizeof(float));
}

inline void deinterleave(const float* in, size_t N, size_t np, float* planar) {
  for (size_t j = 0; j < N; ++j) {
    planar[j] = in[3 * j];
    planar[np + j] = in[3 * j + 1];
    planar[2 * np + j] = in[3 * j + 2];
  }
}

// NP pixels (1 or 2), R registers of coefficients (1 or 2) starting at coefficient i0.
// `tf` holds the pixels' samples as float, interleaved: tf[p·N·3 + j·3 + c].
template <int NP, int R>
inline void project_block(const float* Pt, int kp, size_t N, const float* tf, int i0,
                          float* acc /* NP×3×kp */) {
  __m256 a[NP][3][R];
  for (int p = 0; p < NP; ++p)
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < R; ++r) a[p][c][r] = _mm256_setzero_ps();
  const float* pj = Pt + i0;
  for (size_t j = 0; j < N; ++j, pj += kp) {
    __m256 pv[R];
    for (int r = 0; r < R; ++r) pv[r] = _mm256_loadu_ps(pj + 8 * r);
    for (int p = 0; p < NP; ++p)
      for (int c = 0; c < 3; ++c) {
        __m256 t = _mm256_broadcast_ss(tf + size_t(p) * N * 3 + j * 3 + size_t(c));
        for (int r = 0; r < R; ++r) a[p][c][r] = _mm256_fmadd_ps(pv[r], t, a[p][c][r]);
      }
  }
  for (int p = 0; p < NP; ++p)
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < R; ++r)
        _mm256_storeu_ps(acc + (size_t(p) * 3 + size_t(c)) * size_t(kp) + size_t(i0) + 8 * r,
                         a[p][c][r]);
}

// project_block<2, 2> with its 12 accumulators as named locals: GCC 12 keeps an array of
// them in registers but also stores every element back to the stack on each iteration (12
// stores per light, which made the kernel store-bound at 0.37 of the FMA peak). Same sums in
// the same order as the template.
inline void project_block22(const float* Pt, int kp, size_t N, const float* tf, int i0,
                            float* acc /* 2×3×kp */) {
  __m256 r0 = _mm256_setzero_ps(), r1 = r0, g0 = r0, g1 = r0, b0 = r0, b1 = r0;
  __m256 s0 = r0, s1 = r0, h0 = r0, h1 = r0, c0 = r0, c1 = r0;
  const float* pj = Pt + i0;
  const float* t0 = tf;
  const float* t1 = tf + N * 3;
  for (size_t j = 0; j < N; ++j, pj += kp, t0 += 3, t1 += 3) {
    const __m256 p0 = _mm256_loadu_ps(pj), p1 = _mm256_loadu_ps(pj + 8);
    __m256 t = _mm256_broadcast_ss(t0);
    r0 = _mm256_fmadd_ps(p0, t, r0);
    r1 = _mm256_fmadd_ps(p1, t, r1);
    t = _mm256_broadcast_ss(t0 + 1);
    g0 = _mm256_fmadd_ps(p0, t, g0);
    g1 = _mm256_fmadd_ps(p1, t, g1);
    t = _mm256_broadcast_ss(t0 + 2);
    b0 = _mm256_fmadd_ps(p0, t, b0);
    b1 = _mm256_fmadd_ps(p1, t, b1);
    t = _mm256_broadcast_ss(t1);
    s0 = _mm256_fmadd_ps(p0, t, s0);
    s1 = _mm256_fmadd_ps(p1, t, s1);
    t = _mm256_broadcast_ss(t1 + 1);
    h0 = _mm256_fmadd_ps(p0, t, h0);
    h1 = _mm256_fmadd_ps(p1, t, h1);
    t = _mm256_broadcast_ss(t1 + 2);
    c0 = _mm256_fmadd_ps(p0, t, c0);
    c1 = _mm256_fmadd_ps(p1, t, c1);
  }
  const __m256 out[2][3][2] = {{{r0, r1}, {g0, g1}, {b0, b1}}, {{s0, s1}, {h0, h1}, {c0, c1}}};
  for (int p = 0; p < 2; ++p)
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 2; ++r)
        _mm256_storeu_ps(acc + (size_t(p) * 3 + size_t(c)) * size_t(kp) + size_t(i0) + 8 * r,
                         out[p][c][r]);
}

template <int NP>
inline void project_group(const ShProjection& P, const float* tf, float* acc) {
  int i0 = 0;
  for (; i0 + 16 <= P.kp; i0 += 16) {
    if constexpr (NP == 2)
      project_block22(P.Pt.data(), P.kp, P.lights, tf, i0, acc);
    else
      project_block<NP, 2>(P.Pt.data(), P.kp, P.lights, tf, i0, acc);
  }
  for (; i0 < P.kp; i0 += 8) project_block<NP, 1>(P.Pt.data(), P.kp, P.lights, tf, i0, acc);
}

template <typename T>
void project_impl(const ShProjection& P, const T* tile, size_t npix, float* coeffs, FitScratch& s) {
  const size_t N = P.lights, kp = size_t(P.kp), k = size_t(P.k);
  s.planar.resize(2 * 3 * N);
  s.acc.resize(2 * 3 * kp);
  size_t p = 0;
  auto store = [&](size_t pix, const float* acc) {
    float* out = coeffs + pix * k * 3;
    for (size_t i = 0; i < k; ++i)
      for (size_t c = 0; c < 3; ++c) out[i * 3 + c] = acc[c * kp + i];
  };
  for (; p + 2 <= npix; p += 2) {
    to_float(tile + p * N * 3, 2 * N * 3, s.planar.data());
    project_group<2>(P, s.planar.data(), s.acc.data());
    store(p, s.acc.data());
    store(p + 1, s.acc.data() + 3 * kp);
  }
  if (p < npix) {
    to_float(tile + p * N * 3, N * 3, s.planar.data());
    project_group<1>(P, s.planar.data(), s.acc.data());
    store(p, s.acc.data());
  }
}

inline double hsum(__m256 v) {
  alignas(32) float f[8];
  _mm256_store_ps(f, v);
  double s = 0;
  for (float x : f) s += double(x);
  return s;
}

}  // namespace

void project_pixels(const ShProjection& P, const uint16_t* half, size_t npix, float* coeffs,
                    FitScratch& s) {
  project_impl(P, half, npix, coeffs, s);
}

void project_pixels(const ShProjection& P, const float* tile, size_t npix, float* coeffs,
                    FitScratch& s) {
  project_impl(P, tile, npix, coeffs, s);
}

void residual_sums(const ShProjection& P, const uint16_t* half, size_t npix, const float* coeffs,
                   FitScratch& s, double sums[3]) {
  const size_t N = P.lights, np = P.np, k = size_t(P.k);
  s.planar.assign(3 * np, 0.0f);
  for (size_t p = 0; p < npix; ++p) {
    deinterleave(half + p * N * 3, N, np, s.planar.data());
    const float* C = coeffs + p * k * 3;
    __m256 st = _mm256_setzero_ps(), sr = st, sl = st;
    for (size_t j = 0; j < np; j += 8) {
      __m256 f[3] = {_mm256_setzero_ps(), _mm256_setzero_ps(), _mm256_setzero_ps()};
      for (size_t i = 0; i < k; ++i) {
        __m256 y = _mm256_loadu_ps(&P.Yt[i * np + j]);
        for (int c = 0; c < 3; ++c)
          f[c] = _mm256_fmadd_ps(y, _mm256_broadcast_ss(&C[i * 3 + size_t(c)]), f[c]);
      }
      __m256 w = _mm256_loadu_ps(&P.w[j]), l = _mm256_loadu_ps(&P.loo[j]);
      for (int c = 0; c < 3; ++c) {
        __m256 t = _mm256_loadu_ps(&s.planar[size_t(c) * np + j]);
        __m256 r = _mm256_sub_ps(t, f[c]);
        __m256 rl = _mm256_mul_ps(r, l);
        st = _mm256_fmadd_ps(_mm256_mul_ps(w, t), t, st);
        sr = _mm256_fmadd_ps(_mm256_mul_ps(w, r), r, sr);
        sl = _mm256_fmadd_ps(_mm256_mul_ps(w, rl), rl, sl);
      }
    }
    sums[0] += hsum(st);
    sums[1] += hsum(sr);
    sums[2] += hsum(sl);
  }
}

}  // namespace pano
