// panorelight — the occluder proxy (bake/occluders.hpp) as a visibility source of direct light
// (shade/visibility.hpp): shadow rays traced at relight time, with Embree, against the proxy's
// triangles, the alpha-masked ones tested as the bake's shadow rays test them (RayTracer over
// occluder_scene: a masked texel with alpha · mask < cutoff lets light through). 0 or 1 per
// receiver, the light's own position or direction exact: a sun between grid directions casts
// its own shadow, and occluders the eye does not see cast theirs.
//
// A ray starts where the bake's do (bake/ray_origin.hpp: P offset along N_g) with tnear 0; a
// directional light's tfar is +inf, a point light's |S − P|·(1 − 1e-4), as in the bake
// (bake_render.cpp). Rays of one call are a coherent packet (RTC_INTERSECT_CONTEXT_FLAG_COHERENT:
// 8 neighbouring pixels of a row toward one light). Each result depends on its ray only: the
// same bits at any thread count.
//
// Two BVHs: the opaque triangles first, then the masked ones for the lanes still lit (a ray is
// blocked by the proxy exactly when one of the two blocks it; occluder_scene's OccluderPart). A
// ray that a wall stops behind a tree no longer pays a filter call (a texture lookup) per leaf
// on the way there.
#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include "panorelight/bake/occluders.hpp"
#include "panorelight/math/lanes.hpp"

namespace pano {

class RayTracer;
struct Scene;

class ProxyShadows {
 public:
  // Builds the proxy's BVH (Embree, high quality: built once per model load). Error IO when
  // Embree fails.
  explicit ProxyShadows(const OccluderProxy& proxy);
  ~ProxyShadows();
  ProxyShadows(const ProxyShadows&) = delete;
  ProxyShadows& operator=(const ProxyShadows&) = delete;

  // The lanes of `active` whose ray o + t·l, t ∈ [0, tfar], reaches its end unblocked (one
  // rtcOccluded8 packet); inactive lanes are false.
  M8 lit(M8 active, const Vec3<F8>& o, const Vec3<F8>& l, F8 tfar) const;

  size_t triangles() const { return triangles_; }
  size_t masked_triangles() const { return masked_; }
  double error_m() const { return error_m_; }
  uint64_t memory_bytes() const;  // the proxy's scene arrays (Embree's BVH not counted)

 private:
  std::unique_ptr<Scene> opaque_scene_, masked_scene_;
  std::unique_ptr<RayTracer> opaque_, masked_tracer_;  // masked_tracer_: null without masks
  size_t triangles_ = 0, masked_ = 0;
  double error_m_ = 0;
};

}  // namespace pano
