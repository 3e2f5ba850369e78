// Light lists (lights.hpp).
#include "panorelight/lights.hpp"

#include <cmath>

#include "panorelight/error.hpp"
#include "panorelight/metadata.hpp"

namespace pano {

double Light::scale_at(double d) const {
  if (type == LightType::Directional) return intensity;
  switch (falloff) {
    case Falloff::InverseSquare:
      return intensity / (d * d);
    case Falloff::Inverse:
      return intensity / d;
    case Falloff::None:
      return intensity;
  }
  return intensity;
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

}  // namespace

std::vector<Light> parse_lights(const json& j, const std::string& file) {
  if (!j.is_object() || !j.contains("lights") || !j["lights"].is_array())
    throw_input(file, "expected {{\"lights\": [...]}}");
  std::vector<Light> out;
  size_t i = 0;
  for (const json& l : j["lights"]) {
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
    } else if (type == "point") {
      L.type = LightType::Point;
      if (!l.contains("position")) throw_input(file, "light {}: missing 'position'", i);
      L.position = vec3_field(l, "position", i, file);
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
      throw_input(file, "light {}: unknown or missing type '{}' (directional or point)", i, type);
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
    ++i;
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
      l["type"] = "point";
      l["position"] = {L.position.x, L.position.y, L.position.z};
      l["falloff"] = falloff_name(L.falloff);
    }
    l["color"] = {L.color.x, L.color.y, L.color.z};
    l["intensity"] = L.intensity;
    arr.push_back(l);
  }
  return json{{"lights", arr}};
}

}  // namespace pano
