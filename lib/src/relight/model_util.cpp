// Helpers over RelightModel (model_util.hpp).
#include "panorelight/relight/model_util.hpp"

#include "panorelight/core/error.hpp"

namespace pano {

void add_light(const RelightModel& model, const PointMap* points, const Light& light,
               RelightAccum& acc, const PointLightRelighter* nearfield) {
  if (light.type == LightType::Directional) {
    model.add_directional(light, acc);
    return;
  }
  if (nearfield) {
    // A traced model's own direct light, the near-field model's bounces; else the near-field
    // model's both.
    const bool traced = model.add_direct_traced(light, acc);
    nearfield->add(light, acc, nullptr, !traced);
    return;
  }
  if (!points) throw_usage("a point light needs the intersection map (points.exr)");
  model.add_point(*points, light, acc);
}

}  // namespace pano
