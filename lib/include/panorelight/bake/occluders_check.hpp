// panorelight — the occluder proxy (occluders.hpp) checked against the scene it stands for: per
// hit pixel of a bake and per light, the shadow ray from the pixel's shadow-ray origin (the
// bake's, pointlight_file.hpp's `origin`) toward the light — to infinity for a directional
// light, to the light's position for point, spot and rect lights (their centre) — traced
// against the full scene and against the proxy (occluder_scene + RayTracer, Embree), on the
// pixels whose geometric normal faces the light (N_g·L > 0: the others are dark either way).
// A pixel "differs" when one blocks its ray and the other does not. The goal: at most
// 0.5% of hit pixels differ at every held-out light. Counts are sums of per-pixel results: the
// same at any thread count.
#pragma once
#include <cstddef>
#include <vector>

#include "panorelight/bake/occluders.hpp"
#include "panorelight/bake/pointlight_file.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/scene/scene.hpp"

namespace pano {

struct ProxyAgreement {
  struct PerLight {
    size_t facing = 0;    // hit pixels facing the light
    size_t shadowed = 0;  // of those, blocked by the full scene
    size_t differ = 0;    // of those, blocked by one of scene and proxy only
  };
  size_t hits = 0;                  // hit pixels of the bake
  std::vector<PerLight> lights;     // in the list's order
  double fraction(size_t i) const;  // differ / hits of light i
  double mean_fraction() const;     // over the lights (0 without any)
  double worst_fraction() const;
};

ProxyAgreement proxy_agreement(const Scene& full, const OccluderProxy& proxy,
                               const PointLightMaps& maps, const std::vector<Light>& lights);

}  // namespace pano
