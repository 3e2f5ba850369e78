// panorelight — the occluder proxy (occluders.bin): the scene's geometry that can cast a
// shadow onto the panorama, small enough to ship with a relightable panorama and trace at
// relight time. Written by pano-bake beside pointlight.bin, stamped with the bake hash.
//
// What it holds (built by build_occluders from the loaded scene):
//   - opaque: every triangle of a material that is not alpha-masked (OPAQUE and BLEND, which
//     the bake's shadow rays treat as opaque), welded by position and simplified with
//     meshoptimizer's meshopt_simplify to a target error given in metres, in cells of 2 m
//     (a triangle's by its centroid) with their borders locked, each converted to its relative
//     error by its own meshopt_simplifyScale (the simplifier's float quadrics round away errors
//     below ~1e-4 of the extent it is given; the error reached, in metres, is stated),
//     positions welded on a 10 µm grid first;
//   - masked: the triangles of alpha-masked (MASK) materials as they are (meshoptimizer 0.18
//     has no UV-aware simplifier), welded by (position, UV, alpha): their base-colour UVs
//     after KHR_texture_transform, the alpha factor per vertex (baseColorFactor.a · COLOR_0.a)
//     and, per triangle, its material's cutoff and alpha mask;
//   - masks: the base-colour textures' alpha channels (4-channel textures only: the others
//     have alpha 1), reduced to at most kMaxMaskSize texels a side with OpenImageIO's box resize
//     and stored as u8 (round(255·a)), with the texture's wrap modes and filter.
// Every scene triangle is kept (a triangle any directional light can cast onto some pixel is
// not bounded more cheaply than that: the bake's shadow rays see the whole scene too). A
// surface point of a masked triangle lets light through where alpha · mask(uv) < cutoff, as
// the bake's shadow rays do (raytrace.cpp).
//
// occluders.bin (core/blob.hpp, magic "PANOOC01"): meta = {bake_hash, target_error_m, error_m,
// error_relative, simplify_scale, source_triangles, counts, masked_materials, masks}; arrays
// "opaque.vertices" and "masked.vertices" (meshopt_encodeVertexBuffer of 12- and 24-byte
// vertices), "opaque.indices" and "masked.indices" (meshopt_encodeIndexBuffer: the triangles'
// order and winding kept, their corners possibly rotated), both then zstd
// as every blob array; "masked.material" (u32 per masked triangle); "mask.<i>" (u8 texels, row
// 0 = v = 0). The reader checks every count, index, material and mask against the meta, and
// that positions, UVs and alphas are finite: a corrupt file is Error BadInput naming it.
#pragma once
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "panorelight/scene/scene.hpp"

namespace pano {

inline constexpr const char* kOccludersFile = "occluders.bin";
inline constexpr int kMaxMaskSize = 256;

struct MaskedVertex {
  glm::vec3 p{0};
  glm::vec2 uv{0};  // the base-colour texture's UV after its transform
  float alpha = 1;  // baseColorFactor.a · COLOR_0.a
};
static_assert(sizeof(MaskedVertex) == 24);

struct MaskedMaterial {
  float cutoff = 0.5f;
  int32_t mask = -1;  // index into OccluderProxy::masks, −1: alpha from the vertices only
};

struct OccluderProxy {
  std::string bake_hash;
  double target_error_m = 0;  // asked of the simplifier, metres
  double error_m = 0;         // reached (meshopt's result error · its cell's scale), the most
                              // of any cell, metres
  double simplify_scale = 0;  // meshopt_simplifyScale of a cell's vertices, the most of any
  uint64_t source_triangles = 0;
  std::vector<glm::vec3> positions;  // opaque
  std::vector<uint32_t> indices;     // opaque, 3 per triangle
  std::vector<MaskedVertex> masked_vertices;
  std::vector<uint32_t> masked_indices;   // 3 per triangle
  std::vector<uint32_t> masked_material;  // per masked triangle: into masked_materials
  std::vector<MaskedMaterial> masked_materials;
  std::vector<Texture> masks;  // 1 channel: alpha (u8 on disk)
  size_t triangles() const { return indices.size() / 3; }
  size_t masked_triangles() const { return masked_indices.size() / 3; }
  // alpha · mask at barycentrics (u, v) of masked triangle t (the bake's surface_alpha).
  float masked_alpha(size_t t, float u, float v) const;
  bool lets_light_through(size_t t, float u, float v) const {
    return masked_alpha(t, u, v) < masked_materials[masked_material[t]].cutoff;
  }
};

// The proxy as a Scene for RayTracer (raytrace.hpp), whose shadow rays then see what the bake's
// see of the proxy: material 0 opaque double-sided (the opaque triangles, first), materials
// 1.. the masked ones (MASK, their cutoff, double-sided; the mask as an alpha_only texture,
// sampled as (1, 1, 1, mask), COLOR_0.a the vertex alpha). Triangle t of the proxy's masked list is
// triangle triangles() + t of the scene. `part` keeps only the opaque or only the masked triangles
// (every vertex and material stays, so triangle indices into positions are the same): a shadow ray
// is blocked by All exactly when it is blocked by Opaque or by Masked, and the opaque BVH alone,
// without a filter call per masked candidate, is the cheap first test (relight/proxy_shadows).
enum class OccluderPart { All, Opaque, Masked };
Scene occluder_scene(const OccluderProxy& p, OccluderPart part = OccluderPart::All);

// `target_error_m` ≥ 0: the simplifier's deviation bound in metres (0: weld only).
OccluderProxy build_occluders(const Scene& scene, double target_error_m,
                              const std::string& bake_hash);
// Writes occluders.bin atomically; `meta` (provenance, conventions) is stored with the counts.
// Returns the bytes written.
uint64_t write_occluders(const std::string& path, const OccluderProxy& p,
                         nlohmann::ordered_json meta);
// Throws Error IO (missing) or BadInput naming the file (magic, counts, indices, values).
OccluderProxy read_occluders(const std::string& path);
// read_occluders, refused (BadInput naming the file) unless it is from bake `bake_hash`.
OccluderProxy read_occluders(const std::string& path, const std::string& bake_hash);

}  // namespace pano
