// The real SH basis in GLSL (gl/sh_glsl.hpp).
#include "panorelight/gl/sh_glsl.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "panorelight/core/error.hpp"
#include "panorelight/math/sh.hpp"

namespace pano::gl {

namespace {

// √((2l+1)/(4π) (l−m)!/(l+m)!), times √2 for m ≠ 0.
double basis_norm(int l, int m) {
  int am = std::abs(m);
  double r = 1.0;
  for (int i = l - am + 1; i <= l + am; ++i) r /= double(i);
  double k = std::sqrt((2.0 * l + 1.0) / (4.0 * std::numbers::pi) * r);
  return m == 0 ? k : std::numbers::sqrt2 * k;
}

}  // namespace

std::string sh_glsl(int k) {
  if (k < 1 || k > kMaxCoeffs) throw_usage("SH coefficient count {} outside 1..{}", k, kMaxCoeffs);
  int L = 0;
  while ((L + 1) * (L + 1) < k) ++L;
  // Straight-line code with constant indices: llvmpipe (and most compilers) keep it in
  // registers, where loops over dynamically indexed arrays compile slowly and run slower.
  std::string b =
      fmt::format("const int SH_K = {};\nvoid sh_eval(vec3 d, out float Y[SH_K]) {{\n", k);
  b += "  float len = length(d);\n  d = len > 0.0 ? d / len : vec3(0.0, 0.0, 1.0);\n";
  b += "  float x = d.x, y = d.y, z = d.z;\n  float C0 = 1.0, S0 = 0.0;\n";
  for (int m = 1; m <= L; ++m)
    b += fmt::format("  float C{0} = x * C{1} - y * S{1}, S{0} = x * S{1} + y * C{1};\n", m, m - 1);
  auto lit = [](double v) { return fmt::format("{:.9e}", v); };
  double qmm = 1.0;
  for (int m = 0; m <= L; ++m) {
    if (m > 0) qmm *= -(2.0 * m - 1.0);
    for (int l = m; l <= L; ++l) {
      if (sh_index(l, -m) >= k && sh_index(l, m) >= k) continue;
      if (l == m)
        b += fmt::format("  float Q{}_{} = {};\n", l, m, lit(qmm));
      else if (l == m + 1)
        b += fmt::format("  float Q{}_{} = {} * z * Q{}_{};\n", l, m, lit(2.0 * m + 1.0), m, m);
      else
        b +=
            fmt::format("  float Q{0}_{1} = {2} * z * Q{3}_{1} - {4} * Q{5}_{1};\n", l, m,
                        lit((2.0 * l - 1.0) / (l - m)), l - 1, lit((l + m - 1.0) / (l - m)), l - 2);
    }
  }
  for (int l = 0; l <= L; ++l)
    for (int m = -l; m <= l; ++m) {
      const int i = sh_index(l, m);
      if (i >= k) continue;
      const int am = std::abs(m);
      if (m == 0)
        b += fmt::format("  Y[{}] = {} * Q{}_0;\n", i, lit(basis_norm(l, 0)), l);
      else
        b += fmt::format("  Y[{}] = {} * Q{}_{} * {}{};\n", i, lit(basis_norm(l, m)), l, am,
                         m > 0 ? "C" : "S", am);
    }
  b += "}\n";
  return b;
}

}  // namespace pano::gl
