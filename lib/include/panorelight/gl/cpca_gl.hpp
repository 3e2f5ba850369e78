// panorelight — the GL relighter's CPCA path (cpca.hpp's model, relighter.hpp's frame): one
// pass over a full-screen triangle computing, per pixel p of cluster c = c(p),
//   I(p) = a'(p) · ( Σ_{j<t} w_j(p) B_{c,j}(L) + B_{c,t}(L) ) · colour · scale + emissive(p)
// exactly as cpca_relight.cpp does on the CPU (model.hpp: directional scale = intensity; point
// L = S − P(p), scale = Light::scale_toward(L, |L|), 0 on miss pixels A = 0 or |L| ≤ 1e−6).
//
// Textures (uploaded once; every format is exact for the values CpcaModel holds):
//   cluster ids    R16UI, texelFetch.
//   coefficients   GL_TEXTURE_2D_ARRAY, layer i = terms 4i .. 4i+3 (unused channels 0): RGBA8 /
//                  RGBA16 (unorm, = q/Q as the pack stores them) for u8 / u16 packs, RGBA16F
//                  for half packs, RGBA32F for a float fit.
//   colour a'      u8 pack: GL_SRGB8 of colour.png's bytes times colour_scale, so the sampler
//                  does the sRGB decode — used only when this GL's decode of all 256 codes
//                  agrees with image.hpp's srgb_to_linear within 1e−4 (relative, measured at
//                  upload: CpcaGlLayout::srgb_decode_error), else RGB32F; u16 pack: RGB16
//                  (linear q/Q) times colour_scale; otherwise RGB32F.
//   functions      B_{c,j} as n_φ × n_θ light-direction images (grid_interp.hpp: row = ring,
//                  column = light in the ring), GL_LINEAR, GL_REPEAT in s, GL_CLAMP_TO_EDGE in
//                  t, one GL_TEXTURE_2D_ARRAY: R32F layer c·(t+1) + j ("single") when
//                  C·(t+1) ≤ GL_MAX_ARRAY_TEXTURE_LAYERS, else ("packed") 4 functions per
//                  RGBA32F layer, layer c·⌈(t+1)/4⌉ + j/4, channel j%4. Then GL_LINEAR at
//                  (s, t) = (φ/2π, θ/π) is grid_interp.hpp's bilinear rule (hemi-latlong:
//                  t = θ'/π, θ' = acos(2cosθ − 1), evaluated as 2·atan(√(1−z), √z) with
//                  1 − z = (x² + y²)/(1 + z), stable near the zenith; z < 0: t = 1).
// Environment: the CPU computes cpca_env_weights once per environment (cpca.hpp); the pass
//   reads C·(t+1)·3 floats from a second storage buffer, t + 1 multiply-adds per channel.
// Light directions in the shader: φ = atan(y, x) (0 when x = y = 0, as atan2 gives on the
// CPU), θ = atan(|(x, y)|, z); GL_REPEAT makes φ in (−π, π] the same as [0, 2π).
//
// Directional light (CpcaDirectional):
//   Buffer (default): the C·(t+1) values B_{c,j}(L0) interpolated on the CPU once per frame
//     with GridInterpolator (the CPU relighter's own code and order) into a shader storage
//     buffer; per pixel t + 1 reads and multiply-adds. No texture filtering: the frame agrees
//     with the CPU to float rounding.
//   Lookup: the function textures sampled at L0's (s, t) (computed in double with
//     GridInterpolator::ring_coords), t + 1 filtered lookups per pixel, as a point light does.
// Point light: per pixel the (s, t) of L(p) and t + 1 (single) or ⌈(t+1)/4⌉ (packed) filtered
//   lookups.
// `terms_used` ≤ t renders with the first terms_used coefficients (the window's k keys).
#pragma once
#include <epoxy/gl.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "panorelight/fit/cpca.hpp"
#include "panorelight/math/lights.hpp"

namespace pano::gl {

enum class CpcaDirectional { Buffer, Lookup };
enum class CpcaFunctionLayout { Auto, Single, Packed };
CpcaDirectional parse_cpca_directional(const std::string& s);  // "buffer" | "lookup"
std::string cpca_directional_name(CpcaDirectional d);
CpcaFunctionLayout parse_cpca_layout(const std::string& s);  // "auto" | "single" | "packed"
std::string cpca_layout_name(CpcaFunctionLayout l);

struct CpcaGlOptions {
  CpcaDirectional directional = CpcaDirectional::Buffer;
  // Auto: single R32F layers when they fit under the layer limit, else packed.
  CpcaFunctionLayout layout = CpcaFunctionLayout::Auto;
  int max_layers = 0;       // 0 = GL_MAX_ARRAY_TEXTURE_LAYERS (a smaller cap tests the fallback)
  bool srgb_colour = true;  // u8 packs: GL_SRGB8 colour when the decode check passes
};

// What the upload chose, for reports and the bench line.
struct CpcaGlLayout {
  std::string coeff_format, colour_format, function_format;  // "RGBA8", "SRGB8", "R32F" ...
  bool packed = false;                                       // 4 functions per layer
  int function_layers = 0;                                   // layers of the function array
  int max_layers = 0;                                        // the limit it was held to
  double srgb_decode_error = -1;                             // measured (SRGB8 tried), else −1
  uint64_t texture_bytes = 0;  // bytes of every texture the pass uploaded
};

class CpcaPass {
 public:
  // Uploads the model (throws Error BadInput for a model the pass cannot hold, IO on GL
  // failures). Needs a current GL 4.5 core context.
  CpcaPass(const CpcaModel& m, const CpcaGlOptions& o);
  ~CpcaPass();
  CpcaPass(const CpcaPass&) = delete;
  CpcaPass& operator=(const CpcaPass&) = delete;

  // Draws one frame into the bound framebuffer (viewport set by the caller). `points` (RGBA32F
  // P.X P.Y P.Z A, 0 for directional only) and `emissive` (RGB) are texture names.
  void draw(const Light& light, GLuint points, GLuint emissive, int terms_used = 0);
  // Draws an environment from its weights (cpca.hpp cpca_env_weights: C·(t+1)·3 floats, per
  // cluster, function and channel): a'(p)·(E_{c,t} + Σ_j w_j E_{c,j}) + emissive, in the CPU
  // relighter's order; no texture lookups.
  void draw_environment(const std::vector<float>& E, GLuint emissive, int terms_used = 0);
  const CpcaGlLayout& layout() const;
  int terms() const;
  CpcaDirectional directional() const;
  void set_directional(CpcaDirectional d);
  // Whether frames of `light` read the function textures through GL_LINEAR filtering.
  bool filters(const Light& light) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// This GL's decode of the 256 SRGB8 codes (texelFetch into a float target) against image.hpp's
// srgb_to_linear(q/255): the largest error relative to max(value, decode of code 1); the
// largest absolute error in *max_abs. Needs a current context.
double srgb8_decode_error(double* max_abs = nullptr);

}  // namespace pano::gl
