// panorelight — the real SH basis in GLSL, for the modern GL path.
//
// Same convention as sh.hpp (orthonormal, Condon–Shortley phase, i = l(l+1)+m, polar axis
// world +Z, evaluated on (x, y, z) as given after normalisation), in the Cartesian
// polynomial form (no trigonometry):
//   C_m = Re (x + iy)^m = cos(mφ) sin^mθ,  S_m = Im (x + iy)^m = sin(mφ) sin^mθ
//       by C_m = x C_{m−1} − y S_{m−1}, S_m = x S_{m−1} + y C_{m−1};
//   Q_l^m(z) = P_l^m(z) / sin^mθ, a polynomial in z (Condon–Shortley phase included):
//       Q_m^m = (−1)^m (2m−1)!!, Q_{m+1}^m = (2m+1) z Q_m^m,
//       Q_l^m = ((2l−1) z Q_{l−1}^m − (l+m−1) Q_{l−2}^m) / (l−m);
//   Y_l0 = K_l0 Q_l^0, Y_lm = √2 K_lm Q_l^m C_m (m > 0), Y_l,−m = √2 K_lm Q_l^m S_m.
// The constants √2·K_lm are computed in double on the CPU and inlined.
#pragma once
#include <glm/vec3.hpp>

#include <string>
#include <vector>

namespace pano::gl {

// GLSL (no #version line; version-neutral, GLSL 4.50 core and ES 3.00) defining `const int SH_K =
// k;` and `void sh_eval(vec3 d, out float Y[SH_K])`. k in 1..64.
std::string sh_glsl(int k);

// Evaluates Y_0..Y_{k−1} on the GPU at each direction by rendering a dirs.size() × k float
// framebuffer (column = direction, row = coefficient). Returns [d·k + i]. Needs a current
// context.
std::vector<float> gpu_sh_eval(const std::vector<glm::vec3>& dirs, int k);

}  // namespace pano::gl
