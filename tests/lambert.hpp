// The Lambertian closed form a·max(0, N·L) of a bake, for the basis tests (test_cpca.cpp,
// test_cpca_stream.cpp).
#pragma once
#include <glm/vec3.hpp>

#include <string>
#include <vector>

#include "panorelight/relight/model.hpp"

namespace pano::test {

// Relative RMS error (over hit pixels, channels and `dirs`) of a model against the closed
// form a·max(0, N·L), with N and a from the bake's normals and albedo.
double lambert_error(const RelightModel& m, const std::string& bake,
                     const std::vector<glm::dvec3>& dirs);

// Five off-grid directional lights on the upper hemisphere.
const std::vector<glm::dvec3>& off_grid_lights();

}  // namespace pano::test
