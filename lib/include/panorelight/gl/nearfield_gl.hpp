// panorelight — the near-field point-light model (relight/pointlight.hpp) in OpenGL compute
// shaders: pano-glview's point and spot lights when the model folder has pointlight.bin, the
// same relight as pano-relight's default, step for step:
//
//   1. shadow cube: every occluder of PointLightRelighter::occluders() (panorama quads and
//      patches in the order of their ids, then hidden cache samples) stamps its conservative
//      footprint box on each cube face, as shadow_cube.cpp's footprint() and sphere_footprint()
//      do. Two passes keep the CPU's winner per texel (the first nearest record): atomicMin of
//      the distance's bits (positive floats order as their bits), then atomicMin of the id
//      among the records at that distance (ids grow with record order: pixel indices, then
//      kSampleBit | sample).
//   2. cache: per cell, the mean of its light samples' scale·(N·L)·vis, summed in sample order
//      → B₀ = ρ · colour · mean;
//   3. the bake's operators (indirect_operator.hpp) as CSR products, one row per invocation in
//      entry order: the bounces (B_{n+1} = ρ·T·B_n, summed), the final gather, the à-trous
//      levels;
//   4. per pixel: direct = brdf_cos (shading.hpp, ported) · colour · scale · vis, + ρ_d ·
//      Σ W·gathered, + emissive, written into the relighter's RGBA32F target.
// The light, BRDF and shadow tests are the shared snippets (gl/light_glsl.hpp, brdf_glsl.hpp,
// visibility_glsl.hpp's shadow cube).
//
// Agreement with the CPU: the sums run in the same order; the GPU may round single operations
// differently (fused multiply-adds, division), which moves values by a few ulps and, at a
// texel's or a test's exact boundary, can flip one pixel's shadow decision. pano-glview
// --verify states how many pixels may do that (gl/verify.hpp nearfield_frame_check).
// Needs GL 4.3 compute shaders (GL 4.5 core is what the context asks for).
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>

#include "panorelight/gl/glutil.hpp"
#include "panorelight/math/lights.hpp"

namespace pano {
class PointLightRelighter;
}

namespace pano::gl {

class TracedPass;

class NearFieldPass {
 public:
  // Uploads the model's arrays, the occluders and the operators. `cpu` must outlive the pass.
  // Throws Error IO when a buffer exceeds the GL implementation's storage-block limit.
  explicit NearFieldPass(const PointLightRelighter& cpu);
  ~NearFieldPass();
  NearFieldPass(const NearFieldPass&) = delete;
  NearFieldPass& operator=(const NearFieldPass&) = delete;

  // Writes the point or spot light's relit panorama + emissive into `target` (an RGBA32F
  // texture of the panorama's size, bound as an image). `direct` false: the bounces and the
  // emissive only, as PointLightRelighter::add(..., direct = false) (a traced model's point
  // lights, whose direct light gl/traced_gl.hpp adds). `proxy` (with direct false): the cache
  // samples' visibility from the traced pass's map of the occluder proxy instead of the shadow
  // cube, as PointLightRelighter::add_indirect traces it (the map is then the direct light's
  // too). Throws std::invalid_argument for a directional light, or a proxy with direct light.
  void draw(const Light& light, GLuint target, GLuint emissive, bool direct = true,
            TracedPass* proxy = nullptr);
  uint64_t buffer_bytes() const;  // every buffer the pass holds on the GPU
  nlohmann::ordered_json describe() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pano::gl
