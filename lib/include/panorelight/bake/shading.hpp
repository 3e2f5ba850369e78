// panorelight — shading: glTF 2.0 metallic-roughness materials evaluated at a ray hit, and the
// BRDF of the glTF 2.0 specification, Appendix B, with KHR_materials_specular (and the IOR of
// KHR_materials_ior):
//   α = roughness²  (clamped to ≥ kMinAlpha so point and directional lights stay finite)
//   D = α² χ⁺(N·H) / (π ((N·H)²(α² − 1) + 1)²)                        (GGX / Trowbridge–Reitz)
//   V = 1 / ((|N·L| + √(α² + (1 − α²)(N·L)²)) (|N·V| + √(α² + (1 − α²)(N·V)²)))
//                                                         (Smith height-correlated visibility)
//   specular_brdf = V·D,   diffuse_brdf = baseColor/π   (evaluated by shade/brdf.hpp brdf_cos)
//   dielectric (KHR_materials_specular's fresnel_mix):
//     f0 = min(((ior − 1)/(ior + 1))² · specularColor, 1),  F = f0 + (1 − f0)(1 − |V·H|)⁵
//     dielectric_brdf = (1 − specular · max(F)) · diffuse_brdf + specular · F · specular_brdf
//     where specular = specularFactor · specularTexture.a and specularColor =
//     specularColorFactor · specularColorTexture.rgb
//   metal (conductor_fresnel): metal_brdf = specular_brdf · (baseColor + (1 − baseColor)(1 −
//   |V·H|)⁵) f_r = mix(dielectric_brdf, metal_brdf, metallic)
// Units (DESIGN.md): the value under a light is π · f_r · (N·L) · colour · intensity (·falloff),
// so a white Lambertian surface facing a unit directional light has value 1. Back-lit
// (N·L ≤ 0) gives 0. V is the unit vector toward the eye (−ray direction).
//
// Material inputs at a hit: baseColor = factor · texture (sRGB-decoded by the loader) ·
// COLOR_0; alpha = factor.a · texture.a · COLOR_0.a; metallic = factor · texture.B; roughness =
// factor · texture.G; emissive = emissive_factor · emissive texture · emissive_strength (written
// to emissive.exr only, never part of a per-light value). Normal textures are tangent-space:
// n = normalize(T·x·s + B·y·s + N·z) with (x, y, z) = 2·texel − 1, s = normal_scale,
// B = (N × T)·w, from the Scene's interpolated normals and tangents. Double-sided materials
// seen from the back (Ng·V < 0) have their geometric and shading normals flipped toward the
// viewer.
#pragma once
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>

#include "panorelight/bake/raytrace.hpp"
#include "panorelight/scene/scene.hpp"
#include "panorelight/shade/brdf.hpp"

namespace pano {

inline constexpr float kMinAlpha = 1e-3f;  // GGX α floor (roughness ≈ 0.032)

// The material at a hit, seen from `view` (unit, toward the eye).
struct SurfacePoint {
  glm::vec3 n{0, 0, 1};   // unit shading normal (normal-mapped, faced toward the viewer's side)
  glm::vec3 ng{0, 0, 1};  // unit geometric normal on the viewer's side
  glm::vec3 base_color{1};
  float alpha = 1;
  float metallic = 1, roughness = 1;
  glm::vec3 emissive{0};
  glm::vec3 specular_color{1};
  float specular = 1;
  float ior = 1.5f;
};

// Base-colour alpha at barycentrics (u, v) of triangle `tri` (for alpha MASK filters).
float surface_alpha(const Scene& scene, uint32_t tri, float u, float v);

SurfacePoint eval_surface(const Scene& scene, const Hit& hit, const glm::vec3& view);

BrdfParams brdf_params(const SurfacePoint& s);

}  // namespace pano
