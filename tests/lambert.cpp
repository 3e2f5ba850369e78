// The Lambertian closed form of a bake (lambert.hpp).
#include "lambert.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

#include "panorelight/io/image.hpp"
#include "panorelight/relight/relight.hpp"

namespace pano::test {

// Relative RMS error (over hit pixels, channels and `dirs`) of a model against the closed
// form a·max(0, N·L), with N and a from the bake's normals and albedo.
double lambert_error(const RelightModel& m, const std::string& bake,
                     const std::vector<glm::dvec3>& dirs) {
  Image pts = read_image(bake + "/points.exr"), nrm = read_image(bake + "/normals.exr"),
        alb = read_image(bake + "/albedo.exr");
  const int ia = pts.channel_index("A");
  const int in[3] = {nrm.channel_index("N.X"), nrm.channel_index("N.Y"), nrm.channel_index("N.Z")};
  const int ic[3] = {alb.channel_index("R"), alb.channel_index("G"), alb.channel_index("B")};
  double e2 = 0, t = 0;
  size_t n = 0;
  for (const glm::dvec3& d : dirs) {
    Light l;
    l.direction = glm::normalize(d);
    RelightAccum acc(m.width, m.height);
    m.add_directional(l, acc);
    Image img = acc.to_image({}, false);
    for (int y = 0; y < m.height; ++y)
      for (int x = 0; x < m.width; ++x) {
        if (pts.px(x, y)[ia] != 1.0f) continue;
        const float* N = nrm.px(x, y);
        const double c = std::max(
            0.0, N[in[0]] * l.direction.x + N[in[1]] * l.direction.y + N[in[2]] * l.direction.z);
        for (int ch = 0; ch < 3; ++ch) {
          const double truth = alb.px(x, y)[ic[ch]] * c, v = img.px(x, y)[ch];
          e2 += (v - truth) * (v - truth);
          t += truth;
          ++n;
        }
      }
  }
  return std::sqrt(e2 / double(n)) / (t / double(n));
}

const std::vector<glm::dvec3>& off_grid_lights() {
  static const std::vector<glm::dvec3> d = {
      {0.3, 0.2, 0.93}, {-0.6, 0.5, 0.62}, {0.1, -0.8, 0.59}, {0.9, 0.05, 0.4}, {-0.2, -0.3, 0.93}};
  return d;
}

}  // namespace pano::test
