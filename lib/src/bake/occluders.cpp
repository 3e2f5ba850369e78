// The occluder proxy from a loaded scene (bake/occluders.hpp): the opaque triangles welded and
// simplified by meshoptimizer, the alpha-masked ones kept with their UVs, alphas and masks.
#include "panorelight/bake/occluders.hpp"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <meshoptimizer.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

namespace pano {

namespace {

// Positions are welded on a grid of kWeldCell metres: corners a scene computes twice for two
// faces (o + e_u of one quad, o' of the next) differ in their last bits, and unwelded they
// are borders the simplifier cannot collapse.
constexpr double kWeldCell = 1e-5;

glm::vec3 snap(const glm::vec3& p) {
  auto s = [](float x) { return float(std::nearbyint(double(x) / kWeldCell) * kWeldCell); };
  return {s(p.x), s(p.y), s(p.z)};
}

// The opaque triangles' corners as an indexed mesh, welded by their snapped positions
// (meshopt_generateVertexRemap compares the vertices' bytes).
void weld_positions(const Scene& s, const std::vector<uint32_t>& corners,
                    std::vector<glm::vec3>& pos, std::vector<uint32_t>& idx) {
  std::vector<glm::vec3> flat(corners.size());
  for (size_t i = 0; i < corners.size(); ++i) flat[i] = snap(s.positions[corners[i]]);
  std::vector<uint32_t> remap(flat.size());
  const size_t n = meshopt_generateVertexRemap(remap.data(), nullptr, flat.size(), flat.data(),
                                               flat.size(), sizeof(glm::vec3));
  pos.resize(n);
  idx.resize(flat.size());
  meshopt_remapVertexBuffer(pos.data(), flat.data(), flat.size(), sizeof(glm::vec3), remap.data());
  meshopt_remapIndexBuffer(idx.data(), nullptr, flat.size(), remap.data());
}

// meshopt_simplify scales the positions it is given into the unit cube and sums its error
// quadrics in float, so errors much below ~1e-4 of that extent are rounded away (the courtyard,
// 60 m, simplified whole "to 0 m": triangles 4 mm off the surface, at 5 mm: over a centimetre).
// The triangles are therefore simplified in cells of kSimplifyCell metres (by centroid), each
// with its own scale and its border edges locked (meshopt_SimplifyLockBorder: neighbouring
// cells still meet, no cracks); cells in (z, y, x) order, so the same scene gives the same bytes.
constexpr double kSimplifyCell = 2.0;

std::vector<uint32_t> simplify_cells(const std::vector<glm::vec3>& pos,
                                     const std::vector<uint32_t>& idx, double target_error_m,
                                     OccluderProxy& p) {
  std::map<std::array<int64_t, 3>, std::vector<uint32_t>> cells;  // key (z, y, x) → triangles
  for (size_t t = 0; t < idx.size() / 3; ++t) {
    const glm::dvec3 c = (glm::dvec3(pos[idx[t * 3]]) + glm::dvec3(pos[idx[t * 3 + 1]]) +
                          glm::dvec3(pos[idx[t * 3 + 2]])) /
                         3.0;
    const auto cell = [](double x) { return int64_t(std::floor(x / kSimplifyCell)); };
    cells[{cell(c.z), cell(c.y), cell(c.x)}].push_back(uint32_t(t));
  }
  std::vector<uint32_t> out;
  out.reserve(idx.size());
  std::vector<int64_t> local_of(pos.size(), -1);
  std::vector<uint32_t> global, local, simplified;
  std::vector<glm::vec3> lpos;
  p.simplify_scale = 0, p.error_m = 0;
  for (const auto& [key, tris] : cells) {
    global.clear(), local.clear(), lpos.clear();
    for (uint32_t t : tris)
      for (int k = 0; k < 3; ++k) {
        const uint32_t g = idx[size_t(t) * 3 + size_t(k)];
        if (local_of[g] < 0) {
          local_of[g] = int64_t(global.size());
          global.push_back(g);
          lpos.push_back(pos[g]);
        }
        local.push_back(uint32_t(local_of[g]));
      }
    for (uint32_t g : global) local_of[g] = -1;
    const double scale = meshopt_simplifyScale(&lpos[0].x, lpos.size(), sizeof(glm::vec3));
    const float rel = scale > 0 ? float(target_error_m / scale) : 0.0f;
    simplified.resize(local.size());
    float reached = 0;
    simplified.resize(meshopt_simplify(simplified.data(), local.data(), local.size(), &lpos[0].x,
                                       lpos.size(), sizeof(glm::vec3), 0, rel,
                                       meshopt_SimplifyLockBorder, &reached));
    p.simplify_scale = std::max(p.simplify_scale, scale);
    p.error_m = std::max(p.error_m, double(reached) * scale);
    for (uint32_t i : simplified) out.push_back(global[i]);
  }
  return out;
}

// The alpha channel of a 4-channel texture, reduced to at most kMaxMaskSize a side (OIIO's
// resize with a box filter: area averages, no ringing across the cutoff), then quantised to u8
// and back (the values the file holds).
Texture reduce_mask(const Texture& t) {
  Texture m;
  m.channels = 1;
  m.wrap_s = t.wrap_s, m.wrap_t = t.wrap_t, m.nearest = t.nearest;
  std::vector<float> alpha(size_t(t.width) * size_t(t.height));
  for (size_t i = 0; i < alpha.size(); ++i) alpha[i] = t.data[i * 4 + 3];
  const int big = std::max(t.width, t.height);
  if (big <= kMaxMaskSize) {
    m.width = t.width, m.height = t.height;
    m.data = std::move(alpha);
  } else {
    m.width = std::max(1, int(std::lround(double(t.width) * kMaxMaskSize / big)));
    m.height = std::max(1, int(std::lround(double(t.height) * kMaxMaskSize / big)));
    const OIIO::ImageBuf src(OIIO::ImageSpec(t.width, t.height, 1, OIIO::TypeDesc::FLOAT),
                             alpha.data());
    const OIIO::ImageBuf dst =
        OIIO::ImageBufAlgo::resize(src, "box", 0, OIIO::ROI(0, m.width, 0, m.height, 0, 1, 0, 1));
    m.data.resize(size_t(m.width) * size_t(m.height));
    dst.get_pixels(OIIO::ROI(0, m.width, 0, m.height, 0, 1, 0, 1), OIIO::TypeDesc::FLOAT,
                   m.data.data());
  }
  for (float& a : m.data) a = float(std::lround(std::clamp(a, 0.0f, 1.0f) * 255.0f)) / 255.0f;
  return m;
}

}  // namespace

float OccluderProxy::masked_alpha(size_t t, float u, float v) const {
  const MaskedVertex& a = masked_vertices[masked_indices[t * 3]];
  const MaskedVertex& b = masked_vertices[masked_indices[t * 3 + 1]];
  const MaskedVertex& c = masked_vertices[masked_indices[t * 3 + 2]];
  const float w = 1.0f - u - v;
  float alpha = a.alpha * w + b.alpha * u + c.alpha * v;
  const int32_t m = masked_materials[masked_material[t]].mask;
  if (m >= 0) alpha *= masks[size_t(m)].sample(a.uv * w + b.uv * u + c.uv * v).x;
  return alpha;
}

Scene occluder_scene(const OccluderProxy& p, OccluderPart part) {
  Scene s;
  Material opaque;
  opaque.double_sided = true;
  s.materials.push_back(opaque);
  for (const Texture& m : p.masks) {
    Texture t = m;
    t.alpha_only = true;
    s.textures.push_back(std::move(t));
  }
  for (const MaskedMaterial& mm : p.masked_materials) {
    Material m;
    m.double_sided = true;
    m.alpha_mode = AlphaMode::Mask;
    m.alpha_cutoff = mm.cutoff;
    m.base_color_texture.texture = mm.mask;
    s.materials.push_back(m);
  }
  const size_t nv = p.positions.size();
  s.positions = p.positions;
  s.uv0.assign(nv, glm::vec2(0.0f));
  s.colors.assign(nv, glm::vec4(1.0f));
  for (const MaskedVertex& v : p.masked_vertices) {
    s.positions.push_back(v.p);
    s.uv0.push_back(v.uv);
    s.colors.push_back({1.0f, 1.0f, 1.0f, v.alpha});
  }
  for (size_t t = 0; t < p.triangles() && part != OccluderPart::Masked; ++t) {
    s.triangles.push_back({p.indices[t * 3], p.indices[t * 3 + 1], p.indices[t * 3 + 2]});
    s.triangle_material.push_back(0);
  }
  const uint32_t o = uint32_t(nv);
  for (size_t t = 0; t < p.masked_triangles() && part != OccluderPart::Opaque; ++t) {
    s.triangles.push_back({o + p.masked_indices[t * 3], o + p.masked_indices[t * 3 + 1],
                           o + p.masked_indices[t * 3 + 2]});
    s.triangle_material.push_back(1 + p.masked_material[t]);
  }
  return s;
}

OccluderProxy build_occluders(const Scene& s, double target_error_m, const std::string& bake_hash) {
  OccluderProxy p;
  p.bake_hash = bake_hash;
  p.target_error_m = target_error_m;
  p.source_triangles = s.triangles.size();

  std::vector<uint32_t> opaque;
  std::vector<MaskedVertex> corners;
  std::map<uint32_t, uint32_t> material_of;  // scene material → masked material
  std::map<int, int32_t> mask_of;            // scene texture → mask
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    const glm::uvec3& tri = s.triangles[t];
    const uint32_t mi = s.triangle_material[t];
    const Material& m = s.materials[mi];
    if (m.alpha_mode != AlphaMode::Mask) {
      opaque.insert(opaque.end(), {tri.x, tri.y, tri.z});
      continue;
    }
    auto [it, fresh] = material_of.try_emplace(mi, uint32_t(p.masked_materials.size()));
    if (fresh) {
      MaskedMaterial mm;
      mm.cutoff = m.alpha_cutoff;
      const int ti = m.base_color_texture.texture;
      if (ti >= 0 && size_t(ti) < s.textures.size() && s.textures[size_t(ti)].channels == 4) {
        auto [mt, new_mask] = mask_of.try_emplace(ti, int32_t(p.masks.size()));
        if (new_mask) p.masks.push_back(reduce_mask(s.textures[size_t(ti)]));
        mm.mask = mt->second;
      }
      p.masked_materials.push_back(mm);
    }
    p.masked_material.push_back(it->second);
    const TextureRef& r = m.base_color_texture;
    for (uint32_t v : {tri.x, tri.y, tri.z}) {
      MaskedVertex c;
      c.p = s.positions[v];
      const std::vector<glm::vec2>& uv = r.texcoord == 1 ? s.uv1 : s.uv0;
      c.uv = r.apply(v < uv.size() ? uv[v] : glm::vec2(0.0f));
      c.alpha = m.base_color_factor.w * (v < s.colors.size() ? s.colors[v].w : 1.0f);
      corners.push_back(c);
    }
  }

  // Opaque: weld, simplify cell by cell to the error bound, compact.
  std::vector<glm::vec3> pos;
  std::vector<uint32_t> idx;
  weld_positions(s, opaque, pos, idx);
  if (!idx.empty()) {
    std::vector<uint32_t> out = simplify_cells(pos, idx, target_error_m, p);
    p.positions.resize(pos.size());
    p.positions.resize(meshopt_optimizeVertexFetch(p.positions.data(), out.data(), out.size(),
                                                   pos.data(), pos.size(), sizeof(glm::vec3)));
    p.indices = std::move(out);
  }

  // Masked: weld by (position, UV, alpha).
  if (!corners.empty()) {
    std::vector<uint32_t> remap(corners.size());
    const size_t n =
        meshopt_generateVertexRemap(remap.data(), nullptr, corners.size(), corners.data(),
                                    corners.size(), sizeof(MaskedVertex));
    p.masked_vertices.resize(n);
    p.masked_indices.resize(corners.size());
    meshopt_remapVertexBuffer(p.masked_vertices.data(), corners.data(), corners.size(),
                              sizeof(MaskedVertex), remap.data());
    meshopt_remapIndexBuffer(p.masked_indices.data(), nullptr, corners.size(), remap.data());
  }
  return p;
}

}  // namespace pano
