// panorelight — load_scene (scene.hpp): the node hierarchy flattened into world-space
// triangles.
//
// Hierarchy: every child index in range, at most one parent per node, no cycles (a node not
// reachable from a parentless node lies on a cycle), traversed iteratively (no recursion, so
// deep files cannot overflow the stack) up to LoadOptions::max_node_depth. World matrices are
// composed in double; a node's matrix, or T * R * S, must be finite.
// Primitives: TRIANGLES (4, the default), TRIANGLE_STRIP (5: triangle i = v_i, v_{i+1+i%2},
// v_{i+2-i%2}) and TRIANGLE_FAN (6: v_{i+1}, v_{i+2}, v_0), indexed or not; POINTS/LINES modes
// are skipped. Morph targets and skins are ignored (the base mesh in its node's transform).
// A negative-determinant transform swaps each triangle's last two vertices so front faces stay
// front. Normals go through the inverse transpose (as the sign-corrected cofactor matrix, so a
// zero scale cannot make them infinite) and are normalised; missing or zero-length normals are
// generated (scene_geometry.cpp). File tangents follow the upper 3x3 with w negated under
// mirroring; they are ignored and generated when the file has no normals.
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>

#include "gltf_internal.hpp"
#include "panorelight/core/error.hpp"

namespace pano {
namespace {

using namespace gltf;

bool finite(const glm::dmat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

// A camera node's world rotation (scene.hpp Camera): Gram–Schmidt on the world matrix's upper
// 3x3, keeping its −Z (the view direction), then +Y; degenerate or mirrored ones are refused.
glm::dmat3 camera_orientation(const glm::dmat4& world, const std::string& node,
                              const std::string& file) {
  const glm::dvec3 ax(world[0]), ay(world[1]), az(world[2]);
  const double lx = glm::length(ax), ly = glm::length(ay), lz = glm::length(az);
  auto usable = [](double l) { return l > 0 && std::isfinite(l); };
  if (!usable(lx) || !usable(ly) || !usable(lz))
    throw_input(file, "{}: camera transform is degenerate (an axis of zero length)", node);
  // Volume of the unit-length axes: 1 for orthogonal axes, 0 for coplanar ones.
  const double vol = glm::dot(glm::cross(ax / lx, ay / ly), az / lz);
  if (!(std::abs(vol) >= 1e-6))
    throw_input(file, "{}: camera transform is degenerate (its axes are coplanar)", node);
  if (vol < 0)
    throw_input(file,
                "{}: camera transform is mirrored (negative determinant); a panorama "
                "cannot be oriented by a reflection",
                node);
  const glm::dvec3 z = az / lz;
  const glm::dvec3 y = glm::normalize(ay - glm::dot(ay, z) * z);
  return glm::dmat3(glm::cross(y, z), y, z);
}

glm::dmat4 local_matrix(const tinygltf::Node& n, int index, const std::string& file) {
  auto check = [&](const std::vector<double>& v, const char* what) {
    for (double x : v)
      if (!std::isfinite(x)) throw_input(file, "node {}: non-finite value in {}", index, what);
  };
  if (!n.matrix.empty()) {
    if (n.matrix.size() != 16) throw_input(file, "node {}: matrix needs 16 values", index);
    check(n.matrix, "matrix");
    return glm::make_mat4(n.matrix.data());  // glTF matrices are column-major, as glm's
  }
  glm::dmat4 m(1.0);
  if (!n.translation.empty()) {
    if (n.translation.size() != 3) throw_input(file, "node {}: translation needs 3 values", index);
    check(n.translation, "translation");
    m = glm::translate(m, glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
  }
  if (!n.rotation.empty()) {
    if (n.rotation.size() != 4) throw_input(file, "node {}: rotation needs 4 values", index);
    check(n.rotation, "rotation");
    glm::dquat q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);  // glTF: x,y,z,w
    double l = glm::length(q);
    if (!(l > 0)) throw_input(file, "node {}: rotation quaternion has zero length", index);
    m = m * glm::mat4_cast(q / l);
  }
  if (!n.scale.empty()) {
    if (n.scale.size() != 3) throw_input(file, "node {}: scale needs 3 values", index);
    check(n.scale, "scale");
    m = glm::scale(m, glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
  }
  return m;
}

// Checks child indices, single parents and cycles; returns each node's parent (-1: root).
std::vector<int> check_hierarchy(const tinygltf::Model& m, const std::string& file) {
  const size_t n = m.nodes.size();
  std::vector<int> parent(n, -1);
  for (size_t i = 0; i < n; ++i) {
    for (int c : m.nodes[i].children) {
      if (c < 0 || size_t(c) >= n)
        throw_input(file, "node {}: child {} out of range ({} nodes)", i, c, n);
      if (size_t(c) == i) throw_input(file, "node cycle: node {} is its own child", i);
      if (parent[size_t(c)] != -1)
        throw_input(file, "node {} has two parents (nodes {} and {})", c, parent[size_t(c)], i);
      parent[size_t(c)] = int(i);
    }
  }
  std::vector<char> reached(n, 0);
  std::vector<int> stack;
  for (size_t i = 0; i < n; ++i)
    if (parent[i] == -1) stack.push_back(int(i));
  while (!stack.empty()) {
    int i = stack.back();
    stack.pop_back();
    reached[size_t(i)] = 1;
    for (int c : m.nodes[size_t(i)].children) stack.push_back(c);
  }
  for (size_t i = 0; i < n; ++i)
    if (!reached[i]) throw_input(file, "node cycle through node {}", i);
  return parent;
}

std::vector<int> scene_roots(const tinygltf::Model& m, const std::vector<int>& parent,
                             const std::string& file) {
  std::vector<int> roots;
  if (m.defaultScene >= 0 || (m.scenes.size() == 1 && m.defaultScene < 0)) {
    size_t s = m.defaultScene >= 0 ? size_t(m.defaultScene) : 0;
    if (s >= m.scenes.size())
      throw_input(file, "default scene {} out of range ({} scenes)", s, m.scenes.size());
    std::vector<char> seen(m.nodes.size(), 0);
    for (int r : m.scenes[s].nodes) {
      if (r < 0 || size_t(r) >= m.nodes.size())
        throw_input(file, "scene {}: node {} out of range ({} nodes)", s, r, m.nodes.size());
      if (parent[size_t(r)] != -1)
        throw_input(file, "scene {}: node {} is not a root (child of node {})", s, r,
                    parent[size_t(r)]);
      if (seen[size_t(r)]++) throw_input(file, "scene {}: node {} listed twice", s, r);
      roots.push_back(r);
    }
  } else {
    for (size_t i = 0; i < m.nodes.size(); ++i)
      if (parent[i] == -1) roots.push_back(int(i));
  }
  return roots;
}

const AccessorRule kPosition{
    "POSITION", {TINYGLTF_TYPE_VEC3}, {TINYGLTF_COMPONENT_TYPE_FLOAT}, false};
const AccessorRule kNormal{"NORMAL", {TINYGLTF_TYPE_VEC3}, {TINYGLTF_COMPONENT_TYPE_FLOAT}, false};
const AccessorRule kTangent{
    "TANGENT", {TINYGLTF_TYPE_VEC4}, {TINYGLTF_COMPONENT_TYPE_FLOAT}, false};
const AccessorRule kTexcoord{"TEXCOORD",
                             {TINYGLTF_TYPE_VEC2},
                             {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                              TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                             true};
const AccessorRule kColor{"COLOR_0",
                          {TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC4},
                          {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                           TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                          true};
// KHR_mesh_quantization widens the component types (normalized or not for POSITION and
// TEXCOORD; normalized only for NORMAL and TANGENT).
const AccessorRule kPositionQ{"POSITION",
                              {TINYGLTF_TYPE_VEC3},
                              {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                               TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT,
                               TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                              false};
const AccessorRule kNormalQ{
    "NORMAL",
    {TINYGLTF_TYPE_VEC3},
    {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT},
    true};
const AccessorRule kTangentQ{
    "TANGENT",
    {TINYGLTF_TYPE_VEC4},
    {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT},
    true};
const AccessorRule kTexcoordQ{"TEXCOORD",
                              {TINYGLTF_TYPE_VEC2},
                              {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                               TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT,
                               TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                              false};

const AccessorRule kIndices{
    "indices",
    {TINYGLTF_TYPE_SCALAR},
    {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
     TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT},
    false};

struct Builder {
  const tinygltf::Model& m;
  const std::string& file;
  const LoadOptions& opt;
  Scene& scene;
  uint32_t default_material;  // index in scene.materials (appended on first use)
  bool quantized = false;     // KHR_mesh_quantization in extensionsUsed
  bool default_used = false;
  std::set<std::string> warnings;  // appended to Scene::warnings

  // A primitive's attribute accessors (-1: absent) and its vertex count (POSITION's).
  struct Attributes {
    int pos, nrm, tan, uv0, uv1, col;
    uint64_t count;
  };

  // A primitive's triangles (local vertex numbers) and its world-space vertex attributes.
  struct Geometry {
    std::vector<glm::uvec3> tris;
    std::vector<glm::vec3> pos, nrm;
    std::vector<glm::vec4> tan;
    std::vector<glm::vec2> uv0, uv1;
    std::vector<glm::vec4> col;
  };

  int attribute(const tinygltf::Primitive& p, const char* name) {
    auto it = p.attributes.find(name);
    return it == p.attributes.end() ? -1 : it->second;
  }

  // The accessors' types, counts and bounds, and the index count, before anything is read.
  Attributes check_attributes(const tinygltf::Primitive& p, int mode, const std::string& what) {
    Attributes a;
    a.pos = attribute(p, "POSITION");
    if (a.pos < 0) throw_input(file, "{}: no POSITION attribute", what);
    const uint64_t nv =
        check_accessor(m, a.pos, quantized ? kPositionQ : kPosition, file, opt.max_elements);
    a.count = nv;
    auto same_count = [&](int acc, const AccessorRule& rule, const char* name) {
      if (acc < 0) return;
      AccessorRule r = rule;
      r.what = name;
      uint64_t c = check_accessor(m, acc, r, file, opt.max_elements);
      if (c != nv)
        throw_input(file, "{}: {} count {} differs from POSITION count {}", what, name, c, nv);
    };
    a.nrm = attribute(p, "NORMAL"), a.tan = attribute(p, "TANGENT");
    a.uv0 = attribute(p, "TEXCOORD_0"), a.uv1 = attribute(p, "TEXCOORD_1");
    a.col = attribute(p, "COLOR_0");
    same_count(a.nrm, quantized ? kNormalQ : kNormal, "NORMAL");
    same_count(a.tan, quantized ? kTangentQ : kTangent, "TANGENT");
    same_count(a.uv0, quantized ? kTexcoordQ : kTexcoord, "TEXCOORD_0");
    same_count(a.uv1, quantized ? kTexcoordQ : kTexcoord, "TEXCOORD_1");
    same_count(a.col, kColor, "COLOR_0");
    uint64_t ni = nv;
    if (p.indices >= 0) ni = check_accessor(m, p.indices, kIndices, file, opt.max_elements);
    if (mode == TINYGLTF_MODE_TRIANGLES && ni % 3 != 0)
      throw_input(file, "{}: index count {} is not a multiple of 3", what, ni);
    return a;
  }

  // The primitive's index in scene.materials (the default material when it names none).
  uint32_t primitive_material(const tinygltf::Primitive& p, const std::string& what) {
    if (p.material < 0) {
      default_used = true;
      return default_material;
    }
    if (size_t(p.material) >= m.materials.size())
      throw_input(file, "{}: material {} out of range ({} materials)", what, p.material,
                  m.materials.size());
    return uint32_t(p.material);
  }

  // What the glTF-Validator calls errors but the bake can still render: warned by path
  // (each mesh once, however many nodes draw it).
  void warn_validator_errors(const tinygltf::Primitive& p, const Attributes& a, uint32_t mat,
                             const std::string& path) {
    if (a.uv1 >= 0 && a.uv0 < 0)
      warnings.insert(path +
                      ".attributes: TEXCOORD_1 without TEXCOORD_0 (glTF-Validator: "
                      "MESH_PRIMITIVE_INDEXED_SEMANTIC_CONTINUITY)");
    if (p.material >= 0) {  // a texture read through a TEXCOORD set the primitive lacks
      const Material& mm = scene.materials[mat];
      for (const TextureRef* t :
           {&mm.base_color_texture, &mm.metallic_roughness_texture, &mm.normal_texture,
            &mm.emissive_texture, &mm.specular_texture, &mm.specular_color_texture}) {
        if (t->texture < 0 || (t->texcoord == 0 ? a.uv0 : a.uv1) >= 0) continue;
        warnings.insert(fmt::format(
            "{}.material: material {} samples TEXCOORD_{}, which the primitive does not have "
            "(read as (0, 0); glTF-Validator: MESH_PRIMITIVE_TOO_FEW_TEXCOORDS)",
            path, mat, t->texcoord));
        break;
      }
    }
  }

  // The triangles of a TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN primitive in local vertex
  // numbers (the indices, or 0..nv-1 when it has none; each checked against nv).
  std::vector<glm::uvec3> read_triangles(const tinygltf::Primitive& p, int mode, uint64_t nv,
                                         const std::string& what) {
    std::vector<uint32_t> idx;
    if (p.indices >= 0) {
      idx = read_indices(m, p.indices, file);
      for (size_t i = 0; i < idx.size(); ++i)
        if (idx[i] >= nv)
          throw_input(file,
                      "{}: index {} (element {} of accessor {}) out of range (vertex count {})",
                      what, idx[i], i, p.indices, nv);
    } else {
      idx.resize(nv);
      for (size_t i = 0; i < nv; ++i) idx[i] = uint32_t(i);
    }
    std::vector<glm::uvec3> tris;
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      for (size_t i = 0; i + 2 < idx.size(); i += 3)
        tris.emplace_back(idx[i], idx[i + 1], idx[i + 2]);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (size_t i = 0; i + 2 < idx.size(); ++i)
        tris.emplace_back(idx[i], idx[i + 1 + i % 2], idx[i + 2 - i % 2]);
    } else {
      for (size_t i = 0; i + 2 < idx.size(); ++i) tris.emplace_back(idx[i + 1], idx[i + 2], idx[0]);
    }
    return tris;
  }

  std::vector<glm::vec3> world_positions(int acc, uint64_t nv, const glm::dmat4& world,
                                         const std::string& what) {
    std::vector<float> raw = read_floats(m, acc, file);
    std::vector<glm::vec3> pos(nv);
    for (size_t i = 0; i < nv; ++i) {
      glm::dvec4 w = world * glm::dvec4(raw[3 * i], raw[3 * i + 1], raw[3 * i + 2], 1.0);
      pos[i] = glm::vec3(w);
      if (!std::isfinite(pos[i].x) || !std::isfinite(pos[i].y) || !std::isfinite(pos[i].z))
        throw_input(file, "{}: vertex {} is not finite in world space", what, i);
    }
    return pos;
  }

  // The file's normals through the cofactor matrix, normalised; missing or zero-length ones
  // generated from g's positions and triangles.
  std::vector<glm::vec3> world_normals(int acc, uint64_t nv, const glm::dmat3& m3, double det,
                                       const Geometry& g) {
    std::vector<glm::vec3> nrm;
    bool need_generated = acc < 0;
    if (acc >= 0) {
      // Cofactor matrix det * M^-T: columns b x c, c x a, a x b of M = [a b c].
      glm::dmat3 cof(glm::cross(m3[1], m3[2]), glm::cross(m3[2], m3[0]), glm::cross(m3[0], m3[1]));
      if (det < 0) cof = -cof;
      std::vector<float> raw = read_floats(m, acc, file);
      nrm.resize(nv);
      for (size_t i = 0; i < nv; ++i) {
        glm::dvec3 n = cof * glm::dvec3(raw[3 * i], raw[3 * i + 1], raw[3 * i + 2]);
        double l = glm::length(n);
        if (l > 0 && std::isfinite(l))
          nrm[i] = glm::vec3(n / l);
        else
          need_generated = true;
      }
    }
    if (need_generated) {
      std::vector<glm::vec3> gen = vertex_normals(g.pos, g.tris);
      if (nrm.empty())
        nrm = std::move(gen);
      else
        for (size_t i = 0; i < nv; ++i)
          if (nrm[i] == glm::vec3(0)) nrm[i] = gen[i];
    }
    return nrm;
  }

  std::vector<glm::vec2> read_uv(int acc, uint64_t nv) {
    std::vector<glm::vec2> uv(nv, glm::vec2(0));
    if (acc < 0) return uv;
    auto r = read_floats(m, acc, file);
    for (size_t i = 0; i < nv; ++i) uv[i] = glm::vec2(r[2 * i], r[2 * i + 1]);
    return uv;
  }

  // COLOR_0 as RGBA (RGB files keep alpha 1; white when absent).
  std::vector<glm::vec4> read_colors(int acc, uint64_t nv) {
    std::vector<glm::vec4> col(nv, glm::vec4(1));
    if (acc >= 0) {
      auto r = read_floats(m, acc, file);
      size_t nc = r.size() / nv;
      for (size_t i = 0; i < nv; ++i)
        for (size_t c = 0; c < nc; ++c) col[i][int(c)] = r[i * nc + c];
    }
    return col;
  }

  // The file's tangents through the upper 3x3 (w negated under mirroring) when it has normals
  // and every tangent is usable; else generated from g's positions, normals and TEXCOORD_0.
  std::vector<glm::vec4> world_tangents(const Attributes& a, const glm::dmat3& m3, double det,
                                        const Geometry& g) {
    const uint64_t nv = a.count;
    std::vector<glm::vec4> tan;
    if (a.tan >= 0 && a.nrm >= 0) {
      std::vector<float> raw = read_floats(m, a.tan, file);
      tan.resize(nv);
      for (size_t i = 0; i < nv; ++i) {
        glm::dvec3 t = m3 * glm::dvec3(raw[4 * i], raw[4 * i + 1], raw[4 * i + 2]);
        double l = glm::length(t);
        float w = (raw[4 * i + 3] < 0 ? -1.0f : 1.0f) * (det < 0 ? -1.0f : 1.0f);
        tan[i] = l > 0 && std::isfinite(l) ? glm::vec4(glm::vec3(t / l), w) : glm::vec4(0);
      }
      bool bad = std::any_of(tan.begin(), tan.end(), [](const glm::vec4& t) { return t.w == 0; });
      if (bad) tan.clear();
    }
    if (tan.empty()) tan = vertex_tangents(g.pos, g.nrm, g.uv0, g.tris);
    return tan;
  }

  // g's vertices after the scene's, its triangles renumbered to them, each with material mat.
  void append(const Geometry& g, uint32_t mat) {
    const uint32_t base = uint32_t(scene.positions.size());
    scene.positions.insert(scene.positions.end(), g.pos.begin(), g.pos.end());
    scene.normals.insert(scene.normals.end(), g.nrm.begin(), g.nrm.end());
    scene.tangents.insert(scene.tangents.end(), g.tan.begin(), g.tan.end());
    scene.uv0.insert(scene.uv0.end(), g.uv0.begin(), g.uv0.end());
    scene.uv1.insert(scene.uv1.end(), g.uv1.begin(), g.uv1.end());
    scene.colors.insert(scene.colors.end(), g.col.begin(), g.col.end());
    for (const auto& t : g.tris) {
      scene.triangles.emplace_back(t.x + base, t.y + base, t.z + base);
      scene.triangle_material.push_back(mat);
    }
  }

  void primitive(const tinygltf::Primitive& p, const glm::dmat4& world, const std::string& what,
                 const std::string& path) {
    int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
    if (mode >= TINYGLTF_MODE_POINTS && mode <= TINYGLTF_MODE_LINE_STRIP) return;  // 0..3
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        mode != TINYGLTF_MODE_TRIANGLE_FAN)
      throw_input(file, "{}: mode {} invalid", what, mode);
    // Validate everything before reading anything.
    const Attributes a = check_attributes(p, mode, what);
    const uint64_t nv = a.count;
    const uint32_t mat = primitive_material(p, what);
    if (scene.positions.size() + nv > (uint64_t(1) << 32) - 1)
      throw_input(file, "{}: the scene exceeds 2^32 vertices", what);
    warn_validator_errors(p, a, mat, path);

    Geometry g;
    g.tris = read_triangles(p, mode, nv, what);
    const glm::dmat3 m3(world);
    const double det = glm::determinant(m3);
    if (det < 0)  // mirrored: the last two vertices swapped so front faces stay front
      for (auto& t : g.tris) std::swap(t.y, t.z);
    g.pos = world_positions(a.pos, nv, world, what);
    g.nrm = world_normals(a.nrm, nv, m3, det, g);
    g.uv0 = read_uv(a.uv0, nv);
    g.uv1 = read_uv(a.uv1, nv);
    g.col = read_colors(a.col, nv);
    g.tan = world_tangents(a, m3, det, g);
    append(g, mat);
  }
};

// What the file uses that the bake does not render as a full glTF viewer would.
std::vector<std::string> feature_warnings(const tinygltf::Model& m, const Scene& scene,
                                          const std::set<int>& morphed,
                                          const std::set<int>& skinned) {
  std::vector<std::string> w;
  for (const std::string& e : m.extensionsUsed) {
    if (supported_required_extension(e)) continue;
    w.push_back(fmt::format("extension {} is not supported: ignored", e));
  }
  std::set<uint32_t> used(scene.triangle_material.begin(), scene.triangle_material.end());
  for (uint32_t i : used)
    if (scene.materials[i].alpha_mode == AlphaMode::Blend)
      w.push_back(fmt::format("material {} ('{}'): alphaMode BLEND is rendered opaque", i,
                              scene.materials[i].name));
  for (int i : morphed) w.push_back(fmt::format("mesh {}: morph targets ignored (base mesh)", i));
  for (int i : skinned)
    w.push_back(fmt::format("node {}: skin ignored (the mesh in its node's transform)", i));
  return w;
}

}  // namespace

Scene load_scene(const std::string& path, const LoadOptions& opt) {
  LoadedModel lm = read_gltf(path);
  const tinygltf::Model& m = lm.model;
  // extensionsRequired was checked by read_gltf.

  Scene scene;
  scene.source_hash = lm.source_hash;
  load_materials(lm, scene, path, opt.max_texture_texels);
  std::vector<int> parent = check_hierarchy(m, path);
  std::vector<int> roots = scene_roots(m, parent, path);

  Builder b{m, path, opt, scene, uint32_t(scene.materials.size())};
  b.quantized =
      std::count(m.extensionsUsed.begin(), m.extensionsUsed.end(), "KHR_mesh_quantization") > 0;
  struct Item {
    int node, depth;
    glm::dmat4 parent;
  };
  struct Cam {
    int node;
    glm::dvec3 pos;
    glm::dmat3 rot;
  };
  std::vector<Cam> cams;
  std::set<int> morphed, skinned;  // for the warnings below
  std::vector<Item> stack;
  for (auto it = roots.rbegin(); it != roots.rend(); ++it)
    stack.push_back({*it, 1, glm::dmat4(1.0)});
  while (!stack.empty()) {
    Item item = stack.back();
    stack.pop_back();
    const auto& node = m.nodes[size_t(item.node)];
    if (item.depth > opt.max_node_depth)
      throw_input(path, "node {}: hierarchy deeper than the limit of {} levels", item.node,
                  opt.max_node_depth);
    glm::dmat4 world = item.parent * local_matrix(node, item.node, path);
    if (!finite(world)) throw_input(path, "node {}: world transform is not finite", item.node);
    if (node.mesh >= 0) {
      if (size_t(node.mesh) >= m.meshes.size())
        throw_input(path, "node {}: mesh {} out of range ({} meshes)", item.node, node.mesh,
                    m.meshes.size());
      const auto& mesh = m.meshes[size_t(node.mesh)];
      for (size_t p = 0; p < mesh.primitives.size(); ++p) {
        b.primitive(mesh.primitives[p], world,
                    fmt::format("mesh {} primitive {} (node {})", node.mesh, p, item.node),
                    fmt::format("meshes[{}].primitives[{}]", node.mesh, p));
        if (!mesh.primitives[p].targets.empty()) morphed.insert(node.mesh);
      }
      if (node.skin >= 0) skinned.insert(item.node);
    }
    if (node.camera >= 0) {
      if (size_t(node.camera) >= m.cameras.size())
        throw_input(path, "node {}: camera {} out of range ({} cameras)", item.node, node.camera,
                    m.cameras.size());
      std::string label = fmt::format("node {}", item.node);
      if (!node.name.empty()) label += fmt::format(" ('{}')", node.name);
      cams.push_back({item.node, glm::dvec3(world[3]), camera_orientation(world, label, path)});
    }
    if (auto l = node_light(m, item.node, world, opt.light_units, path)) scene.lights.push_back(*l);
    const auto& ch = node.children;
    for (auto it = ch.rbegin(); it != ch.rend(); ++it)
      stack.push_back({*it, item.depth + 1, world});
  }
  if (scene.triangles.empty()) throw_input(path, "nothing to render: the scene has no triangles");
  if (b.default_used || scene.materials.empty()) {
    Material d;
    d.name = "default";
    scene.materials.push_back(d);
  }

  std::sort(cams.begin(), cams.end(), [](const Cam& a, const Cam& c) { return a.node < c.node; });
  for (const auto& c : cams) {
    const auto& node = m.nodes[size_t(c.node)];
    std::string name = node.name;
    if (name.empty()) name = m.cameras[size_t(node.camera)].name;
    if (name.empty()) name = fmt::format("camera{}", scene.cameras.size());
    scene.cameras.push_back({name, c.pos, c.rot});
  }

  scene.warnings = lm.warnings;  // the schema check's (gltf_schema.cpp)
  for (std::string& w : feature_warnings(m, scene, morphed, skinned))
    scene.warnings.push_back(std::move(w));
  scene.warnings.insert(scene.warnings.end(), b.warnings.begin(), b.warnings.end());

  scene.bounds_min = scene.bounds_max = glm::dvec3(scene.positions[0]);
  for (const auto& p : scene.positions) {
    scene.bounds_min = glm::min(scene.bounds_min, glm::dvec3(p));
    scene.bounds_max = glm::max(scene.bounds_max, glm::dvec3(p));
  }
  return scene;
}

}  // namespace pano
