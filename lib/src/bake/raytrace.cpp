// Embree 3 ray tracing (raytrace.hpp).
#include "panorelight/bake/raytrace.hpp"

#include <embree3/rtcore.h>

#include <array>
#include <cmath>
#include <mutex>
#include <string>
#include <vector>

#include "panorelight/bake/shading.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/parallel.hpp"

namespace pano {

namespace {

enum Group { kOpaqueDouble = 0, kOpaqueSingle = 1, kMasked = 2, kGroups = 3 };

// Per-geometry data the filter functions read (geometry user pointer).
struct GeomData {
  const Scene* scene = nullptr;
  std::vector<uint32_t> triangles;  // local primID -> Scene triangle index
};

glm::vec3 tri_normal(const Scene& s, uint32_t t) {
  const glm::uvec3& i = s.triangles[t];
  return glm::cross(s.positions[i.y] - s.positions[i.x], s.positions[i.z] - s.positions[i.x]);
}

// Calls fn(i, scene, triangle, material) for each still-valid hit of a filter call.
template <class Fn>
void for_each_candidate(const RTCFilterFunctionNArguments* a, Fn fn) {
  const GeomData* g = static_cast<const GeomData*>(a->geometryUserPtr);
  const Scene& s = *g->scene;
  for (unsigned i = 0; i < a->N; ++i) {
    if (a->valid[i] != -1) continue;
    uint32_t tri = g->triangles[RTCHitN_primID(a->hit, a->N, i)];
    fn(i, s, tri, s.materials[s.triangle_material[tri]]);
  }
}

float hit_alpha(const RTCFilterFunctionNArguments* a, unsigned i, const Scene& s, uint32_t tri) {
  return surface_alpha(s, tri, RTCHitN_u(a->hit, a->N, i), RTCHitN_v(a->hit, a->N, i));
}

// Primary rays: cull back faces of single-sided materials, reject alpha-masked texels.
void intersect_filter(const RTCFilterFunctionNArguments* a) {
  for_each_candidate(a, [&](unsigned i, const Scene& s, uint32_t tri, const Material& m) {
    if (!m.double_sided) {
      glm::vec3 d(RTCRayN_dir_x(a->ray, a->N, i), RTCRayN_dir_y(a->ray, a->N, i),
                  RTCRayN_dir_z(a->ray, a->N, i));
      if (glm::dot(tri_normal(s, tri), d) >= 0.0f) {  // back face (or edge-on)
        a->valid[i] = 0;
        return;
      }
    }
    if (m.alpha_mode == AlphaMode::Mask && hit_alpha(a, i, s, tri) < m.alpha_cutoff)
      a->valid[i] = 0;
  });
}

// Shadow rays: both faces block; alpha-masked texels let light through.
void occlusion_filter(const RTCFilterFunctionNArguments* a) {
  for_each_candidate(a, [&](unsigned i, const Scene& s, uint32_t tri, const Material& m) {
    if (hit_alpha(a, i, s, tri) < m.alpha_cutoff) a->valid[i] = 0;
  });
}

void error_callback(void* user, RTCError code, const char* str) {
  auto* msg = static_cast<std::string*>(user);
  static std::mutex mu;
  std::lock_guard<std::mutex> lock(mu);
  if (msg->empty()) *msg = "embree error " + std::to_string(int(code)) + ": " + (str ? str : "");
}

}  // namespace

struct RayTracer::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::array<GeomData, kGroups> groups;
  std::array<int, kGroups> group_of_geom{-1, -1, -1};  // Embree geomID -> group
  std::string error;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

RayTracer::RayTracer(const Scene& scene) : scene_(scene), impl_(std::make_unique<Impl>()) {
  if (scene.triangles.size() != scene.triangle_material.size())
    throw_input("", "scene: {} triangles but {} triangle materials", scene.triangles.size(),
                scene.triangle_material.size());
  for (size_t t = 0; t < scene.triangles.size(); ++t) {
    const glm::uvec3& i = scene.triangles[t];
    if (i.x >= scene.positions.size() || i.y >= scene.positions.size() ||
        i.z >= scene.positions.size())
      throw_input("", "scene: triangle {} indexes a missing vertex", t);
    if (scene.triangle_material[t] >= scene.materials.size())
      throw_input("", "scene: triangle {} has no material", t);
  }
  glm::dvec3 ext = scene.bounds_max - scene.bounds_min;
  diagonal_ = std::max(std::sqrt(ext.x * ext.x + ext.y * ext.y + ext.z * ext.z), 1e-6);

  // Embree follows TBB's thread limit (parallel.hpp); the BVH may differ with the thread
  // count, the hits do not (closest hit, watertight triangle test).
  std::string config = "verbose=0";
  if (thread_count() > 0) config += ",threads=" + std::to_string(thread_count());
  impl_->device = rtcNewDevice(config.c_str());
  if (!impl_->device)
    throw_io("", "cannot create the Embree device (error {})", int(rtcGetDeviceError(nullptr)));
  rtcSetDeviceErrorFunction(impl_->device, error_callback, &impl_->error);
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);

  for (uint32_t t = 0; t < scene.triangles.size(); ++t) {
    const Material& m = scene.materials[scene.triangle_material[t]];
    int g = m.alpha_mode == AlphaMode::Mask ? kMasked
            : m.double_sided                ? kOpaqueDouble
                                            : kOpaqueSingle;
    impl_->groups[g].triangles.push_back(t);
  }
  for (int g = 0; g < kGroups; ++g) {
    GeomData& gd = impl_->groups[g];
    gd.scene = &scene;
    if (gd.triangles.empty()) continue;
    RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
    // Embree's own (padded) buffers: each geometry gets a copy of the vertices it needs.
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                           RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                           scene.positions.size()));
    auto* ib = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), gd.triangles.size()));
    if (!vb || !ib) {
      rtcReleaseGeometry(geom);
      throw_io("", "Embree: cannot allocate geometry buffers ({})", impl_->error);
    }
    for (size_t v = 0; v < scene.positions.size(); ++v) {
      vb[3 * v] = scene.positions[v].x;
      vb[3 * v + 1] = scene.positions[v].y;
      vb[3 * v + 2] = scene.positions[v].z;
    }
    for (size_t k = 0; k < gd.triangles.size(); ++k) {
      const glm::uvec3& i = scene.triangles[gd.triangles[k]];
      ib[3 * k] = i.x;
      ib[3 * k + 1] = i.y;
      ib[3 * k + 2] = i.z;
    }
    rtcSetGeometryUserData(geom, &gd);
    if (g != kOpaqueDouble) rtcSetGeometryIntersectFilterFunction(geom, intersect_filter);
    if (g == kMasked) rtcSetGeometryOccludedFilterFunction(geom, occlusion_filter);
    rtcCommitGeometry(geom);
    unsigned id = rtcAttachGeometry(impl_->scene, geom);
    rtcReleaseGeometry(geom);
    if (id < kGroups) impl_->group_of_geom[id] = g;
  }
  rtcCommitScene(impl_->scene);
  if (!impl_->error.empty()) throw_io("", "Embree: {}", impl_->error);
}

RayTracer::~RayTracer() = default;

RTCSceneTy* RayTracer::embree_scene() const {
  return impl_->scene;
}

Hit RayTracer::intersect(const glm::vec3& o, const glm::vec3& d, float tnear, float tfar) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = o.x;
  rh.ray.org_y = o.y;
  rh.ray.org_z = o.z;
  rh.ray.dir_x = d.x;
  rh.ray.dir_y = d.y;
  rh.ray.dir_z = d.z;
  rh.ray.tnear = tnear;
  rh.ray.tfar = tfar;
  rh.ray.time = 0;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  Hit h;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID || rh.hit.geomID >= kGroups) return h;
  int g = impl_->group_of_geom[rh.hit.geomID];
  if (g < 0) return h;
  h.t = rh.ray.tfar;
  h.triangle = impl_->groups[g].triangles[rh.hit.primID];
  h.u = rh.hit.u;
  h.v = rh.hit.v;
  h.ng = tri_normal(scene_, h.triangle);
  return h;
}

bool RayTracer::occluded(const glm::vec3& o, const glm::vec3& d, float tnear, float tfar) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r;
  r.org_x = o.x;
  r.org_y = o.y;
  r.org_z = o.z;
  r.dir_x = d.x;
  r.dir_y = d.y;
  r.dir_z = d.z;
  r.tnear = tnear;
  r.tfar = tfar;
  r.time = 0;
  r.mask = 0xFFFFFFFFu;
  r.id = 0;
  r.flags = 0;
  rtcOccluded1(impl_->scene, &ctx, &r);
  return r.tfar == -std::numeric_limits<float>::infinity();
}

static_assert(offsetof(RayPacket16, tfar) == offsetof(RTCRay16, tfar));
static_assert(offsetof(RayPacket16, flags) == offsetof(RTCRay16, flags));

void RayTracer::occluded16(RayPacket16& p) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcOccluded16(p.valid, impl_->scene, &ctx, reinterpret_cast<RTCRay16*>(&p));
}

static_assert(offsetof(RayPacket8, tfar) == offsetof(RTCRay8, tfar));
static_assert(offsetof(RayPacket8, flags) == offsetof(RTCRay8, flags));

void RayTracer::occluded8(RayPacket8& p) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcOccluded8(p.valid, impl_->scene, &ctx, reinterpret_cast<RTCRay8*>(&p));
}

}  // namespace pano
