// panorelight — CPU relighting of SH maps (DESIGN.md "Tile / SH coefficient meaning").
//
//   directional light from unit L0:  I_c(p) = Σ_i C_ic(p) · Y_i(L0) · colour_c · intensity
//   point light at S:                L(p) = S − P(p) (P from the intersection map),
//                                    I_c(p) = Σ_i C_ic(p) · Y_i(L(p)/|L(p)|) · colour_c ·
//                                             Light::scale_toward(L(p), |L(p)|)
//                                             (falloff, range window, spot cone: lights.hpp)
//                                    pixels with A = 0 (miss) or |L(p)| ≤ 1e-6 give 0
//   environment radiance E(ω):       I_c(p) = (1/π) Σ_i C_ic(p) · E_ic, E_ic = ∫ E_c Y_i dω
//                                    (envmap.hpp); the 1/π because T_p is defined per unit
//                                    directional light of irradiance π.
// Emissive is added once per output image (RelightAccum::to_image), never per light.
// SH conventions are sh.hpp's; light conventions lights.hpp's.
//
// Fast path: the maps are re-laid out in blocks of 8 pixels (BlockedShMaps: for each block,
// for each coefficient i and channel c, 8 consecutive pixel values), so one relight is a
// single sequential stream of the maps with AVX2 FMAs over 8 pixels; threads over fixed
// blocks of pixels (parallel.hpp), no per-pixel allocation. Every pixel is computed by the
// same instruction sequence whatever the thread count, so results are bit-identical at any
// --threads. Point lights evaluate Y_i(L(p)) per pixel with sh_eval_fast8, a float
// evaluator by the Cartesian recurrences (no trig), 8 pixels at a time.
#pragma once
#include <glm/vec3.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "panorelight/fit/shmap.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/lights.hpp"

namespace pano {

constexpr int kLanes = 8;  // pixels per block (one AVX2 register of floats)

// SH maps in 8-pixel blocks: data[((b·k + i)·3 + c)·8 + lane], pixel p = b·8 + lane
// (p = y·W + x); pixels past W·H are zero padding.
struct BlockedShMaps {
  int width = 0, height = 0, k = 0;
  size_t blocks = 0;
  std::vector<float> data;
  size_t npixels() const { return size_t(width) * size_t(height); }
  size_t bytes() const { return data.size() * sizeof(float); }
};
BlockedShMaps block_shmaps(const ShMaps& maps);

// 8-bit maps in the same blocked order, decoded as C_ic = bias_ic + scale_ic · q / 255 (the
// pack helper's per-map scale and bias). Read as bytes by the fast path.
struct BlockedShMapsU8 {
  int width = 0, height = 0, k = 0;
  size_t blocks = 0;
  std::vector<uint8_t> q;
  std::vector<float> scale, bias;  // k·3, index i·3 + c
  size_t bytes() const { return q.size(); }
};
// Quantises float maps with per-map scale = max − min and bias = min (round to nearest).
BlockedShMapsU8 quantise_u8(const ShMaps& maps);

// The intersection map (points.exr: P.X P.Y P.Z A) in 8-pixel blocks:
// data[(b·4 + j)·8 + lane], j = 0..3 for x, y, z, a (a is 1 for hit, 0 for miss).
struct PointMap {
  int width = 0, height = 0;
  size_t blocks = 0;
  std::vector<float> data;
};
// Throws Error BadInput naming `file` on a missing channel or non-finite hit point.
PointMap block_points(const Image& points, const std::string& file);

// Accumulated relit RGB in 8-pixel blocks: v[(b·3 + c)·8 + lane].
struct RelightAccum {
  int width = 0, height = 0;
  size_t blocks = 0;
  std::vector<float> v;
  RelightAccum() = default;
  RelightAccum(int w, int h);
  void clear();
  // R G B image: accumulated value + emissive (W·H·3 interleaved, or empty for none),
  // negatives clamped to 0 when `clamp`.
  Image to_image(const std::vector<float>& emissive, bool clamp) const;
};

// Per-coefficient, per-channel weights w[i·3 + c] such that I_c = Σ_i C_ic w_ic:
// Y_i(L0)·colour_c·intensity (Y_i in double, rounded to float once).
std::vector<float> directional_weights(const Light& light, int k);

// acc += Σ_i C_ic w_ic for every pixel (w has k·3 entries). Sizes must agree (throws
// std::invalid_argument otherwise: an internal error).
void relight_weights(const BlockedShMaps& maps, const float* w, RelightAccum& acc);
void relight_weights(const BlockedShMapsU8& maps, const float* w, RelightAccum& acc);
// acc += the point light's image (formula above).
void relight_point(const BlockedShMaps& maps, const PointMap& points, const Light& light,
                   RelightAccum& acc);

// Float SH evaluators by the Cartesian recurrences (no trig): with C_m + i·S_m = (x + iy)^m,
// Y_lm = √2·K_lm·Q_l^m(z)·C_m (m > 0), √2·K_l|m|·Q_l^|m|(z)·S_|m| (m < 0), K_l0·Q_l^0(z), where
// Q_m^m = (−1)^m (2m−1)!!, Q_{m+1}^m = (2m+1) z Q_m^m,
// Q_l^m = ((2l−1) z Q_{l−1}^m − (l+m−1) Q_{l−2}^m)/(l−m). Same values as sh_eval (sh.hpp) to
// float rounding (checked to 1e-5). d must be unit length (not normalised here). k ≤ 64.
void sh_eval_fast(const glm::vec3& d, int k, float* out);
// 8 directions (x[j], y[j], z[j]), unit; out[i·8 + j] = Y_i of direction j. AVX2.
void sh_eval_fast8(const float* x, const float* y, const float* z, int k, float* out);

}  // namespace pano
