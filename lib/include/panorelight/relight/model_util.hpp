// panorelight — small helpers over RelightModel (model.hpp) shared by pano-relight and
// pano-report, so neither re-derives them:
//   add_light     one light of a list into an accumulator: add_directional for a directional
//                 light; for a point or spot light the near-field model (pointlight.hpp) when
//                 given (a traced model: its own traced direct light + the near-field
//                 model's bounces), else the model's add_point (the seed's tile lookup, with
//                 the intersection map; a traced model: traced direct + its cpca bounces).
// A model's size and label come from its sidecar (model_info.hpp).
#pragma once
#include "panorelight/relight/model.hpp"
#include "panorelight/relight/pointlight.hpp"

namespace pano {

// Throws Error Usage for a point light with neither model (`points` and `nearfield` null).
void add_light(const RelightModel& model, const PointMap* points, const Light& light,
               RelightAccum& acc, const PointLightRelighter* nearfield = nullptr);

}  // namespace pano
