// panorelight — where the bake's shadow rays start (bake_render.cpp), written once for the bake
// and for the relighters that trace shadows themselves (the traced basis, direct_vis.hpp):
//
//   P = E + t·V              in double, V = pixel_direction(x, y) (double), t the eye ray's
//                            distance (float, Embree's)
//   o = P + ε·N_g,  ε = 1e-4 · max(t, 0.01·diagonal)   (float ε; N_g the geometric normal on the
//                            viewer's side, unit; diagonal: the scene bounds', float)
//
// both rounded to float at the end. A relighter that stores t, E, N_g and the diagonal gets the
// bake's origins bit for bit (N_g as stored: an oct16-quantised normal moves o by < 1e-4·ε).
#pragma once
#include <glm/vec3.hpp>

#include <algorithm>

namespace pano {

struct RayStart {
  glm::vec3 p{0};  // the surface point
  glm::vec3 o{0};  // the shadow rays' origin
};

inline RayStart ray_start(const glm::dvec3& eye, const glm::dvec3& dir, float t,
                          const glm::vec3& ng, float diagonal) {
  const glm::dvec3 p = eye + double(t) * dir;
  const float eps = 1e-4f * std::max(t, 0.01f * diagonal);
  return {glm::vec3(p),
          glm::vec3(p.x + double(eps) * ng.x, p.y + double(eps) * ng.y, p.z + double(eps) * ng.z)};
}

}  // namespace pano
