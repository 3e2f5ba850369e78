// panorelight — the OpenGL relighter: both render paths of pano-glview into an RGBA32F
// framebuffer of the panorama's size (gl/glutil.hpp orientation: framebuffer row y = image
// row y). Needs a current GL 4.5 core context.
//
// Formulas are relight.hpp's (the CPU reference), per pixel p:
//   directional from unit L0:  I_c = Σ_{i<k} C_ic Y_i(L0) colour_c intensity
//   point at S:                L = S − P(p), I_c = Σ C_ic Y_i(L/|L|) colour_c scale_at(|L|);
//                              0 where A(p) = 0 (miss) or |L| ≤ 1e−6
//   + emissive_c(p), added once per frame.
// `modern`: float SH maps in one GL_TEXTURE_2D_ARRAY (RGB32F, layer i = coefficient i), one
//   pass over a full-screen triangle; directional Y_i(L0) computed on the CPU in double and
//   passed as uniforms; point lights evaluate Y_i per pixel in GLSL (sh_glsl.hpp) from the
//   intersection map (RGBA32F texture P.X P.Y P.Z A).
// `seed`: the seed's register-combiner passes: one pass per coefficient, additive blending
//   (ONE, ONE) into the float target, each pass reading coefficient i's RGB8 texture and
//   applying its scale/bias (C = bias + scale·t), and the Y_i cube-map (R8 + scale/bias, or
//   R32F) looked up — bilinear, seamless — at L0 (directional) or normalize(S − P(p)) (point).
//   The emissive pass comes first and overwrites (no clear needed).
// `cpca`: a CPCA model (cpca.hpp) instead of SH maps, on the modern path only (gl/cpca_gl.hpp:
//   one pass, the functions as filtered light-direction textures); the seed path is SH's.
// Environment (render_environment, modern path): SH I_c = Σ_i C_ic w_ic + emissive_c with
//   w = E_ic/π · intensity (the environment's SH projection, envmap.hpp env_weights) as
//   uniforms; CPCA from cpca_env_weights (gl/cpca_gl.hpp).
// `vis`: a vis model (relight/vis_model.hpp), modern path only: the indirect model's CpcaPass
//   (with the emissive; the emissive alone without one), then the direct light added on top
//   (gl/vis_gl.hpp). Environment weights: the indirect model's cpca_env_weights followed by
//   VisPass::environment_lights' N·3 values.
// `traced`: a traced model (RelightInputs::vis with direct.traced and its proxy), modern path
//   only: as vis, with the direct light from gl/traced_gl.hpp (shadow maps of the occluder
//   proxy); point lights with a near-field model: its bounces (direct term off) + the traced
//   direct light. Environments: Error BadInput (environment_weights, render_environment).
// Point lights with a near-field model (RelightInputs::nearfield, modern path): its compute
//   passes (gl/nearfield_gl.hpp) write light + emissive, as pano-relight's default point model.
// `k_used` ≤ k renders with the first k_used coefficients (CPCA: terms) (the window's k key).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "panorelight/fit/basis.hpp"
#include "panorelight/fit/shmap.hpp"
#include "panorelight/gl/cpca_gl.hpp"
#include "panorelight/gl/glutil.hpp"
#include "panorelight/gl/nearfield_gl.hpp"
#include "panorelight/gl/seed_inputs.hpp"
#include "panorelight/gl/traced_gl.hpp"
#include "panorelight/gl/vis_gl.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/envmap.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/relight/point_model.hpp"
#include "panorelight/relight/vis_model.hpp"

namespace pano::gl {

enum class RenderPath { Seed, Modern };
RenderPath parse_render_path(const std::string& s);  // "seed" | "modern"; throws Error Usage
std::string render_path_name(RenderPath p);

struct RelightInputs {
  const ShMaps* maps = nullptr;      // float maps (modern path; size, k and emissive for both)
  const Image* points = nullptr;     // intersection map, needed for point lights
  const SeedMaps* seed = nullptr;    // seed path
  const SeedCubes* cubes = nullptr;  // seed path
  const CpcaModel* cpca = nullptr;   // a CPCA model instead of `maps` (modern path)
  CpcaGlOptions cpca_options;        // also the vis model's indirect pass
  const VisModel* vis = nullptr;     // a vis model instead of `maps` (modern path)
  // The near-field point-light model (pointlight.hpp): the modern path's point and spot lights
  // (gl/nearfield_gl.hpp) instead of the basis's tile at L = S − P. Must outlive the Relighter.
  const PointLightRelighter* nearfield = nullptr;
};

class Relighter {
 public:
  // Uploads what each path needs (modern when maps has coefficients, seed when seed and
  // cubes are given). Throws Error BadInput on size/k mismatches, IO on GL failures.
  explicit Relighter(const RelightInputs& in);
  ~Relighter();
  Relighter(const Relighter&) = delete;
  Relighter& operator=(const Relighter&) = delete;

  int width() const;
  int height() const;
  int k() const;  // SH: k; CPCA: terms per pixel; vis: the indirect's terms (or 0)
  Basis basis() const;
  CpcaPass* cpca() const;          // the CPCA pass, null for SH and vis
  VisPass* vis() const;            // the vis model's direct pass, null for SH, CPCA and traced
  TracedPass* traced() const;      // the traced model's direct pass (shadow maps), or null
  CpcaPass* vis_indirect() const;  // the vis or traced model's indirect pass, null without one
  bool has_path(RenderPath p) const;
  bool has_points() const;
  // The model the modern path relights point lights with: Nearfield or Seed (the basis's
  // tile at L = S − P; the seed path always uses that).
  PointModel point_model(RenderPath path) const;
  NearFieldPass* nearfield() const;  // null without a near-field model
  // Renders one frame into the target (not waiting for it). Throws Error BadInput for a point
  // light without an intersection map, Usage for a path that was not uploaded.
  void render(RenderPath path, const Light& light, int k_used = 0);
  // An environment's weights for this model, computed once on the CPU as the CPU relighter
  // does (SH: env_weights(project_env(env, k)) · intensity, envmap.hpp; CPCA:
  // cpca_env_weights). The model (RelightInputs' maps or cpca) must outlive the Relighter.
  std::vector<float> environment_weights(const EnvImage& env, double intensity) const;
  // Renders an environment frame from its weights: modern path only (the seed's passes are
  // per light; Error Usage for seed). SH: Σ_i C_i(p) w_i + emissive; CPCA:
  // CpcaPass::draw_environment.
  void render_environment(RenderPath path, const std::vector<float>& weights, int k_used = 0);
  // Renders every light and then the environment (its weights; null: none) summed into one
  // frame, as pano-relight --sum: each frame rendered as above, the emissive with the first only,
  // added in a second float target (GL_FUNC_ADD, ONE, ONE) and copied back. Throws as render.
  void render_sum(RenderPath path, const std::vector<Light>& lights,
                  const std::vector<float>* env_weights);
  // Seconds per environment frame (modern path), as time_frames.
  double time_environment(const std::vector<float>& weights, int frames);
  // Reads the last frame back (R G B, image order).
  Image read_frame() const;
  // The target's colour texture (RGBA32F), e.g. for a window to display.
  GLuint frame_texture() const;
  // Renders `frames` frames of `light` and returns seconds per frame (glFinish before and
  // after; the clock runs between them).
  double time_frames(RenderPath path, const Light& light, int frames);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pano::gl
