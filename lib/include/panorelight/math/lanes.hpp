// panorelight — the lane types the shading kernels are written over (shade/*.hpp, the SH
// evaluation of relight_sh.cpp): `float` (one point) and `F8` (8 points in one AVX2 register).
// A kernel is one template body over T; its mask type is Mask<T> (bool for float, M8 for F8).
//
// Every F8 operation is the single-precision operation of the float code, lane by lane, and a
// kernel computes both sides of a branch and picks with select(), so the two widths give the same
// bits. GCC (-ffp-contract=fast, its default for C++; the library is not built with
// -ffp-contract=off) contracts a product feeding a sum into one fused multiply-add alike in both,
// the intrinsics included: same expression, same FMAs. tests/test_shading.cpp holds the widths
// equal bit for bit.
#pragma once
#include <immintrin.h>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <cstdint>

#include "panorelight/math/lanes_x8.hpp"

// Kernels (shade/*.hpp) are inlined into their loops: out of line, their 8-lane results would
// go through memory on every call.
#define PANO_KERNEL __attribute__((always_inline)) inline

namespace pano {

struct M8 {
  __m256 v;  // all bits set in a true lane
};
struct F8 {
  __m256 v;
  F8() = default;
  constexpr F8(__m256 x) : v(x) {}       // NOLINT(google-explicit-constructor)
  F8(float s) : v(_mm256_set1_ps(s)) {}  // NOLINT(google-explicit-constructor): a splat
  static F8 load(const float* p) { return {_mm256_loadu_ps(p)}; }
  void store(float* p) const { _mm256_storeu_ps(p, v); }
};

inline F8 operator+(F8 a, F8 b) {
  return {_mm256_add_ps(a.v, b.v)};
}
inline F8 operator-(F8 a, F8 b) {
  return {_mm256_sub_ps(a.v, b.v)};
}
inline F8 operator*(F8 a, F8 b) {
  return {_mm256_mul_ps(a.v, b.v)};
}
inline F8 operator/(F8 a, F8 b) {
  return {_mm256_div_ps(a.v, b.v)};
}
inline M8 operator>(F8 a, F8 b) {
  return {_mm256_cmp_ps(a.v, b.v, _CMP_GT_OQ)};
}
inline M8 operator<(F8 a, F8 b) {
  return {_mm256_cmp_ps(a.v, b.v, _CMP_LT_OQ)};
}
inline M8 operator<=(F8 a, F8 b) {
  return {_mm256_cmp_ps(a.v, b.v, _CMP_LE_OQ)};
}
inline M8 operator>=(F8 a, F8 b) {
  return {_mm256_cmp_ps(a.v, b.v, _CMP_GE_OQ)};
}
inline M8 operator==(F8 a, F8 b) {
  return {_mm256_cmp_ps(a.v, b.v, _CMP_EQ_OQ)};
}
inline M8 operator!=(F8 a, F8 b) {  // unordered: true for NaN, as float's !=
  return {_mm256_cmp_ps(a.v, b.v, _CMP_NEQ_UQ)};
}
inline M8 operator&(M8 a, M8 b) {
  return {_mm256_and_ps(a.v, b.v)};
}
inline M8 operator|(M8 a, M8 b) {
  return {_mm256_or_ps(a.v, b.v)};
}
inline M8 andnot(M8 a, M8 b) {  // a & !b
  return {_mm256_andnot_ps(b.v, a.v)};
}
inline bool andnot(bool a, bool b) {
  return a && !b;
}

// yes where m, else no.
inline F8 select(M8 m, F8 yes, F8 no) {
  return {_mm256_blendv_ps(no.v, yes.v, m.v)};
}
inline float select(bool m, float yes, float no) {
  return m ? yes : no;
}
// a where m, else 0 (the float: +0).
inline F8 keep(M8 m, F8 a) {
  return {_mm256_and_ps(m.v, a.v)};
}
inline float keep(bool m, float a) {
  return m ? a : 0.0f;
}
inline F8 sqrt(F8 a) {
  return {_mm256_sqrt_ps(a.v)};
}
inline float sqrt(float a) {
  return std::sqrt(a);
}
inline F8 abs(F8 a) {
  return {_mm256_and_ps(a.v, _mm256_castsi256_ps(_mm256_set1_epi32(0x7FFFFFFF)))};
}
inline float abs(float a) {
  return std::fabs(a);
}
// std::max's rule, a < b ? b : a (not maxps's NaN rule).
inline F8 max_std(F8 a, F8 b) {
  return {_mm256_blendv_ps(a.v, b.v, _mm256_cmp_ps(a.v, b.v, _CMP_LT_OQ))};
}
inline float max_std(float a, float b) {
  return a < b ? b : a;
}
// std::min's rule, b < a ? b : a.
inline F8 min_std(F8 a, F8 b) {
  return {_mm256_blendv_ps(a.v, b.v, _mm256_cmp_ps(b.v, a.v, _CMP_LT_OQ))};
}
inline float min_std(float a, float b) {
  return b < a ? b : a;
}
inline bool any(M8 m) {
  return !_mm256_testz_ps(m.v, m.v);
}
inline bool any(bool m) {
  return m;
}
inline bool none(M8 m) {
  return _mm256_testz_ps(m.v, m.v);
}
inline bool none(bool m) {
  return !m;
}
inline bool all(M8 m) {
  return _mm256_movemask_ps(m.v) == 0xFF;
}
inline bool all(bool m) {
  return m;
}
// Bit i set where lane i is true.
inline unsigned bits_of(M8 m) {
  return unsigned(_mm256_movemask_ps(m.v));
}
inline unsigned bits_of(bool m) {
  return m ? 1u : 0u;
}
// The lanes whose bit is set in the low 8 bits of `bits` (lanes_x8.hpp's lanes_of_bits).
inline M8 mask_of_bits(unsigned bits) {
  return {_mm256_castsi256_ps(lanes_of_bits(bits))};
}

template <class T>
struct LaneTraits;
template <>
struct LaneTraits<float> {
  using Mask = bool;
  static constexpr int width = 1;
};
template <>
struct LaneTraits<F8> {
  using Mask = M8;
  static constexpr int width = 8;
};
template <class T>
using Mask = typename LaneTraits<T>::Mask;
// Every lane true.
template <class T>
inline Mask<T> all_lanes() {
  return T(0.0f) == T(0.0f);
}

// A 3-vector of lanes: Vec3<float> is glm::vec3 itself (the float code is glm code, with glm's
// operations and the FMAs GCC forms of them), Vec3<F8> is Lanes3<F8>, glm's component-wise
// operations in glm's order on 8 lanes.
template <class T>
struct Lanes3 {
  T x, y, z;
  Lanes3() = default;
  Lanes3(T a, T b, T c) : x(a), y(b), z(c) {}
  explicit Lanes3(T s) : x(s), y(s), z(s) {}
  explicit Lanes3(const glm::vec3& g) : x(g.x), y(g.y), z(g.z) {}  // splat into every lane
  T& operator[](int c) { return c == 0 ? x : (c == 1 ? y : z); }
  const T& operator[](int c) const { return c == 0 ? x : (c == 1 ? y : z); }
};
template <class T>
struct Vec3Of {
  using type = Lanes3<T>;
};
template <>
struct Vec3Of<float> {
  using type = glm::vec3;
};
template <class T>
using Vec3 = typename Vec3Of<T>::type;

template <class T>
inline Lanes3<T> operator+(const Lanes3<T>& a, const Lanes3<T>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class T>
inline Lanes3<T> operator-(const Lanes3<T>& a, const Lanes3<T>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class T>
inline Lanes3<T> operator*(const Lanes3<T>& a, const Lanes3<T>& b) {
  return {a.x * b.x, a.y * b.y, a.z * b.z};
}
template <class T>
inline Lanes3<T> operator*(T s, const Lanes3<T>& a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <class T>
inline Lanes3<T> operator*(const Lanes3<T>& a, T s) {
  return {a.x * s, a.y * s, a.z * s};
}
template <class T>
inline Lanes3<T> operator/(const Lanes3<T>& a, T s) {
  return {a.x / s, a.y / s, a.z / s};
}
// glm::dot's order: (x·x' + y·y') + z·z'.
inline F8 dot(const Lanes3<F8>& a, const Lanes3<F8>& b) {
  return (a.x * b.x + a.y * b.y) + a.z * b.z;
}
inline float dot(const glm::vec3& a, const glm::vec3& b) {
  return glm::dot(a, b);
}
template <class T, class M>
inline Lanes3<T> select(M m, const Lanes3<T>& yes, const Lanes3<T>& no) {
  return {select(m, yes.x, no.x), select(m, yes.y, no.y), select(m, yes.z, no.z)};
}
inline glm::vec3 select(bool m, const glm::vec3& yes, const glm::vec3& no) {
  return m ? yes : no;
}
template <class T, class M>
inline Lanes3<T> keep(M m, const Lanes3<T>& a) {
  return {keep(m, a.x), keep(m, a.y), keep(m, a.z)};
}
inline glm::vec3 keep(bool m, const glm::vec3& a) {
  return m ? a : glm::vec3(0.0f);
}

// Lanes of structure-of-arrays storage: a[c][0..8) for c = x, y, z.
inline Lanes3<F8> load3(const float (&a)[3][8]) {
  return {F8::load(a[0]), F8::load(a[1]), F8::load(a[2])};
}
inline void store3(const Lanes3<F8>& v, float (&a)[3][8]) {
  v.x.store(a[0]), v.y.store(a[1]), v.z.store(a[2]);
}

}  // namespace pano
