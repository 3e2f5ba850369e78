// An environment's compact bright sources as directional lights (math/env_peaks.hpp).
#include "panorelight/math/env_peaks.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace pano {

EnvPeaks split_env_peaks(const EnvImage& env) {
  EnvPeaks out;
  out.rest = env;
  Image& img = out.rest.image;
  const int nc = img.nch();
  const bool grey = nc < 3;
  auto rgb = [&](const float* p) { return grey ? glm::dvec3(p[0]) : glm::dvec3(p[0], p[1], p[2]); };
  auto lum = [](const glm::dvec3& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; };
  double total = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      total +=
          lum(rgb(img.px(x, y))) * env_pixel(env.layout, x, y, img.width, img.height).solid_angle;
  const double threshold = kEnvPeakRatio * total / (4.0 * std::numbers::pi);
  if (!(threshold > 0)) return out;
  struct Group {
    glm::dvec3 dir_sum{0}, energy{0};
  };
  std::vector<Group> groups;
  const double cos_r = std::cos(kEnvPeakRadius);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      float* p = img.px(x, y);
      const glm::dvec3 c = rgb(p);
      if (!(lum(c) > threshold)) continue;
      const EnvPixel ep = env_pixel(env.layout, x, y, img.width, img.height);
      Group* g = nullptr;
      for (Group& h : groups)
        if (glm::dot(glm::normalize(h.dir_sum), ep.dir) >= cos_r) {
          g = &h;
          break;
        }
      if (!g) {
        if (groups.size() == size_t(kEnvPeakGroups)) continue;
        groups.emplace_back();
        g = &groups.back();
      }
      const glm::dvec3 e = c * ep.solid_angle;
      g->dir_sum += ep.dir * lum(e);
      g->energy += e;
      for (int k = 0; k < (grey ? 1 : 3); ++k) p[k] = 0.0f;
      ++out.texels;
    }
  for (const Group& g : groups) {
    Light l;
    l.type = LightType::Directional;
    l.direction = glm::normalize(g.dir_sum);
    const double m = std::max({g.energy.x, g.energy.y, g.energy.z});
    l.intensity = m / std::numbers::pi;
    l.color = g.energy / m;
    out.lights.push_back(l);
  }
  return out;
}

}  // namespace pano
