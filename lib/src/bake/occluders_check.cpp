// The occluder proxy against the full scene's shadows (bake/occluders_check.hpp).
#include "panorelight/bake/occluders_check.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <atomic>
#include <limits>

#include "panorelight/bake/raytrace.hpp"
#include "panorelight/core/parallel.hpp"

namespace pano {

double ProxyAgreement::fraction(size_t i) const {
  return hits ? double(lights[i].differ) / double(hits) : 0.0;
}

double ProxyAgreement::mean_fraction() const {
  double s = 0;
  for (size_t i = 0; i < lights.size(); ++i) s += fraction(i);
  return lights.empty() ? 0.0 : s / double(lights.size());
}

double ProxyAgreement::worst_fraction() const {
  double w = 0;
  for (size_t i = 0; i < lights.size(); ++i) w = std::max(w, fraction(i));
  return w;
}

ProxyAgreement proxy_agreement(const Scene& full, const OccluderProxy& proxy,
                               const PointLightMaps& m, const std::vector<Light>& lights) {
  const Scene ps = occluder_scene(proxy);
  const RayTracer a(full), b(ps);
  ProxyAgreement r;
  r.hits = size_t(std::count(m.hit.begin(), m.hit.end(), uint8_t(1)));
  for (const Light& L : lights) {
    std::atomic<size_t> facing{0}, shadowed{0}, differ{0};
    parallel_blocks(m.count(), 4096, [&](size_t p0, size_t p1) {
      size_t f = 0, s = 0, d = 0;
      for (size_t p = p0; p < p1; ++p) {
        if (!m.hit[p]) continue;
        const glm::vec3 o = m.origin[p];
        glm::vec3 dir;
        float tfar = std::numeric_limits<float>::infinity();
        if (L.type == LightType::Directional) {
          dir = glm::vec3(L.direction);
        } else {
          const glm::vec3 to = glm::vec3(L.position) - o;
          tfar = glm::length(to);
          if (!(tfar > 0.0f)) continue;
          dir = to / tfar;
        }
        if (!(glm::dot(m.ng[p], dir) > 0.0f)) continue;
        const bool x = a.occluded(o, dir, 0.0f, tfar), y = b.occluded(o, dir, 0.0f, tfar);
        ++f, s += x, d += x != y;
      }
      facing += f, shadowed += s, differ += d;
    });
    r.lights.push_back({facing, shadowed, differ});
  }
  return r;
}

}  // namespace pano
