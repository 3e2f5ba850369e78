// Materials at a hit and BRDF parameters (shading.hpp).
#include "panorelight/bake/shading.hpp"

#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include <algorithm>
#include <cmath>

namespace pano {

namespace {

template <typename T>
T interp(const std::vector<T>& a, const glm::uvec3& i, float u, float v, const T& dflt) {
  if (a.empty() || std::max({i.x, i.y, i.z}) >= a.size()) return dflt;
  return a[i.x] * (1.0f - u - v) + a[i.y] * u + a[i.z] * v;
}

glm::vec2 uv_at(const Scene& s, const glm::uvec3& i, float u, float v, int set) {
  return interp(set == 1 ? s.uv1 : s.uv0, i, u, v, glm::vec2(0.0f));
}

// Texture lookup, or `dflt` when the reference is empty or dangling.
glm::vec4 tex(const Scene& s, const TextureRef& r, const glm::uvec3& i, float u, float v,
              const glm::vec4& dflt = glm::vec4(1.0f)) {
  if (r.texture < 0 || size_t(r.texture) >= s.textures.size()) return dflt;
  return s.textures[r.texture].sample(r.apply(uv_at(s, i, u, v, r.texcoord)));
}

}  // namespace

float surface_alpha(const Scene& s, uint32_t tri, float u, float v) {
  const glm::uvec3& i = s.triangles[tri];
  const Material& m = s.materials[s.triangle_material[tri]];
  float a = m.base_color_factor.w * interp(s.colors, i, u, v, glm::vec4(1.0f)).w;
  if (m.base_color_texture.texture >= 0) a *= tex(s, m.base_color_texture, i, u, v).w;
  return a;
}

SurfacePoint eval_surface(const Scene& s, const Hit& hit, const glm::vec3& view) {
  SurfacePoint sp;
  const glm::uvec3& i = s.triangles[hit.triangle];
  const Material& m = s.materials[s.triangle_material[hit.triangle]];
  const float u = hit.u, v = hit.v;

  float ngl = glm::length(hit.ng);
  glm::vec3 ng = ngl > 0.0f ? hit.ng / ngl : glm::vec3(0, 0, 1);
  bool back = glm::dot(ng, view) < 0.0f;  // only double-sided back faces reach here

  glm::vec3 n = interp(s.normals, i, u, v, ng);
  float nl = glm::length(n);
  n = nl > 0.0f ? n / nl : ng;
  if (m.normal_texture.texture >= 0 && !s.tangents.empty()) {
    glm::vec4 t4 = interp(s.tangents, i, u, v, glm::vec4(0.0f));
    glm::vec3 t = glm::vec3(t4) - n * glm::dot(n, glm::vec3(t4));  // Gram–Schmidt
    float tl = glm::length(t);
    if (tl > 1e-8f) {
      t /= tl;
      glm::vec3 b = glm::cross(n, t) * (t4.w < 0.0f ? -1.0f : 1.0f);
      glm::vec4 c = tex(s, m.normal_texture, i, u, v, glm::vec4(0.5f, 0.5f, 1.0f, 1.0f));
      glm::vec3 tn(2.0f * c.x - 1.0f, 2.0f * c.y - 1.0f, 2.0f * c.z - 1.0f);
      tn.x *= m.normal_scale;
      tn.y *= m.normal_scale;
      glm::vec3 mapped = t * tn.x + b * tn.y + n * tn.z;
      float ml = glm::length(mapped);
      if (ml > 1e-8f) n = mapped / ml;
    }
  }
  if (back) {
    ng = -ng;
    n = -n;
  }
  sp.ng = ng;
  sp.n = n;

  glm::vec4 col = interp(s.colors, i, u, v, glm::vec4(1.0f));
  glm::vec4 bc = m.base_color_factor * col;
  if (m.base_color_texture.texture >= 0) bc *= tex(s, m.base_color_texture, i, u, v);
  sp.base_color = glm::vec3(bc);
  sp.alpha = bc.w;

  float metallic = m.metallic_factor, rough = m.roughness_factor;
  if (m.metallic_roughness_texture.texture >= 0) {
    glm::vec4 mr = tex(s, m.metallic_roughness_texture, i, u, v);
    rough *= mr.y;
    metallic *= mr.z;
  }
  sp.metallic = std::clamp(metallic, 0.0f, 1.0f);
  sp.roughness = std::clamp(rough, 0.0f, 1.0f);

  glm::vec3 em = m.emissive_factor * m.emissive_strength;
  if (m.emissive_texture.texture >= 0) em *= glm::vec3(tex(s, m.emissive_texture, i, u, v));
  sp.emissive = em;

  float spec = m.specular_factor;
  if (m.specular_texture.texture >= 0) spec *= tex(s, m.specular_texture, i, u, v).w;
  glm::vec3 sc = m.specular_color_factor;
  if (m.specular_color_texture.texture >= 0)
    sc *= glm::vec3(tex(s, m.specular_color_texture, i, u, v));
  sp.specular = std::max(spec, 0.0f);
  sp.specular_color = glm::max(sc, glm::vec3(0.0f));
  sp.ior = m.ior;
  return sp;
}

BrdfParams brdf_params(const SurfacePoint& s) {
  BrdfParams p;
  p.base_color = s.base_color;
  // ior = 0 or ∞ (the specular-glossiness conversion): reflectance 1.
  float r = 1.0f;
  if (std::isfinite(s.ior) && s.ior > 0.0f) {
    r = (s.ior - 1.0f) / (s.ior + 1.0f);
    r *= r;
  }
  p.f0 = glm::min(r * s.specular_color, glm::vec3(1.0f));
  p.specular = s.specular;
  p.metallic = s.metallic;
  float a = std::max(s.roughness * s.roughness, kMinAlpha);
  p.alpha2 = a * a;
  return p;
}

}  // namespace pano
