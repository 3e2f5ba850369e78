// panorelight — environment lighting: SH projection of an equirectangular radiance map.
//
// Mapping: the environment image uses panorama.hpp's equirect formula exactly (the same
// code, PanoramaSpec{Equirect, W, H}.pixel_direction): pixel (x, y) has azimuth
// φ = 2π(x + 0.5)/W − π, elevation e = π/2 − π(y + 0.5)/H, and sees the world direction
// ω = (sin φ cos e, sin e, −cos φ cos e): +Y up, the image centre looks down world −Z. Its
// value is the radiance E(ω) arriving from ω (linear Rec.709, channels R G B).
// Projection: E_ic = ∫ E_c(ω) Y_i(ω) dω ≈ Σ_pixels E_c(x, y) Y_i(ω(x, y)) ΔΩ(y), with the
// exact pixel solid angle ΔΩ(y) = (2π/W)(sin e_top − sin e_bottom) (Σ ΔΩ = 4π) and Y_i at the
// pixel centre (sh.hpp, double precision, summed row by row in a fixed order).
// Relight: I_c(p) = (1/π) Σ_i C_ic(p) E_ic (relight.hpp) — T_p is per unit directional light
// of irradiance π, so a constant environment E = 1 gives a white Lambertian surface 1.
#pragma once
#include <string>
#include <vector>

#include "panorelight/image.hpp"

namespace pano {

struct EnvCoeffs {
  int k = 0;
  std::vector<double> e;  // k·3, e[i·3 + c] = E_ic
  int width = 0, height = 0;
  std::string file, hash;
};

// Exact solid angle of a pixel in row y of a W×H equirect image.
double equirect_pixel_solid_angle(int y, int width, int height);

// Projects an equirect environment (first three channels R G B, or one channel replicated)
// onto Y_0..Y_{k−1}. Throws Error BadInput naming `file` on non-finite or negative radiance.
EnvCoeffs project_env(const Image& env, int k, const std::string& file);
// Reads and projects ENV.exr (Error IO/BadInput naming the file).
EnvCoeffs load_env(const std::string& path, int k);

// Relight weights w[i·3 + c] = E_ic / π (float), for relight_weights (relight.hpp).
std::vector<float> env_weights(const EnvCoeffs& env);

}  // namespace pano
