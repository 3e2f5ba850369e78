// Panorama mappings (panorama.hpp).
#include "panorelight/math/panorama.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <glm/matrix.hpp>

#include "panorelight/core/error.hpp"
#include "panorelight/core/parse.hpp"

namespace pano {

constexpr double kPi = std::numbers::pi;

Mapping parse_mapping(const std::string& s) {
  if (s == "equirect") return Mapping::Equirect;
  if (s == "cylindrical") return Mapping::Cylindrical;
  throw_usage("unknown mapping '{}' (equirect or cylindrical)", s);
}

std::string mapping_name(Mapping m) {
  return m == Mapping::Equirect ? "equirect" : "cylindrical";
}

glm::dvec3 PanoramaSpec::direction(double u, double v) const {
  const glm::dvec3 d = local_direction(u, v);
  return oriented() ? orientation * d : d;  // the identity keeps the bits (and signed zeros)
}

glm::dvec3 PanoramaSpec::local_direction(double u, double v) const {
  double phi = 2.0 * kPi * u / width - kPi;
  if (mapping == Mapping::Equirect) {
    double e = kPi / 2 - kPi * v / height;
    return {std::sin(phi) * std::cos(e), std::sin(e), -std::cos(phi) * std::cos(e)};
  }
  double h = (height / 2.0 - v) * 2.0 * kPi / width;
  glm::dvec3 d(std::sin(phi), h, -std::cos(phi));
  return d / std::sqrt(1.0 + h * h);
}

std::optional<glm::dvec2> PanoramaSpec::project(const glm::dvec3& d) const {
  return project_local(oriented() ? glm::transpose(orientation) * d : d);
}

std::optional<glm::dvec2> PanoramaSpec::project_local(const glm::dvec3& d) const {
  double r = std::sqrt(d.x * d.x + d.z * d.z);
  double len = std::sqrt(r * r + d.y * d.y);
  if (!(len > 0)) return std::nullopt;
  double phi = std::atan2(d.x, -d.z);  // (−π, π]
  double u = (phi + kPi) / (2.0 * kPi) * width;
  if (u >= width) u -= width;
  if (mapping == Mapping::Equirect) {
    double e = std::asin(std::clamp(d.y / len, -1.0, 1.0));
    return glm::dvec2(u, (kPi / 2 - e) / kPi * height);
  }
  if (!(r > 0)) return std::nullopt;
  double h = d.y / r;
  double v = height / 2.0 - h * width / (2.0 * kPi);
  if (v < 0 || v > height) return std::nullopt;
  return glm::dvec2(u, v);
}

std::string rotation_problem(const glm::dmat3& r) {
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < 3; ++i)
      if (!std::isfinite(r[c][i])) return "not finite";
  const glm::dmat3 e = glm::transpose(r) * r - glm::dmat3(1.0);
  double worst = 0;
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < 3; ++i) worst = std::max(worst, std::abs(e[c][i]));
  if (worst > 1e-9) return fmt::format("not orthonormal (|RᵀR − I| = {:.3g})", worst);
  if (glm::determinant(r) < 0) return "a reflection (determinant −1), not a rotation";
  return "";
}

void parse_size(const std::string& s, int& w, int& h) {
  parse_wxh(s, w, h, "size", 16384, "1024x256");
}

}  // namespace pano
