// panorelight — ray tracing with Embree 3: one device, one scene, one BVH over the Scene's
// world-space triangles (RTC_BUILD_QUALITY_HIGH: the bake traces hundreds of millions of
// shadow rays against a static scene, so build time is worth spending).
//
// Triangles are put into up to three Embree geometries so that filter functions run only
// where they are needed:
//   - opaque double-sided: no filter functions;
//   - opaque single-sided: an intersection filter culls back faces for primary rays (the hit
//     behind is taken); shadow rays are blocked by both faces (no occlusion filter) — a
//     closed single-sided mesh still casts its shadow whichever way its faces point;
//   - alphaMode MASK (either sidedness): intersection and occlusion filters sample the
//     base-colour alpha at the hit's UV (alpha = factor.a · texture.a · COLOR_0.a, shading.hpp)
//     and reject hits with alpha < alphaCutoff, for primary AND shadow rays. Back faces of
//     single-sided masked triangles are culled for primary rays as above.
// alphaMode BLEND is treated as opaque (no transparency in the reference renders).
//
// Front faces are counter-clockwise (glTF): the geometric normal is
// Ng = (v1 − v0) × (v2 − v0), computed from the Scene's vertices, not from Embree's.
// Barycentrics (u, v) are Embree's: P = (1 − u − v)·v0 + u·v1 + v·v2.
#pragma once
#include <glm/vec3.hpp>

#include <cstdint>
#include <limits>
#include <memory>

#include "panorelight/scene/scene.hpp"

struct RTCSceneTy;

namespace pano {

struct Hit {
  float t = std::numeric_limits<float>::infinity();  // ray parameter (|dir| = 1: distance)
  uint32_t triangle = UINT32_MAX;                    // index into Scene::triangles
  float u = 0, v = 0;                                // Embree barycentrics
  glm::vec3 ng{0};  // unnormalised geometric normal (v1 − v0) × (v2 − v0)
  bool valid() const { return triangle != UINT32_MAX; }
};

// 16 rays in structure-of-arrays form (the layout of Embree's RTCRay16, whose first fields it
// mirrors). occluded16() sets tfar[i] = −inf for every valid ray that is blocked.
struct alignas(64) RayPacket16 {
  float org_x[16], org_y[16], org_z[16], tnear[16];
  float dir_x[16], dir_y[16], dir_z[16], time[16];
  float tfar[16];
  unsigned mask[16], id[16], flags[16];
  int valid[16];  // −1 active, 0 inactive (Embree's convention)
};

// 8 rays, RTCRay8's layout (the relighters' 8-wide lanes: relight/proxy_shadows.hpp).
struct alignas(32) RayPacket8 {
  float org_x[8], org_y[8], org_z[8], tnear[8];
  float dir_x[8], dir_y[8], dir_z[8], time[8];
  float tfar[8];
  unsigned mask[8], id[8], flags[8];
  int valid[8];  // −1 active, 0 inactive
};

class RayTracer {
 public:
  // Builds the BVH. Throws Error IO when Embree fails (out of memory).
  explicit RayTracer(const Scene& scene);
  ~RayTracer();
  RayTracer(const RayTracer&) = delete;
  RayTracer& operator=(const RayTracer&) = delete;

  // Closest hit along o + t·d, t ∈ [tnear, tfar] (d unit), with culling and alpha masking.
  Hit intersect(const glm::vec3& o, const glm::vec3& d, float tnear = 0.0f,
                float tfar = std::numeric_limits<float>::infinity()) const;
  // Any hit (alpha-masked) in [tnear, tfar].
  bool occluded(const glm::vec3& o, const glm::vec3& d, float tnear, float tfar) const;
  // Coherent packet occlusion (rtcOccluded16).
  void occluded16(RayPacket16& p) const;
  void occluded8(RayPacket8& p) const;  // rtcOccluded8, as occluded16

  const Scene& scene() const { return scene_; }
  // Length of the scene bounds' diagonal (≥ a tiny positive value).
  double diagonal() const { return diagonal_; }
  // The Embree scene, for benchmarks that call Embree directly.
  RTCSceneTy* embree_scene() const;

 private:
  struct Impl;
  const Scene& scene_;
  double diagonal_ = 1;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pano
