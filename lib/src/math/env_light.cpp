// Environment lights in light lists (env_light.hpp).
#include "panorelight/math/env_light.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <optional>

#include "panorelight/core/error.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/math/cubemap.hpp"
#include "panorelight/math/panorama.hpp"
#include "panorelight/math/sky.hpp"
#include "panorelight/math/sun_path.hpp"

namespace fs = std::filesystem;

namespace pano {

namespace {

bool is_env_type(const json& l) {
  if (!l.is_object() || !l.contains("type") || !l["type"].is_string()) return false;
  const std::string t = l["type"].get<std::string>();
  return t == "environment" || t == "sky";
}

double number(const json& l, const char* key, size_t i, const std::string& file) {
  const json& v = l.at(key);
  if (!v.is_number()) throw_input(file, "light {}: '{}' is not a number", i, key);
  double x = v.get<double>();
  if (!std::isfinite(x)) throw_input(file, "light {}: '{}' is not finite", i, key);
  return x;
}

EnvLayout layout_of(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext != ".exr") return EnvLayout::Equirect;
  const std::string envmap = read_exr_envmap(path);
  if (envmap == "cube") return EnvLayout::ExrCube;
  if (envmap == "latlong") return EnvLayout::ExrLatLong;
  return EnvLayout::Equirect;
}

EnvLight parse_env(const json& l, size_t i, const std::string& file) {
  static const char* keys[] = {"type",    "file", "intensity", "sun", "turbidity",
                               "samples", "seed", "name",      "case"};
  for (auto it = l.begin(); it != l.end(); ++it)
    if (std::none_of(std::begin(keys), std::end(keys),
                     [&](const char* k) { return it.key() == k; }))
      throw_input(file, "light {}: unknown key '{}' for a {} light", i, it.key(),
                  l["type"].get<std::string>());
  EnvLight e;
  const std::string type = l["type"].get<std::string>();
  if (l.contains("intensity")) {
    e.intensity = number(l, "intensity", i, file);
    if (e.intensity < 0) throw_input(file, "light {}: 'intensity' must be finite and >= 0", i);
  }
  if (l.contains("samples")) {
    const double s = number(l, "samples", i, file);
    if (s != std::floor(s) || s < 16 || s > 65536)
      throw_input(file, "light {}: 'samples' must be an integer in 16..65536", i);
    e.samples = int(s);
  }
  if (l.contains("seed")) {
    const double s = number(l, "seed", i, file);
    if (s != std::floor(s) || s < 0 || s > 9007199254740992.0)
      throw_input(file, "light {}: 'seed' must be a non-negative integer", i);
    e.seed = uint64_t(s);
  }
  if (type == "environment") {
    e.kind = EnvKind::File;
    for (const char* k : {"sun", "turbidity"})
      if (l.contains(k))
        throw_input(file, "light {}: '{}' belongs to a sky, not an environment", i, k);
    if (!l.contains("file") || !l["file"].is_string() || l["file"].get<std::string>().empty())
      throw_input(file, "light {}: environment needs 'file' (an image path)", i);
    e.file = l["file"].get<std::string>();
    fs::path p(e.file);
    if (p.is_relative() && !file.empty()) p = fs::path(file).parent_path() / p;
    e.path = p.string();
    std::error_code ec;
    if (!fs::is_regular_file(p, ec))
      throw_input(file, "light {}: environment file '{}' not found ({})", i, e.file, e.path);
    e.layout = layout_of(e.path);
    auto img = std::make_shared<Image>(read_image(e.path));
    check_env_size(e.layout, img->width, img->height, e.path);
    if (img->nch() < 1) throw_input(e.path, "empty environment");
    const int nc = img->nch(), used = nc < 3 ? 1 : 3;
    for (size_t px = 0; px < img->npixels(); ++px)
      for (int c = 0; c < used; ++c) {
        const float v = img->data[px * nc + c];
        if (!std::isfinite(v) || v < 0)
          throw_input(e.path, "radiance at pixel ({}, {}) is {} (must be finite and >= 0)",
                      px % img->width, px / img->width, v);
      }
    e.image = std::move(img);
    e.hash = hash_file(e.path);
  } else {
    e.kind = EnvKind::Sky;
    if (l.contains("file")) throw_input(file, "light {}: a sky has no 'file'", i);
    if (!l.contains("sun")) throw_input(file, "light {}: sky needs 'sun' (toward the sun)", i);
    const json& s = l["sun"];
    if (!s.is_array() || s.size() != 3 || !s[0].is_number() || !s[1].is_number() ||
        !s[2].is_number())
      throw_input(file, "light {}: 'sun' must be an array of 3 numbers", i);
    e.sun = {s[0].get<double>(), s[1].get<double>(), s[2].get<double>()};
    if (l.contains("turbidity")) e.turbidity = number(l, "turbidity", i, file);
    try {
      PreethamSky sky(e.sun, e.turbidity, e.intensity, file);
      e.sun = sky.sun();
    } catch (const Error& err) {
      throw_input(file, "light {}: {}", i, err.what());
    }
  }
  return e;
}

}  // namespace

LightList parse_light_list(const json& j, const std::string& file) {
  if (!j.is_object() || !j.contains("lights") || !j["lights"].is_array())
    throw_input(file, "expected {{\"lights\": [...]}}");
  LightList out;
  // Sun paths stand for their suns and skies (sun_path.hpp); messages name the entry's index.
  const ExpandedLights ex = expand_sun_paths(j["lights"], file);
  for (size_t n = 0; n < ex.entries.size(); ++n) {
    const json& l = ex.entries[n];
    const size_t i = ex.origin[n];
    if (is_env_type(l)) {
      out.envs.push_back(parse_env(l, i, file));
    } else {
      // One entry at a time, so parse_lights' messages carry this list's index.
      try {
        json one = {{"lights", json::array({l})}};
        out.lights.push_back(parse_lights(one, file).at(0));
      } catch (const Error& err) {
        std::string what = err.what();
        const std::string p = "light 0:";
        if (what.rfind(p, 0) == 0) what = fmt::format("light {}:", i) + what.substr(p.size());
        const std::string types = "(directional, point, spot, rect or sun-path)";
        if (what.find(types) != std::string::npos)
          what.replace(what.find(types), types.size(),
                       "(directional, point, spot, rect, sun-path, environment or sky)");
        throw Error(err.code(), err.file(), what);
      }
    }
  }
  if (out.lights.empty() && out.envs.empty()) throw_input(file, "no lights");
  return out;
}

LightList read_light_list(const std::string& path) {
  return parse_light_list(read_json_file(path), path);
}

json env_light_to_json(const EnvLight& e) {
  json j;
  if (e.kind == EnvKind::File) {
    j["type"] = "environment";
    j["file"] = e.file;
    j["path"] = e.path;
    j["hash"] = e.hash;
    j["layout"] = env_layout_name(e.layout);
  } else {
    j["type"] = "sky";
    j["sun"] = {e.sun.x, e.sun.y, e.sun.z};
    j["turbidity"] = e.turbidity;
    j["model"] = "Preetham 1999 (sky.hpp)";
  }
  j["intensity"] = e.intensity;
  j["samples"] = e.samples;
  j["seed"] = e.seed;
  return j;
}

struct EnvRadiance::Impl {
  const EnvLight* env = nullptr;
  std::optional<PreethamSky> sky;
  PanoramaSpec spec;
  glm::vec3 texel(int x, int y) const {
    const Image& im = *env->image;
    const float* p = im.px(x, y);
    return im.nch() < 3 ? glm::vec3(p[0]) : glm::vec3(p[0], p[1], p[2]);
  }
};

EnvRadiance::EnvRadiance(const EnvLight& env) : impl_(std::make_unique<Impl>()) {
  impl_->env = &env;
  if (env.kind == EnvKind::Sky) {
    impl_->sky.emplace(env.sun, env.turbidity, env.intensity);
  } else {
    if (!env.image) throw_input(env.path, "environment image not loaded");
    impl_->spec = PanoramaSpec{Mapping::Equirect, env.image->width, env.image->height};
  }
}

EnvRadiance::~EnvRadiance() = default;

glm::vec3 EnvRadiance::operator()(const glm::vec3& w) const {
  const Impl& m = *impl_;
  if (m.sky) return glm::vec3(m.sky->radiance(glm::dvec3(w)));
  const Image& im = *m.env->image;
  const int W = im.width, H = im.height;
  int x = 0, y = 0;
  switch (m.env->layout) {
    case EnvLayout::Equirect: {
      const std::optional<glm::dvec2> uv = m.spec.project(glm::dvec3(w));
      if (!uv) return glm::vec3(0.0f);
      x = std::clamp(int(std::floor(uv->x)), 0, W - 1);
      y = std::clamp(int(std::floor(uv->y)), 0, H - 1);
      break;
    }
    case EnvLayout::ExrLatLong: {
      // Imf::LatLongMap::pixelPosition: latitude β = asin(ω.y) on rows from +π/2 (y = 0) to
      // −π/2 (y = H − 1), longitude λ = atan2(ω.x, ω.z) on columns from +π (x = 0) to −π.
      const double beta = std::asin(std::clamp(double(w.y), -1.0, 1.0));
      const double lambda = std::atan2(double(w.x), double(w.z));
      const double pi = 3.14159265358979323846;
      x = std::clamp(int(std::lround((W - 1) * (1.0 - (lambda + pi) / (2 * pi)))), 0, W - 1);
      y = std::clamp(int(std::lround((H - 1) * (0.5 - beta / pi))), 0, H - 1);
      break;
    }
    case EnvLayout::ExrCube: {
      glm::dvec2 pif;
      const CubeFace f = exr_cube_face_and_position(glm::dvec3(w), W, pif);
      const glm::dvec2 q = glm::clamp(glm::round(pif), glm::dvec2(0.0), glm::dvec2(W - 1));
      const glm::dvec2 px = exr_cube_pixel_position(f, W, q);
      x = std::clamp(int(std::lround(px.x)), 0, W - 1);
      y = std::clamp(int(std::lround(px.y)), 0, H - 1);
      break;
    }
  }
  return float(m.env->intensity) * m.texel(x, y);
}

bool EnvRadiance::sun(Light& out) const {
  if (!impl_->sky) return false;
  out = impl_->sky->sun_light();
  return true;
}

}  // namespace pano
