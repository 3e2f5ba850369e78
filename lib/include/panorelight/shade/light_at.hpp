// panorelight — a light seen from a receiver, written once over the lane type (math/lanes.hpp):
// the unit direction L toward the light, the distance, the radiometric scale (falloff, range
// window, spot cone, intensity: math/lights.hpp) and the facing tests of direct light.
//
//   directional: L = the light's direction, distance ∞, scale = intensity
//   point, spot, rect: to = S − x, d = |to|, L = to/d, scale = Light::scale_toward(to, d)
//                in float (scale_toward<T> below; a rect's factor per lane in double);
//                0 lanes where d ≤ min_dist
//   lit only where N·L > 0, N_g·L > 0 and scale > 0 (the bake's tests: a surface facing away
//   from the light, by its shading or its geometric normal, gets no direct light)
//
// Two precisions, one set of rules: light_at<T> in float for the relighters (T = float, F8),
// light_at_exact in double for the bake's reference rays and the relighters' per-pixel double
// paths (point grids).
#pragma once
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <limits>

#include "panorelight/math/lanes.hpp"
#include "panorelight/math/lights.hpp"

namespace pano {

// One light's constants for a frame, in float.
struct LightFrame {
  const Light* light;
  bool directional;
  bool plain;        // Light::plain_point(): inverse-square, no range, cone or rectangle
  glm::vec3 dir{0};  // directional: unit, toward the light
  glm::vec3 pos{0};  // point: S
  float intensity;
  Falloff falloff;
  float inv_range;  // 1/range, 0 for none
  bool spot, rect;
  glm::vec3 axis;  // spot: the way it shines
  float cone_scale, cone_offset;
  explicit LightFrame(const Light& l)
      : light(&l),
        directional(l.type == LightType::Directional),
        plain(l.plain_point()),
        dir(directional ? glm::vec3(glm::normalize(l.direction)) : glm::vec3(0)),
        pos(l.position),
        intensity(float(l.intensity)),
        falloff(l.falloff),
        inv_range(l.range > 0 ? float(1.0 / l.range) : 0.0f),
        spot(!directional && l.spot),
        rect(!directional && l.rect),
        axis(l.cone.axis),
        cone_scale(float(l.cone.angle_scale())),
        cone_offset(float(l.cone.angle_offset())) {}
};

template <class T>
struct LightAt {
  Vec3<T> l;   // unit, toward the light
  Vec3<T> to;  // S − x (the light's direction for a directional light)
  T dist;      // |S − x| (∞ for a directional light)
  T scale;     // falloff · window · cone · intensity (intensity for a directional light)
  Mask<T> ok;  // d > min_dist (always for a directional light)
};

namespace detail {
// A rect's scale (Light::scale_toward, in double: Lambert's formula), lane by lane.
inline float rect_scale(const LightFrame& f, const glm::vec3& to, float d) {
  return float(f.light->scale_toward(glm::dvec3(to), double(d)));
}
inline F8 rect_scale(const LightFrame& f, const Vec3<F8>& to, F8 d) {
  alignas(32) float x[8], y[8], z[8], dd[8], s[8];
  to.x.store(x), to.y.store(y), to.z.store(z), d.store(dd);
  for (int i = 0; i < 8; ++i) s[i] = rect_scale(f, glm::vec3(x[i], y[i], z[i]), dd[i]);
  return F8::load(s);
}
}  // namespace detail

// Light::scale_toward in float for receivers at to = S − x, d = |to| (point, spot and rect
// lights): the falloff, KHR_lights_punctual's range window and spot cone as lights.hpp states
// them; a rect's factor in double.
template <class T>
PANO_KERNEL T scale_toward(const LightFrame& f, const Vec3<T>& to, T d) {
  if (f.plain) return T(f.intensity) / (d * d);
  if (f.rect) return detail::rect_scale(f, to, d);
  T s = f.falloff == Falloff::InverseSquare ? T(f.intensity) / (d * d)
        : f.falloff == Falloff::Inverse     ? T(f.intensity) / d
                                            : T(f.intensity);
  if (f.inv_range > 0.0f) {
    const T r = d * T(f.inv_range), r2 = r * r;
    const T w = max_std(T(0.0f), T(1.0f) - r2 * r2);
    s = s * (w * w);
  }
  if (f.spot) {  // cd = axis·(x − S)/|x − S|
    const T cd = T(0.0f) - dot(Vec3<T>(f.axis), to) / d;
    const T a = min_std(T(1.0f), max_std(T(0.0f), cd * T(f.cone_scale) + T(f.cone_offset)));
    s = s * (a * a);
  }
  return s;
}

// The light at receivers x (their shadow-ray origins).
template <class T>
PANO_KERNEL LightAt<T> light_at_lanes(const LightFrame& f, const Vec3<T>& x, float min_dist) {
  if (f.directional)
    return {Vec3<T>(f.dir), Vec3<T>(f.dir), T(std::numeric_limits<float>::infinity()),
            T(f.intensity), all_lanes<T>()};
  const Vec3<T> to = Vec3<T>(f.pos) - x;
  const T d = sqrt(dot(to, to));
  return {to / d, to, d, scale_toward<T>(f, to, d), d > T(min_dist)};
}
inline LightAt<float> light_at(const LightFrame& f, const glm::vec3& x, float min_dist) {
  return light_at_lanes<float>(f, x, min_dist);
}
inline LightAt<F8> light_at(const LightFrame& f, const Lanes3<F8>& x, float min_dist) {
  return light_at_lanes<F8>(f, x, min_dist);
}

// Where the receiver (shading normal n, geometric normal ng) gets direct light.
template <class T>
PANO_KERNEL Mask<T> facing(const LightAt<T>& a, const Vec3<T>& n, const Vec3<T>& ng) {
  const T zero(0.0f);
  return a.ok & (a.scale > zero) & (dot(n, a.l) > zero) & (dot(ng, a.l) > zero);
}

// The same rules in double for one receiver at x: false where |S − x| is not above 0 or the
// scale is 0 (the facing tests are the caller's, in float, on the returned L).
struct ExactLight {
  glm::vec3 l{0};
  double dist = std::numeric_limits<double>::infinity();
  float scale = 0;
};
inline bool light_at_exact(const Light& light, const glm::dvec3& x, ExactLight& out) {
  if (light.type == LightType::Directional) {
    out.l = glm::vec3(light.direction);
    out.dist = std::numeric_limits<double>::infinity();
    out.scale = float(light.intensity);
    return true;
  }
  const glm::dvec3 to = light.position - x;
  const double d = std::sqrt(to.x * to.x + to.y * to.y + to.z * to.z);
  if (!(d > 0.0)) return false;
  out.l = glm::vec3(to / d);
  out.dist = d;
  out.scale = float(light.scale_toward(to, d));
  return true;
}

}  // namespace pano
