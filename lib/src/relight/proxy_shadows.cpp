// The occluder proxy's shadow rays (relight/proxy_shadows.hpp).
#include "panorelight/relight/proxy_shadows.hpp"

#include <limits>

#include "panorelight/bake/raytrace.hpp"
#include "panorelight/scene/scene.hpp"

namespace pano {

namespace {
constexpr float kBlocked = -std::numeric_limits<float>::infinity();  // occluded*'s mark
}  // namespace

ProxyShadows::ProxyShadows(const OccluderProxy& proxy)
    : scene_(std::make_unique<Scene>(occluder_scene(proxy))),
      tracer_(std::make_unique<RayTracer>(*scene_)),
      triangles_(proxy.triangles()),
      masked_(proxy.masked_triangles()),
      error_m_(proxy.error_m) {}

ProxyShadows::~ProxyShadows() = default;

M8 ProxyShadows::lit(M8 active, const Vec3<F8>& o, const Vec3<F8>& l, F8 tfar) const {
  if (none(active)) return active;
  RayPacket8 r;
  _mm256_store_si256(reinterpret_cast<__m256i*>(r.valid), _mm256_castps_si256(active.v));
  o.x.store(r.org_x), o.y.store(r.org_y), o.z.store(r.org_z);
  l.x.store(r.dir_x), l.y.store(r.dir_y), l.z.store(r.dir_z);
  tfar.store(r.tfar);
  for (int k = 0; k < 8; ++k) {
    r.tnear[k] = 0.0f, r.time[k] = 0.0f;
    r.mask[k] = 0xFFFFFFFFu, r.id[k] = unsigned(k), r.flags[k] = 0;
  }
  tracer_->occluded8(r);
  const M8 blocked{_mm256_cmp_ps(_mm256_loadu_ps(r.tfar), _mm256_set1_ps(kBlocked), _CMP_EQ_OQ)};
  return andnot(active, blocked);
}

uint64_t ProxyShadows::memory_bytes() const {
  const Scene& s = *scene_;
  return s.positions.size() *
             (sizeof(glm::vec3) * 2 + sizeof(glm::vec4) * 2 + sizeof(glm::vec2) * 2) +
         s.triangles.size() * (sizeof(glm::uvec3) + sizeof(uint32_t));
}

}  // namespace pano
