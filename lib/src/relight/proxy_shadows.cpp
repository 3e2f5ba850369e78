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
    : opaque_scene_(std::make_unique<Scene>(occluder_scene(proxy, OccluderPart::Opaque))),
      opaque_(std::make_unique<RayTracer>(*opaque_scene_)),
      triangles_(proxy.triangles()),
      masked_(proxy.masked_triangles()),
      error_m_(proxy.error_m) {
  if (masked_ == 0) return;
  masked_scene_ = std::make_unique<Scene>(occluder_scene(proxy, OccluderPart::Masked));
  masked_tracer_ = std::make_unique<RayTracer>(*masked_scene_);
}

ProxyShadows::~ProxyShadows() = default;

namespace {

// The lanes of `r` (valid on entry) that `t` blocks: occluded8 marks them with tfar = −inf.
M8 blocked_by(const RayTracer& t, RayPacket8& r) {
  t.occluded8(r);
  return M8{_mm256_cmp_ps(_mm256_loadu_ps(r.tfar), _mm256_set1_ps(kBlocked), _CMP_EQ_OQ)};
}

}  // namespace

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
  const M8 on = andnot(active, blocked_by(*opaque_, r));
  if (!masked_tracer_ || none(on)) return on;
  // The survivors again, against the masked triangles (their tfar is still the ray's end).
  _mm256_store_si256(reinterpret_cast<__m256i*>(r.valid), _mm256_castps_si256(on.v));
  return andnot(on, blocked_by(*masked_tracer_, r));
}

uint64_t ProxyShadows::memory_bytes() const {
  uint64_t n = 0;
  for (const Scene* s : {opaque_scene_.get(), masked_scene_.get()})
    if (s)
      n += s->positions.size() *
               (sizeof(glm::vec3) * 2 + sizeof(glm::vec4) * 2 + sizeof(glm::vec2) * 2) +
           s->triangles.size() * (sizeof(glm::uvec3) + sizeof(uint32_t));
  return n;
}

}  // namespace pano
