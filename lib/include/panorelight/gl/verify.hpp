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
//   cpca:   (the modern path on a CPCA model, gl/cpca_gl.hpp) float GL against the CPU's float
//           relight of the same decoded model, so 1e−3·peak as for modern, plus, for frames
//           that read the function textures through GL_LINEAR (point lights; directional with
//           --cpca-directional lookup), the bound on 8-bit sub-texel filter weights (OpenGL
//           only requires 8 bits, as the seed path's filter_error assumes; real GPUs use 8;
//           llvmpipe filters float textures with float weights, so it stays at float rounding).
//           Every function of a pixel is sampled at the same (s, t) in layers of one texture,
//           so with the same (perturbed) weights: the GL value is the filtered pixel response
//           g_p(l) = Σ_{j<t} w_j(p) B_{c(p),j}(l) + B_{c(p),t}(l) over the 2×2 texels around
//           L(p), and a weight off by at most 1/256 per axis moves it by at most
//             e(p) = (max(|g10 − g00|, |g11 − g01|) + max(|g01 − g00|, |g11 − g10|)) / 256
//           (gij: texel (i0+i, j0+j) of grid_interp.hpp's bilinear footprint). Then
//             tol = max_p s(p) · max_c |a'_c(p)| · e(p) + 1e−3·peak
//           with s(p) = intensity·max colour (directional) or max colour · scale_toward(L(p))
//           (point, hit pixels; miss pixels are exact zeros). The float (s, t) of the shader is
//           within ~1e−5 texel of the CPU's double one away from the poles, far inside 1/256.
//           Directional frames from the CPU-interpolated buffer (the default) do no filtering:
//           1e−3·peak. The u8 pack's SRGB8 colour is used only when this GL's sRGB decode is
//           within 1e−4 of srgb_to_linear (relative, measured at upload), inside 1e−3·peak.
//           Not covered: a point light's direction within ~1e−6 rad of the poles ±Z, where the
//           float φ of L = S − P (GL) and its double φ (CPU) may differ arbitrarily; the taps
//           then lie on the first or last ring and the bound above does not hold (no pixel of
//           the attic or the tests comes near it).
//   nearfield: (point lights of the near-field model, gl/nearfield_gl.hpp) 1e−3·peak per pixel
//           as for modern, except at most NEARFIELD_ALLOWED pixels: those whose shadow test
//           (a texel index, a tangent-plane or depth comparison) falls the other way under the
//           GPU's rounding of one operation; their error is up to the pixel's whole direct
//           value, so they are counted, not bounded. Allowed: 1e−3 of the frame's pixels plus
//           the frame's RMSE over every pixel ≤ 1e−3·peak.
//   traced: (the traced path, gl/traced_gl.hpp: direct light with shadow maps of the occluder
//           proxy, the CPU's with Embree rays against it) every pixel within the indirect
//           part's tolerance as for vis (cpca_frame_tolerance of the indirect model, or
//           1e−3·peak; near-field point lights 1e−3·peak), except at most
//           ⌈kTracedEdgeFraction · pixels⌉ of the frame: shadow-edge pixels, where a texel of
//           the map (kSunMapSize² over the fitted extent, kCubeMapSize² a face) and a ray
//           decide differently, and sub-texel occluders; their error is up to the pixel's
//           whole direct value, so they are counted, not bounded. kTracedEdgeFraction = 0.6%:
//           measured on the attic's and the courtyard's held-out lights (docs/DESIGN.md), at
//           most 0.27% of a frame for a sun (courtyard) and 0.36% for a point light (attic),
//           so 1.7x margin; the same sun turned by 0.5° moves a shadow over 1.27% of
//           test_gl_traced's frame (its exact sun: 0.13%), which fails.
#pragma once
#include <string>
#include <vector>

#include "panorelight/fit/cpca.hpp"
#include "panorelight/gl/relighter.hpp"
#include "panorelight/gl/seed_inputs.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/lights.hpp"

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

// The near-field check above: `frame` (the whole comparison, with tolerance 1e−3·peak),
// the pixels over it, how many were allowed, and whether the frame passes.
struct NearFieldCheck {
  FrameCheck frame;
  size_t over = 0, pixels = 0, allowed = 0;
  bool ok = false;
};
NearFieldCheck nearfield_frame_check(const Image& frame, const Image& ref,
                                     const std::string& ref_file);

// The traced check above: pixels over `tolerance` counted, allowed ⌈kTracedEdgeFraction ·
// pixels⌉ (the same fields as the near-field check's).
inline constexpr double kTracedEdgeFraction = 0.006;
NearFieldCheck traced_frame_check(const Image& frame, const Image& ref, double tolerance,
                                  const std::string& ref_file);

// The absolute tolerance of a frame of `light` on `path` against a reference whose peak is
// `peak` (formulas above). `seed`/`cubes`/`points` are needed for the seed path (points for
// point lights).
double frame_tolerance(RenderPath path, const Light& light, double peak, const SeedMaps* seed,
                       const SeedCubes* cubes, const Image* points);

// The cpca tolerance above; `filters`: whether the frame looked up the function textures
// (CpcaPass::filters); `points` needed for point lights.
double cpca_frame_tolerance(const CpcaModel& m, const Light& light, double peak, bool filters,
                            const Image* points);

// Peak of |value| over the first three channels.
double image_peak(const Image& img);

// DIR/NNNN.exr for light i.
std::string verify_reference_path(const std::string& dir, size_t i);

}  // namespace pano::gl
