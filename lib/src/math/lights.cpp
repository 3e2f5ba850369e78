// Light lists (lights.hpp).
#include "panorelight/math/lights.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

#include "panorelight/core/error.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/math/sun_path.hpp"

namespace pano {

double SpotCone::angle_scale() const {
  return 1.0 / std::max(0.001, std::cos(inner) - std::cos(outer));
}

double SpotCone::angle_offset() const {
  return -std::cos(outer) * angle_scale();
}

double SpotCone::attenuation(double cd) const {
  double a = std::clamp(cd * angle_scale() + angle_offset(), 0.0, 1.0);
  return a * a;
}

namespace {

double range_window(double d, double range) {
  if (!(range > 0)) return 1.0;
  double r = d / range, w = std::clamp(1.0 - r * r * r * r, 0.0, 1.0);
  return w * w;
}

}  // namespace

double rect_factor(const glm::dvec3& u, const glm::dvec3& v, const glm::dvec3& to_light, double d) {
  if (!(glm::dot(glm::cross(u, v), to_light) < 0)) return 0.0;  // P behind or in its plane
  // Corners relative to P, counter-clockwise about n = u × v; seen from the front each edge
  // (a, b) adds θ·(b × a)/|b × a|, θ = the angle between a and b (atan2: exact for small θ).
  const glm::dvec3 p[4] = {to_light - 0.5 * u - 0.5 * v, to_light + 0.5 * u - 0.5 * v,
                           to_light + 0.5 * u + 0.5 * v, to_light - 0.5 * u + 0.5 * v};
  glm::dvec3 w(0.0);
  for (int k = 0; k < 4; ++k) {
    const glm::dvec3 c = glm::cross(p[(k + 1) % 4], p[k]);
    const double s = glm::length(c);
    if (s > 0) w += (std::atan2(s, glm::dot(p[k], p[(k + 1) % 4])) / s) * c;
  }
  return std::max(0.0, 0.5 * glm::dot(w, to_light) / d);
}

bool Light::plain_point() const {
  return type == LightType::Point && falloff == Falloff::InverseSquare && !(range > 0) && !spot &&
         !rect;
}

double Light::scale_at(double d) const {
  if (type == LightType::Directional) return intensity;
  double s = intensity;
  switch (falloff) {
    case Falloff::InverseSquare:
      s = intensity / (d * d);
      break;
    case Falloff::Inverse:
      s = intensity / d;
      break;
    case Falloff::None:
      break;
  }
  return s * range_window(d, range);
}

double Light::scale_toward(const glm::dvec3& to_light, double d) const {
  if (type == LightType::Point && rect)
    return d > 0 ? intensity * rect_factor(rect_u, rect_v, to_light, d) * range_window(d, range)
                 : 0.0;
  double s = scale_at(d);
  if (type == LightType::Point && spot && d > 0)
    s *= cone.attenuation(-glm::dot(cone.axis, to_light) / d);
  return s;
}

namespace {

bool near_equal(double a, double b, double rel) {
  return std::fabs(a - b) <= rel * std::max(1.0, std::fabs(b));
}
bool near3(const glm::dvec3& a, const glm::dvec3& b, double rel) {
  return near_equal(a.x, b.x, rel) && near_equal(a.y, b.y, rel) && near_equal(a.z, b.z, rel);
}

}  // namespace

bool same_light(const Light& x, const Light& y, double rel) {
  if (x.type != y.type || !near3(x.color, y.color, rel) ||
      !near_equal(x.intensity, y.intensity, rel))
    return false;
  if (x.type == LightType::Directional) return near3(x.direction, y.direction, rel);
  if (!near3(x.position, y.position, rel) || x.falloff != y.falloff ||
      !near_equal(x.range, y.range, rel) || x.spot != y.spot || x.rect != y.rect)
    return false;
  if (x.rect && (!near3(x.rect_u, y.rect_u, rel) || !near3(x.rect_v, y.rect_v, rel))) return false;
  return !x.spot ||
         (near3(x.cone.axis, y.cone.axis, rel) && near_equal(x.cone.inner, y.cone.inner, rel) &&
          near_equal(x.cone.outer, y.cone.outer, rel));
}

std::string falloff_name(Falloff f) {
  switch (f) {
    case Falloff::InverseSquare:
      return "inverse-square";
    case Falloff::Inverse:
      return "inverse";
    case Falloff::None:
      return "none";
  }
  return "";
}

namespace {

glm::dvec3 vec3_field(const json& l, const char* key, size_t i, const std::string& file) {
  const json& v = l.at(key);
  if (!v.is_array() || v.size() != 3)
    throw_input(file, "light {}: '{}' must be an array of 3 numbers", i, key);
  glm::dvec3 r;
  for (int c = 0; c < 3; ++c) {
    if (!v[c].is_number())
      throw_input(file, "light {}: '{}' must be an array of 3 numbers", i, key);
    r[c] = v[c].get<double>();
    if (!std::isfinite(r[c])) throw_input(file, "light {}: '{}' is not finite", i, key);
  }
  return r;
}

double number_field(const json& l, const char* key, size_t i, const std::string& file) {
  const json& v = l.at(key);
  if (!v.is_number()) throw_input(file, "light {}: '{}' is not a number", i, key);
  double x = v.get<double>();
  if (!std::isfinite(x)) throw_input(file, "light {}: '{}' is not finite", i, key);
  return x;
}

}  // namespace

void check_cone(const SpotCone& c, const std::string& what, const std::string& file) {
  constexpr double kHalfPi = 1.5707963267948966;
  if (!(c.inner >= 0 && c.inner < c.outer && c.outer <= kHalfPi))
    throw_input(file,
                "{}: spot cone angles inner {} and outer {} must satisfy 0 ≤ inner < outer ≤ π/2",
                what, c.inner, c.outer);
}

std::vector<Light> parse_lights(const json& j, const std::string& file) {
  if (!j.is_object() || !j.contains("lights") || !j["lights"].is_array())
    throw_input(file, "expected {{\"lights\": [...]}}");
  std::vector<Light> out;
  // A sun-path entry stands for its directional lights (sun_path.hpp); messages name the
  // entry's own index in the list.
  const ExpandedLights ex = expand_sun_paths(j["lights"], file);
  for (size_t e = 0; e < ex.entries.size(); ++e) {
    const json& l = ex.entries[e];
    const size_t i = ex.origin[e];
    if (!l.is_object()) throw_input(file, "light {}: not an object", i);
    Light L;
    std::string type =
        l.contains("type") && l["type"].is_string() ? l["type"].get<std::string>() : "";
    if (type == "directional") {
      L.type = LightType::Directional;
      if (!l.contains("direction")) throw_input(file, "light {}: missing 'direction'", i);
      glm::dvec3 d = vec3_field(l, "direction", i, file);
      double n = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
      if (!(n > 1e-12)) throw_input(file, "light {}: zero-length 'direction'", i);
      L.direction = d / n;
    } else if (type == "point" || type == "spot" || type == "rect") {
      L.type = LightType::Point;
      if (!l.contains("position")) throw_input(file, "light {}: missing 'position'", i);
      L.position = vec3_field(l, "position", i, file);
      if (type == "rect") {
        L.rect = true;
        for (const char* key : {"u", "v"})
          if (!l.contains(key)) throw_input(file, "light {}: missing '{}' (a rect's edge)", i, key);
        L.rect_u = vec3_field(l, "u", i, file);
        L.rect_v = vec3_field(l, "v", i, file);
        const double area = glm::length(glm::cross(L.rect_u, L.rect_v));
        if (!(area >
              1e-12 * std::max(1.0, glm::dot(L.rect_u, L.rect_u) + glm::dot(L.rect_v, L.rect_v))))
          throw_input(file, "light {}: rect edges 'u' and 'v' span no area", i);
        if (l.contains("falloff"))
          throw_input(file, "light {}: a rect has no 'falloff' (its own is the rectangle's)", i);
      }
      if (type == "spot") {
        L.spot = true;
        if (!l.contains("spot_direction"))
          throw_input(file, "light {}: missing 'spot_direction'", i);
        glm::dvec3 a = vec3_field(l, "spot_direction", i, file);
        double n = glm::length(a);
        if (!(n > 1e-12)) throw_input(file, "light {}: zero-length 'spot_direction'", i);
        L.cone.axis = a / n;
        if (l.contains("inner_cone_angle"))
          L.cone.inner = number_field(l, "inner_cone_angle", i, file);
        if (l.contains("outer_cone_angle"))
          L.cone.outer = number_field(l, "outer_cone_angle", i, file);
        check_cone(L.cone, fmt::format("light {}", i), file);
      }
      if (l.contains("range")) {
        L.range = number_field(l, "range", i, file);
        if (L.range < 0) throw_input(file, "light {}: 'range' must be ≥ 0 (0 = infinite)", i);
      }
      if (l.contains("falloff")) {
        if (!l["falloff"].is_string()) throw_input(file, "light {}: 'falloff' not a string", i);
        std::string f = l["falloff"].get<std::string>();
        if (f == "inverse-square")
          L.falloff = Falloff::InverseSquare;
        else if (f == "inverse")
          L.falloff = Falloff::Inverse;
        else if (f == "none")
          L.falloff = Falloff::None;
        else
          throw_input(file, "light {}: unknown falloff '{}' (inverse-square, inverse, none)", i, f);
      }
    } else {
      throw_input(
          file,
          "light {}: unknown or missing type '{}' (directional, point, spot, rect or sun-path)", i,
          type);
    }
    if (l.contains("color")) {
      L.color = vec3_field(l, "color", i, file);
      if (L.color.x < 0 || L.color.y < 0 || L.color.z < 0)
        throw_input(file, "light {}: negative 'color'", i);
    }
    if (l.contains("intensity")) {
      if (!l["intensity"].is_number()) throw_input(file, "light {}: 'intensity' not a number", i);
      L.intensity = l["intensity"].get<double>();
      if (!std::isfinite(L.intensity) || L.intensity < 0)
        throw_input(file, "light {}: 'intensity' must be finite and ≥ 0", i);
    }
    out.push_back(L);
  }
  if (out.empty()) throw_input(file, "no lights");
  return out;
}

std::vector<Light> read_lights(const std::string& path) {
  return parse_lights(read_json_file(path), path);
}

json lights_to_json(const std::vector<Light>& lights) {
  json arr = json::array();
  for (const Light& L : lights) {
    json l;
    if (L.type == LightType::Directional) {
      l["type"] = "directional";
      l["direction"] = {L.direction.x, L.direction.y, L.direction.z};
    } else {
      l["type"] = L.rect ? "rect" : L.spot ? "spot" : "point";
      l["position"] = {L.position.x, L.position.y, L.position.z};
      if (L.rect) {
        l["u"] = {L.rect_u.x, L.rect_u.y, L.rect_u.z};
        l["v"] = {L.rect_v.x, L.rect_v.y, L.rect_v.z};
      } else {
        l["falloff"] = falloff_name(L.falloff);
      }
      if (L.range > 0) l["range"] = L.range;
      if (L.spot) {
        l["spot_direction"] = {L.cone.axis.x, L.cone.axis.y, L.cone.axis.z};
        l["inner_cone_angle"] = L.cone.inner;
        l["outer_cone_angle"] = L.cone.outer;
      }
    }
    l["color"] = {L.color.x, L.color.y, L.color.z};
    l["intensity"] = L.intensity;
    arr.push_back(l);
  }
  return json{{"lights", arr}};
}

}  // namespace pano
