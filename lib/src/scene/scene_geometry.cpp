// panorelight — generated vertex normals and tangents (scene.hpp).
//
// Normals: the sum over incident triangles of the unnormalised face normal cross(b-a, c-a)
// (i.e. area-weighted), normalised; counter-clockwise triangles face their normal.
// Tangents: per triangle, T = dP/du and B = -dP/dv (glTF UV has v down, so -v is the
// texture-space "up" of a normal map, as in MikkTSpace on v-up UVs), summed per vertex;
// T is Gram-Schmidt-orthogonalised against N, and w = +1 when cross(N, T) points along the
// summed B, else -1 (bitangent = cross(N, T) * w). Vertices without usable UVs get an
// arbitrary unit tangent orthogonal to N and w = +1.
#include <glm/geometric.hpp>

#include <cmath>

#include "gltf_internal.hpp"

namespace pano::gltf {

std::vector<glm::vec3> vertex_normals(const std::vector<glm::vec3>& pos,
                                      const std::vector<glm::uvec3>& tris) {
  std::vector<glm::dvec3> acc(pos.size(), glm::dvec3(0));
  for (const auto& t : tris) {
    glm::dvec3 a(pos[t.x]), b(pos[t.y]), c(pos[t.z]);
    glm::dvec3 n = glm::cross(b - a, c - a);
    acc[t.x] += n;
    acc[t.y] += n;
    acc[t.z] += n;
  }
  std::vector<glm::vec3> out(pos.size(), glm::vec3(0));
  for (size_t i = 0; i < pos.size(); ++i) {
    double l = glm::length(acc[i]);
    if (l > 0 && std::isfinite(l)) out[i] = glm::vec3(acc[i] / l);
  }
  return out;
}

static glm::vec3 any_orthogonal(glm::vec3 n) {
  glm::vec3 a = std::fabs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
  glm::vec3 t = glm::cross(a, n);
  float l = glm::length(t);
  return l > 0 ? t / l : glm::vec3(1, 0, 0);
}

std::vector<glm::vec4> vertex_tangents(const std::vector<glm::vec3>& pos,
                                       const std::vector<glm::vec3>& nrm,
                                       const std::vector<glm::vec2>& uv,
                                       const std::vector<glm::uvec3>& tris) {
  std::vector<glm::dvec3> tacc(pos.size(), glm::dvec3(0)), bacc(pos.size(), glm::dvec3(0));
  if (uv.size() == pos.size()) {
    for (const auto& t : tris) {
      glm::dvec3 e1 = glm::dvec3(pos[t.y]) - glm::dvec3(pos[t.x]);
      glm::dvec3 e2 = glm::dvec3(pos[t.z]) - glm::dvec3(pos[t.x]);
      // Texture-space coordinates (u, -v): v' = -v points "up" in the image.
      double du1 = double(uv[t.y].x) - uv[t.x].x, dv1 = -(double(uv[t.y].y) - uv[t.x].y);
      double du2 = double(uv[t.z].x) - uv[t.x].x, dv2 = -(double(uv[t.z].y) - uv[t.x].y);
      double r = du1 * dv2 - du2 * dv1;
      if (r == 0 || !std::isfinite(r)) continue;
      glm::dvec3 T = (e1 * dv2 - e2 * dv1) / r;
      glm::dvec3 B = (e2 * du1 - e1 * du2) / r;
      for (uint32_t v : {t.x, t.y, t.z}) {
        tacc[v] += T;
        bacc[v] += B;
      }
    }
  }
  std::vector<glm::vec4> out(pos.size());
  for (size_t i = 0; i < pos.size(); ++i) {
    glm::dvec3 n(nrm[i]);
    glm::dvec3 t = tacc[i] - n * glm::dot(n, tacc[i]);
    double l = glm::length(t);
    if (!(l > 1e-20) || !std::isfinite(l)) {
      out[i] = glm::vec4(any_orthogonal(nrm[i]), 1.0f);
      continue;
    }
    t /= l;
    float w = glm::dot(glm::cross(n, t), bacc[i]) < 0 ? -1.0f : 1.0f;
    out[i] = glm::vec4(glm::vec3(t), w);
  }
  return out;
}

}  // namespace pano::gltf
