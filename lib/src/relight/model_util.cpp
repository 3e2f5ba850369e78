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
    // A traced model's own direct light, the near-field model's bounces with their sources'
    // visibility traced against the model's proxy; else the near-field model's both.
    if (model.add_direct_traced(light, acc))
      nearfield->add_indirect(light, *model.proxy_shadows(), acc);
    else
      nearfield->add(light, acc);
    return;
  }
  if (!points) throw_usage("a point light needs the intersection map (points.exr)");
  model.add_point(*points, light, acc);
}

}  // namespace pano
