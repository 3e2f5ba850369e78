// panorelight — verification of GL frames against the CPU relighter's images
// (pano-glview --verify DIR: DIR/NNNN.exr from pano-relight, NNNN = light index in the
// lights file, four digits, zero-based).
//
// A frame agrees with its reference when every pixel and channel satisfies
// |gl − ref| ≤ tolerance (absolute, linear units). Tolerances, per path:
//   modern: 1e−3 · peak, peak = max |ref| over the frame (float GL vs the CPU's float
//           relight; the reference EXR may be half, whose rounding is ≤ 2^−11·|ref| ≈
//           4.9e−4·peak, inside the bound). When peak = 0, 1e−6.
//   seed:   the 8-bit quantisation bound, per pixel scale s(p) = intensity·max colour ·
//           falloff(|S − P(p)|) (directional: intensity·max colour), maximised over the frame:
//             tol = s_max · Σ_i [ ΔC_i (Ymax_l + ΔY_i) + Cmax_i ΔY_i ] + 1e−3·peak
//           with ΔC_i = max_c scale_ic/510 (half an 8-bit step of the SH map), Cmax_i = max_c
//           max(|bias_ic|, |bias_ic + scale_ic|), Ymax_l = √((2l+1)/4π) (|Y_lm| ≤ it by the
//           addition theorem), ΔY_i = y_step_i + filter_error_i (seed_inputs.hpp: the cube's
//           quantisation/resampling and bilinear-filtering bounds). The 1e−3·peak term covers
//           float rounding and a half-float reference, as for modern.
#pragma once
#include <string>
#include <vector>

#include "panorelight/gl/relighter.hpp"
#include "panorelight/gl/seed_inputs.hpp"
#include "panorelight/image.hpp"
#include "panorelight/lights.hpp"

namespace pano::gl {

struct FrameCheck {
  bool ok = true;
  double tolerance = 0, max_error = 0, rmse = 0, peak = 0;
  int x = -1, y = -1, channel = -1;  // worst pixel
  float gl_value = 0, ref_value = 0;
};

// Compares `frame` to `ref` (R G B first three channels). Throws Error BadInput naming
// `ref_file` when sizes or channels differ.
FrameCheck compare_frame(const Image& frame, const Image& ref, double tolerance,
                         const std::string& ref_file);

// The absolute tolerance of a frame of `light` on `path` against a reference whose peak is
// `peak` (formulas above). `seed`/`cubes`/`points` are needed for the seed path (points for
// point lights).
double frame_tolerance(RenderPath path, const Light& light, double peak, const SeedMaps* seed,
                       const SeedCubes* cubes, const Image* points);

// Peak of |value| over the first three channels.
double image_peak(const Image& img);

// DIR/NNNN.exr for light i.
std::string verify_reference_path(const std::string& dir, size_t i);

}  // namespace pano::gl
