// The near-field point-light model (pointlight.hpp): the file, the shadow cube map, the relight.
#include "panorelight/relight/pointlight.hpp"

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include <immintrin.h>
#include <tbb/cache_aligned_allocator.h>

#include "panorelight/bake/bake.hpp"
#include "panorelight/bake/gi.hpp"
#include "panorelight/bake/raytrace.hpp"
#include "panorelight/bake/shading_x8.hpp"
#include "panorelight/core/blob.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/math/lanes_x8.hpp"
#include "panorelight/relight/cube_face.hpp"

namespace pano {

using json = nlohmann::ordered_json;

namespace {

constexpr const char* kMagic = "PANOPL02";
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr uint32_t kNoQuad = PointLightRelighter::kNoOccluder;
constexpr int kMaxPatch = 3;  // points along a patch's side (build_quads)
constexpr uint32_t kSampleBit = PointLightRelighter::kSampleBit;
// A hidden sample's box half-size, in cells (samples lie about half a cell apart). Measured on
// the attic's 7 held-out point lights (mean sRGB PSNR): 0 (points) 29.7 dB, 0.15 31.8, 0.2 31.6,
// 0.25 31.1, 0.35 29.8, 0.5 28.2 dB — larger boxes close more gaps in hidden occluders but
// fatten every shadow they cast; 0.2 has the lowest mean relative RMSE (0.107).
constexpr double kHiddenRadius = 0.2;

void add_csr(BlobWriter& w, const std::string& name, const CsrOperator& o) {
  w.add(name + ".start", o.start);
  w.add(name + ".idx", o.idx);
  w.add(name + ".w", o.w);
}
CsrOperator read_csr(const Blob& b, const std::string& name) {
  CsrOperator o;
  o.start = b.u32(name + ".start");
  o.idx = b.u32(name + ".idx");
  o.w = b.f32(name + ".w", o.idx.size());
  return o;
}

}  // namespace

PointLightMaps make_pointlight_maps(const PrimaryData& d, const IndirectLight* gi,
                                    const RayTracer& tracer, const std::string& bake_hash) {
  PointLightMaps m;
  m.width = d.pano.width;
  m.height = d.pano.height;
  m.bake_hash = bake_hash;
  m.eye = d.eye;
  const size_t P = d.count;
  m.hit = d.hit;
  m.pos.resize(P), m.origin.resize(P), m.n.resize(P), m.ng.resize(P), m.v.resize(P);
  m.brdf = d.brdf;
  for (size_t p = 0; p < P; ++p) {
    if (!d.hit[p]) continue;  // miss pixels keep zeros (their P is not finite)
    m.pos[p] = {d.px[p], d.py[p], d.pz[p]};
    m.origin[p] = {d.ox[p], d.oy[p], d.oz[p]};
    m.n[p] = {d.nx[p], d.ny[p], d.nz[p]};
    m.ng[p] = {d.gx[p], d.gy[p], d.gz[p]};
    m.v[p] = {d.vx[p], d.vy[p], d.vz[p]};
  }
  if (gi) {
    m.indirect = gi->op();
    const auto& ls = m.indirect->ls_org;
    m.ls_hidden.assign(ls.size(), 0);
    const glm::vec3 e(d.eye);
    parallel_blocks(ls.size(), 4096, [&](size_t b, size_t en) {
      for (size_t j = b; j < en; ++j) {
        const glm::vec3 to = ls[j] - e;
        const float dist = glm::length(to);
        if (!(dist > 0.0f)) continue;
        m.ls_hidden[j] = tracer.occluded(e, to / dist, 0.0f, dist * (1.0f - 1e-4f)) ? 1 : 0;
      }
    });
  }
  return m;
}

bool carry_pointlight(const std::string& from_dir, const std::string& to_dir) {
  const std::string from = path_join(from_dir, kPointLightFile);
  std::error_code ec;
  if (!std::filesystem::exists(from, ec)) return false;
  link_or_copy_atomic(from, path_join(to_dir, kPointLightFile), "the point-light model");
  return true;
}

uint64_t write_pointlight(const std::string& path, const PointLightMaps& m, json meta) {
  BlobWriter w;
  w.add("hit", m.hit);
  w.add("pos", flatten(m.pos));
  w.add("origin", flatten(m.origin));
  w.add("n", flatten(m.n));
  w.add("ng", flatten(m.ng));
  w.add("v", flatten(m.v));
  std::vector<glm::vec3> base(m.brdf.size()), f0(m.brdf.size());
  std::vector<float> spec(m.brdf.size()), metal(m.brdf.size()), a2(m.brdf.size());
  for (size_t i = 0; i < m.brdf.size(); ++i) {
    base[i] = m.brdf[i].base_color, f0[i] = m.brdf[i].f0;
    spec[i] = m.brdf[i].specular, metal[i] = m.brdf[i].metallic, a2[i] = m.brdf[i].alpha2;
  }
  w.add("brdf.base_color", flatten(base));
  w.add("brdf.f0", flatten(f0));
  w.add("brdf.specular", spec);
  w.add("brdf.metallic", metal);
  w.add("brdf.alpha2", a2);
  meta["format"] = "panorelight-pointlight";
  meta["bake_hash"] = m.bake_hash;
  meta["width"] = m.width;
  meta["height"] = m.height;
  meta["eye"] = {m.eye.x, m.eye.y, m.eye.z};
  meta["model"] =
      "near-field point light: direct BRDF x ID shadow cube map from the panorama "
      "surface + the bake's GI operators (pointlight.hpp)";
  if (const auto& g = m.indirect) {
    w.add("gi.org", flatten(g->org));
    w.add("gi.n", flatten(g->n));
    w.add("gi.ng", flatten(g->ng));
    w.add("gi.rho", flatten(g->rho));
    w.add("gi.ls_org", flatten(g->ls_org));
    w.add("gi.ls_n", flatten(g->ls_n));
    w.add("gi.ls_ng", flatten(g->ls_ng));
    w.add("gi.cell_first", g->cell_first);
    w.add("gi.ls_hidden", m.ls_hidden);
    add_csr(w, "gi.t", g->transport);
    add_csr(w, "gi.g", g->gather);
    for (size_t l = 0; l < g->levels.size(); ++l)
      add_csr(w, fmt::format("gi.level{}", l), g->levels[l]);
    add_csr(w, "gi.w", g->interp);
    w.add("gi.sample_pixel", g->sample_pixel);
    w.add("gi.pixel_rho", flatten(g->pixel_rho));
    meta["gi"] = {{"bounces", g->bounces},
                  {"cell", g->cell},
                  {"levels", g->levels.size()},
                  {"cache_points", g->org.size()},
                  {"samples", g->sample_pixel.size()}};
  } else {
    meta["gi"] = nullptr;
  }
  return w.write(path, kMagic, meta);
}

PointLightMaps read_pointlight(const std::string& path) {
  const Blob b = Blob::read(path, kMagic);
  const json& meta = b.meta();
  PointLightMaps m;
  try {
    m.width = meta.at("width").get<int>();
    m.height = meta.at("height").get<int>();
    m.bake_hash = meta.at("bake_hash").get<std::string>();
    const auto& e = meta.at("eye");
    m.eye = {e.at(0).get<double>(), e.at(1).get<double>(), e.at(2).get<double>()};
  } catch (const json::exception& ex) {
    throw_input(path, "meta lacks width, height, bake_hash or eye ({})", ex.what());
  }
  if (m.width <= 0 || m.height <= 0 || int64_t(m.width) * m.height > (int64_t(1) << 30))
    throw_input(path, "size {}x{} out of range", m.width, m.height);
  const size_t P = m.count();
  m.hit = b.u8("hit", P);
  m.pos = read_vec3s(b, "pos", P);
  m.origin = read_vec3s(b, "origin", P);
  m.n = read_vec3s(b, "n", P);
  m.ng = read_vec3s(b, "ng", P);
  m.v = read_vec3s(b, "v", P);
  const auto base = read_vec3s(b, "brdf.base_color", P), f0 = read_vec3s(b, "brdf.f0", P);
  const auto spec = b.f32("brdf.specular", P), metal = b.f32("brdf.metallic", P),
             a2 = b.f32("brdf.alpha2", P);
  m.brdf.resize(P);
  for (size_t i = 0; i < P; ++i) {
    if (!std::isfinite(spec[i]) || !std::isfinite(metal[i]) || !(a2[i] > 0.0f) ||
        !std::isfinite(a2[i]))
      throw_input(path, "pixel {}: BRDF parameters out of range", i);
    m.brdf[i] = {base[i], f0[i], spec[i], metal[i], a2[i]};
  }
  if (meta.contains("gi") && meta["gi"].is_object()) {
    IndirectOperator g;
    try {
      g.bounces = meta["gi"].at("bounces").get<int>();
      g.cell = meta["gi"].at("cell").get<double>();
      const size_t levels = meta["gi"].at("levels").get<size_t>();
      if (levels > 16) throw_input(path, "gi: {} denoise levels", levels);
      for (size_t l = 0; l < levels; ++l)
        g.levels.push_back(read_csr(b, fmt::format("gi.level{}", l)));
    } catch (const json::exception& ex) {
      throw_input(path, "gi meta lacks bounces, cell or levels ({})", ex.what());
    }
    g.width = m.width;
    g.height = m.height;
    g.org = read_vec3s(b, "gi.org", SIZE_MAX);
    g.n = read_vec3s(b, "gi.n", g.org.size());
    g.ng = read_vec3s(b, "gi.ng", g.org.size());
    g.rho = read_vec3s(b, "gi.rho", g.org.size());
    g.ls_org = read_vec3s(b, "gi.ls_org", SIZE_MAX);
    g.ls_n = read_vec3s(b, "gi.ls_n", g.ls_org.size());
    g.ls_ng = read_vec3s(b, "gi.ls_ng", g.ls_org.size());
    g.cell_first = b.u32("gi.cell_first", g.org.size() + 1);
    m.ls_hidden = b.u8("gi.ls_hidden", g.ls_org.size());
    g.transport = read_csr(b, "gi.t");
    g.gather = read_csr(b, "gi.g");
    g.interp = read_csr(b, "gi.w");
    g.sample_pixel = b.u32("gi.sample_pixel");
    g.pixel_rho = read_vec3s(b, "gi.pixel_rho", P);
    if (const std::string e = g.check(); !e.empty()) throw_input(path, "gi operator: {}", e);
    g.plan();
    if (!(g.cell > 0.0) || !std::isfinite(g.cell)) throw_input(path, "gi: cell size {}", g.cell);
    m.indirect = std::move(g);
  }
  return m;
}

std::optional<PointLightMaps> load_point_model(const std::string& dir,
                                               const std::string& point_model, bool point_lights,
                                               const std::string& bake_hash, int width,
                                               int height) {
  if (point_model != "auto" && point_model != "nearfield" && point_model != "seed")
    throw_usage("--point-model {}: expected auto, nearfield or seed", point_model);
  const std::string pl = path_join(dir, kPointLightFile);
  std::error_code ec;
  const bool want = point_model == "nearfield" ||
                    (point_model == "auto" && point_lights && std::filesystem::exists(pl, ec));
  if (!want) return std::nullopt;
  PointLightMaps m = read_pointlight(pl);
  if (m.bake_hash != bake_hash)
    throw_input(pl, "from bake {}, the model is from bake {}", m.bake_hash, bake_hash);
  if (m.width != width || m.height != height)
    throw_input(pl, "size {}x{}, the model is {}x{}", m.width, m.height, width, height);
  return m;
}

// --- the shadow cube map ----------------------------------------------------------------------

struct PointLightRelighter::Cube {
  int R = 0;
  int faces = 6;  // 6: a cube map around a point light; 1: a directional light's map
  glm::vec3 s{0};
  // A directional light's orthographic map: texel (i, j) = floor((ax·x − u0)·inv),
  // floor((ay·x − v0)·inv), distance top − L·x (the light's side first; L toward the light).
  bool ortho = false;
  glm::vec3 L{0}, ax{0}, ay{0};
  float u0 = 0, v0 = 0, inv = 1, top = 0;
  // faces·R rows of `pitch` texels (R used, then kRowPad never drawn: rows a power-of-two
  // 4 KiB apart would all fall in one L1 set, and a record's rows are read one below the
  // other), the index of texel (i, j) of face f (f·R + j)·pitch + i. Each texel holds the
  // smallest corner distance to S of the occluders over the texel, and the
  // nearest one's id: its quad's pixel, or kSampleBit | hidden sample (kNoQuad: none); of
  // several at that distance the least id. As one 64-bit integer (id low, the distance's bits
  // high: a distance is ≥ 0, so its bits order as it does) the winner is the least: the same
  // whatever order the occluders are drawn in.
  struct Texel {
    uint32_t id;
    float depth;
  };
  // Cache-line aligned: the fill's 32-byte steps never straddle two lines (with the default
  // 16-byte alignment half of them did).
  std::vector<Texel, tbb::cache_aligned_allocator<Texel>> texels;
  static constexpr int kRowPad = 8;  // one cache line
  int pitch = 0;                     // R + kRowPad
  float r = 0;                       // hidden samples' box half-size
  // Per pixel: the texel its point P − S falls in (texel(), computed once for the quads).
  std::vector<uint32_t> pixel_texel;

  // The texel and distance of a receiver at x.
  size_t locate(const glm::vec3& x) const { return ortho ? ortho_texel(x) : texel(x - s); }
  float dist(const glm::vec3& x) const { return ortho ? top - glm::dot(L, x) : glm::length(x - s); }
  size_t ortho_texel(const glm::vec3& x) const {
    const int i = std::clamp(int(std::floor((glm::dot(ax, x) - u0) * inv)), 0, R - 1);
    const int j = std::clamp(int(std::floor((glm::dot(ay, x) - v0) * inv)), 0, R - 1);
    return size_t(j) * size_t(pitch) + size_t(i);
  }
  size_t texel(const glm::vec3& d) const { return cube_texel(d, R, pitch); }
};

namespace {

// One occluder's footprint on one face: texels [i0, i1] x [j0, j1], its depth and id.
struct Rec {
  float dmin;
  uint32_t id;
  uint16_t face, i0, i1, j0, j1;
};

// A point in a shadow cube: its distance |P − S|, face (6: none, the light at the point) and
// texel column and row on it (face_texel and the square root are monotonic: the texels of a box
// of points are the least and greatest of theirs, its distance theirs least).
struct Proj {
  float d;
  uint16_t iu, iv;
  uint8_t f;
};
// A point in an orthographic map: its coordinates in texels (not yet floored) and distance
// top − L·P.
struct OrthoProj {
  float u, v, d;
};

// The cube's texel rows are split into kBands bands per face, the tasks of build_cube's step 2;
// band k holds rows [band_start(k), band_start(k + 1)).
constexpr int kBands = 8;
inline int band_start(int k, int R) {
  return k * R / kBands;
}

// One block's footprint records, bucketed by the (face, band) tasks they reach (a record over
// several bands is in each), in the order they were added.
struct Buckets {
  int R = 0;
  std::array<std::vector<Rec>, 6 * kBands> b;
  std::vector<uint8_t> band_of;  // row → its band (no division per record)
  explicit Buckets(int r) { resize(r); }
  void resize(int r) {
    if (R == r) return;
    R = r;
    band_of.resize(size_t(R));
    for (int k = 0; k < kBands; ++k)
      for (int j = band_start(k, R); j < band_start(k + 1, R); ++j) band_of[size_t(j)] = uint8_t(k);
  }
  void push_back(const Rec& e) {
    const size_t f = size_t(e.face) * kBands;
    const int k0 = band_of[e.j0], k1 = band_of[e.j1];
    for (int k = k0; k <= k1; ++k) b[f + size_t(k)].push_back(e);
  }
};

// Appends the conservative bounding box of corners cs[0..nc) (relative to S) on every face one
// of them projects to.
template <class Out>
void footprint(int R, const glm::vec3* cs, int nc, float dmin, uint32_t id, Out& out) {
  int faces = 0;
  for (int k = 0; k < nc; ++k) faces |= 1 << face_of(cs[k]);
  for (int f = 0; f < 6; ++f) {
    if (!(faces >> f & 1)) continue;
    float u0 = kInf, u1 = -kInf, v0 = kInf, v1 = -kInf;
    bool ok = true;
    for (int k = 0; k < nc && ok; ++k) {
      float u = 0, v = 0;
      ok = face_uv(cs[k], f, u, v);
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
    if (!ok || u1 < -1.0f || u0 > 1.0f || v1 < -1.0f || v0 > 1.0f) continue;
    auto tx = [R](float w) { return face_texel(w, R); };
    out.push_back({dmin, id, uint16_t(f), tx(u0), tx(u1), tx(v0), tx(v1)});
  }
}

// a > b per lane.
inline __m256 gt_x8(__m256 a, __m256 b) {
  return _mm256_cmp_ps(a, b, _CMP_GT_OQ);
}

// The light's scale at a receiver, to_light = S − x (float; the plain inverse-square point
// light, the case that matters for speed, without the double-precision general path).
struct PointScale {
  const Light& l;
  bool plain;
  float intensity;
  explicit PointScale(const Light& light)
      : l(light),
        plain(light.falloff == Falloff::InverseSquare && !(light.range > 0) && !light.spot),
        intensity(float(light.intensity)) {}
  float operator()(const glm::vec3& to_light, float d) const {
    if (plain) return intensity / (d * d);
    return float(l.scale_toward(glm::dvec3(to_light), double(d)));
  }
};

}  // namespace

namespace {

// The quad (x, y), (x+1, y), (x, y+1), (x+1, y+1) of every hit pixel (columns wrap; the last
// row uses the row above). A neighbour on another surface contributes its eye ray at this
// pixel's distance instead (a miss: nothing), so that every surface reaches its silhouette and
// the shadow map has no gaps there. Then the quads of every 2x2 block of pixels (x, y even) that
// are all joined on all sides are one occluder: a patch of the 3x3 points, its id the middle
// pixel (so that each of its points is in the ±2-pixel neighbourhood of pixel_lit). Its box is
// the four quads' boxes' union and its distance their least: one footprint record instead of
// four, where a record's cost, not its texels', bounds the cube (about 25 ns each).
void build_quads(const PointLightMaps& m, float continuity, PointLightRelighter::Occluders& o) {
  const int W = m.width, H = m.height;
  const glm::vec3 e(m.eye);
  const size_t P = m.count();
  // Every hit pixel's quad: corners cs[4·p, 4·p + nc[p]), their pixels (kNoQuad: an eye ray).
  std::vector<glm::vec3> cs(P * 4, glm::vec3(0));
  std::vector<uint32_t> cpx(P * 4, kNoQuad);
  std::vector<uint8_t> nc(P, 0);
  parallel_blocks(P, 4096, [&](size_t b, size_t en) {
    for (size_t p = b; p < en; ++p) {
      if (!m.hit[p]) continue;
      const int x = int(p % size_t(W)), y = int(p / size_t(W));
      glm::vec3* c = &cs[p * 4];
      uint32_t* cp = &cpx[p * 4];
      int n = 1;
      c[0] = m.pos[p];
      cp[0] = uint32_t(p);
      const int xr = (x + 1) % W;
      const int yd = y + 1 < H ? y + 1 : y - 1;
      const float de = glm::length(m.pos[p] - e);
      const float fp = de * 6.2831853f / float(W);  // the pixel's footprint at its distance
      if (yd >= 0) {
        const size_t q[3] = {size_t(y) * size_t(W) + size_t(xr), size_t(yd) * size_t(W) + size_t(x),
                             size_t(yd) * size_t(W) + size_t(xr)};
        for (int k = 0; k < 3; ++k) {
          if (!m.hit[q[k]]) continue;
          const glm::vec3 r = m.pos[q[k]] - e;
          const float dq = glm::length(r);
          const glm::vec3 pq = m.pos[q[k]] - m.pos[p];
          const float tol = continuity * glm::length(pq) + 1.5f * fp;
          const bool joined =
              std::fabs(glm::dot(m.ng[p], pq)) <= tol && std::fabs(glm::dot(m.ng[q[k]], pq)) <= tol;
          cp[n] = joined ? uint32_t(q[k]) : kNoQuad;
          c[n++] = joined ? m.pos[q[k]] : e + r * (de / std::max(dq, 1e-20f));
        }
      }
      nc[p] = uint8_t(n);
    }
  });
  // A quad joined on all sides: its 4 corners are pixels' points (the last row's quads, which
  // use the row above, never are).
  auto full = [&](size_t p) {
    if (nc[p] != 4 || int(p / size_t(W)) + 1 >= H) return false;
    for (int k = 1; k < 4; ++k)
      if (cpx[p * 4 + size_t(k)] == kNoQuad) return false;
    return true;
  };
  // The occluders, each with its id: first found in the order of the 2x2 blocks, then stored in
  // the order of their ids (the record order whose first nearest wins a texel, which the GL
  // pass reproduces as the least id).
  struct Found {
    uint32_t id, first, count;
  };
  std::vector<Found> found;
  std::vector<glm::vec3> corner;
  std::vector<uint32_t> corner_px;
  auto add = [&](const uint32_t* px, const glm::vec3* c, int n, uint32_t id) {
    found.push_back({id, uint32_t(corner.size()), uint32_t(n)});
    for (int k = 0; k < n; ++k) corner.push_back(c[k]), corner_px.push_back(px[k]);
  };
  // The n x n block of quads at (bx, by) as one patch of (n + 1)² points, when they are all
  // joined on all sides; returns whether it was.
  auto patch = [&](int bx, int by, int n) {
    if (bx + n > W || by + n > H) return false;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        if (!full(size_t(by + j) * size_t(W) + size_t(bx + i))) return false;
    uint32_t px[kMaxPatch * kMaxPatch];
    glm::vec3 c[kMaxPatch * kMaxPatch];
    int k = 0;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i, ++k) {
        const size_t q = size_t(by + j) * size_t(W) + size_t((bx + i) % W);
        px[k] = uint32_t(q);
        c[k] = m.pos[q];
      }
    add(px, c, k, uint32_t(size_t(by + n / 2) * size_t(W) + size_t(bx + n / 2)));
    return true;
  };
  for (int by = 0; by < H; by += 2)
    for (int bx = 0; bx < W; bx += 2) {
      if (patch(bx, by, 2)) continue;
      for (int y = by; y < std::min(by + 2, H); ++y)
        for (int x = bx; x < std::min(bx + 2, W); ++x) {
          const size_t p = size_t(y) * size_t(W) + size_t(x);
          if (m.hit[p]) add(&cpx[p * 4], &cs[p * 4], nc[p], uint32_t(p));
        }
    }
  std::sort(found.begin(), found.end(), [](const Found& a, const Found& b) { return a.id < b.id; });
  o.first.assign(1, 0);
  for (const Found& f : found) {
    o.corner.insert(o.corner.end(), corner.begin() + f.first, corner.begin() + f.first + f.count);
    o.corner_px.insert(o.corner_px.end(), corner_px.begin() + f.first,
                       corner_px.begin() + f.first + f.count);
    o.first.push_back(uint32_t(o.corner.size()));
    o.pixel.push_back(f.id);
  }
  // Eye-ray corners: points of their own, projected with the pixels' (every corner a point).
  for (size_t i = 0; i < o.corner_px.size(); ++i)
    if (o.corner_px[i] == kNoQuad) {
      o.corner_px[i] = uint32_t(P + o.extra.size());
      o.extra.push_back(o.corner[i]);
    }
  if (!m.indirect || m.ls_hidden.empty()) return;
  // Hidden samples of the cells the panorama's surfaces see (the final gather's columns): an
  // occluder between a light and a surface the eye sees shows that surface its other side.
  // The outer side of an enclosing shell — seen by nothing inside — never stands between an
  // inside light and an inside surface. (Adding the cells those cells see, the transport's
  // columns: 69 254 hidden samples on the attic instead of 47 897, 0.37 ms more a frame, mean
  // sRGB PSNR over its 7 point lights 31.477 dB instead of 31.455.)
  const IndirectOperator& g = *m.indirect;
  std::vector<uint8_t> seen(g.org.size(), 0);
  for (uint32_t c : g.gather.idx) seen[c] = 1;
  for (size_t c = 0; c < g.org.size(); ++c) {
    if (!seen[c]) continue;
    for (uint32_t j = g.cell_first[c]; j < g.cell_first[c + 1]; ++j)
      if (m.ls_hidden[j]) {
        o.hidden.push_back(g.ls_org[j]);
        o.hidden_id.push_back(j);
      }
  }
}

// Appends the footprint of the sphere of radius r around d (relative to S, |d| > 2r): the
// bound |u' − u| ≤ r(1 + |u|)/(m − r) of the face coordinates over a sphere, on the face of d;
// near a face's border, the bounding box of the sphere's enclosing cube on every face it meets.
template <class Out>
void sphere_footprint(int R, const glm::vec3& d, float r, float dmin, uint32_t id, Out& out) {
  const int f = face_of(d);
  float u = 0, v = 0;
  const int a = f / 2;
  const float m = (f & 1) ? -d[a] : d[a];
  face_uv(d, f, u, v);
  const float du = r * (1.0f + std::fabs(u)) / (m - r), dv = r * (1.0f + std::fabs(v)) / (m - r);
  if (m > 2.0f * r && u - du >= -1.0f && u + du <= 1.0f && v - dv >= -1.0f && v + dv <= 1.0f) {
    auto tx = [R](float w) { return face_texel(w, R); };
    out.push_back({dmin, id, uint16_t(f), tx(u - du), tx(u + du), tx(v - dv), tx(v + dv)});
    return;
  }
  glm::vec3 cs[8];
  for (int i = 0; i < 8; ++i)
    cs[i] =
        d + r * glm::vec3((i & 1) ? 1.0f : -1.0f, (i & 2) ? 1.0f : -1.0f, (i & 4) ? 1.0f : -1.0f);
  footprint(R, cs, 8, dmin, id, out);
}

// t[j·pitch + i] = {dmin, id} where (dmin, id) is less than its (depth, id), for i in [i0, i1],
// j in [j0, j1) of a face of R ≥ 4 texels a row that this task owns whole: 4 texels per AVX2
// step, branch-free (the depth test of a shadow map is unpredictable); a step past [i0, i1]
// stores its other texels back unchanged. The steps' lane masks are the same on every row:
// computed once.
inline void min_rect(PointLightRelighter::Cube::Texel* t, int R, int pitch, int i0, int i1, int j0,
                     int j1, float dmin, uint32_t id) {
  static_assert(sizeof(PointLightRelighter::Cube::Texel) == 8, "texel: id, depth");
  uint32_t bits;
  std::memcpy(&bits, &dmin, 4);
  const __m256i rec = _mm256_set1_epi64x(int64_t(uint64_t(bits) << 32 | id));
  const __m256i lane = _mm256_setr_epi64x(0, 1, 2, 3);
  // Steps on groups of 4 from the row's start: a neighbouring record's step loads what this one
  // stored at the same address (a shifted, overlapping load would stall store forwarding).
  constexpr int kSteps = 8;  // wider boxes: in chunks of 8 steps
  for (int c0 = i0 & ~3; c0 <= i1; c0 += 4 * kSteps) {
    int at[kSteps];
    __m256i in[kSteps];
    int n = 0;
    for (int i = c0; i <= i1 && n < kSteps; i += 4, ++n) {
      at[n] = std::min(i, R - 4);
      const __m256i idx = _mm256_add_epi64(_mm256_set1_epi64x(at[n]), lane);
      in[n] = _mm256_andnot_si256(_mm256_cmpgt_epi64(_mm256_set1_epi64x(std::max(i, i0)), idx),
                                  _mm256_cmpgt_epi64(_mm256_set1_epi64x(i1 + 1), idx));
    }
    for (int j = j0; j < j1; ++j) {
      PointLightRelighter::Cube::Texel* row = t + size_t(j) * size_t(pitch);
      for (int k = 0; k < n; ++k) {
        __m256i* p = reinterpret_cast<__m256i*>(row + at[k]);
        const __m256i old = _mm256_loadu_si256(p);
        const __m256i take = _mm256_and_si256(in[k], _mm256_cmpgt_epi64(old, rec));
        _mm256_storeu_si256(p, _mm256_blendv_epi8(old, rec, take));
      }
    }
  }
}

// n texels = {inf, none}, 4 per AVX2 store.
inline void clear_texels(PointLightRelighter::Cube::Texel* t, size_t n) {
  const PointLightRelighter::Cube::Texel none{kNoQuad, kInf};
  int64_t v;
  std::memcpy(&v, &none, 8);
  const __m256i e = _mm256_set1_epi64x(v);
  size_t i = 0;
  for (; i + 4 <= n; i += 4) _mm256_storeu_si256(reinterpret_cast<__m256i*>(t + i), e);
  for (; i < n; ++i) t[i] = none;
}

// Step 2 of a shadow map: the texels, in parallel over (face, band of rows) tasks: each takes
// its bucket of every block and keeps the least (distance, id) (Cube::Texel), so each texel's
// winner is the same whatever the split and order.
void fill_texels(const std::vector<Buckets>& parts, PointLightRelighter::Cube& c) {
  const int R = c.R, pitch = c.pitch;
  c.texels.resize(size_t(c.faces) * size_t(R) * size_t(pitch));
  parallel_blocks(size_t(c.faces) * kBands, 1, [&](size_t t0, size_t t1) {
    for (size_t t = t0; t < t1; ++t) {
      const int f = int(t / kBands), band = int(t % kBands);
      const int j0b = band_start(band, R), j1b = band_start(band + 1, R);
      const size_t base = size_t(f) * size_t(R) * size_t(pitch);
      clear_texels(&c.texels[base + size_t(j0b) * size_t(pitch)],
                   size_t(j1b - j0b) * size_t(pitch));
      for (const Buckets& part : parts)
        for (const Rec& e : part.b[t]) {
          const int j0 = std::max<int>(e.j0, j0b), j1 = std::min<int>(e.j1 + 1, j1b);
          min_rect(&c.texels[base], R, pitch, e.i0, e.i1, j0, j1, e.dmin, e.id);
        }
    }
  });
}

// Per-frame work arrays, kept between a thread's relights: a fresh 13 MB cube and its helpers
// every frame cost more in page faults than the cube takes to draw.
struct FrameScratch {
  PointLightRelighter::Cube cube;
  std::vector<Proj> proj;
  std::vector<OrthoProj> ortho_proj;
  std::vector<float> val, b0;  // the indirect light's sample values and B₀
  IndirectOperator::Work gather;
  std::vector<Buckets> parts;
  // `count` blocks of empty buckets for a map of size R (their capacity kept).
  std::vector<Buckets>& empty_parts(size_t count, int R) {
    parts.resize(count, Buckets(R));
    for (Buckets& b : parts) {
      b.resize(R);
      for (std::vector<Rec>& v : b.b) v.clear();
    }
    return parts;
  }
};

// Draws the shadow cube of the light at s into w.cube (simd: step 0's pixels 8 at a time).
void build_cube(const PointLightMaps& m, const PointLightRelighter::Occluders& o, int face, float r,
                const glm::vec3& s, bool simd, FrameScratch& w) {
  PointLightRelighter::Cube& c = w.cube;
  c.R = std::max(8, face);
  c.pitch = c.R + PointLightRelighter::Cube::kRowPad;
  c.faces = 6;
  c.ortho = false;
  c.s = s;
  c.r = r;
  const int R = c.R;
  // 0. Every hit pixel's point P − S: its squared distance, face and face coordinates (the
  //    quads' corners and the pixels' own texels; face 6: the light is at the point).
  const size_t P = m.count();
  std::vector<Proj>& proj = w.proj;
  proj.resize(P + o.extra.size());  // every entry written below (in parallel)
  c.pixel_texel.resize(P);
  parallel_blocks(P + o.extra.size(), 8192, [&](size_t b, size_t en) {
    size_t p0 = b;
    if (simd) {  // the pixels 8 at a time: the loop below's operations, in its order
      const __m256 sv[3] = {_mm256_set1_ps(s.x), _mm256_set1_ps(s.y), _mm256_set1_ps(s.z)};
      alignas(32) float dist[8];
      alignas(32) int32_t f[8], t[8], iu[8], iv[8];
      for (; p0 + 8 <= std::min(en, P); p0 += 8) {
        __m256 d[3];
        load_vec3x8(&m.pos[p0], d);
        for (size_t k = 0; k < 3; ++k) d[k] = _mm256_sub_ps(d[k], sv[k]);
        const CubeFaceX8 cf = cube_face_x8(d);
        _mm256_store_ps(dist, _mm256_sqrt_ps(dot_x8(d, d)));
        const __m256i tu = face_texel_x8(cf.u, R), tv = face_texel_x8(cf.v, R);
        _mm256_store_si256(reinterpret_cast<__m256i*>(iu), tu);
        _mm256_store_si256(reinterpret_cast<__m256i*>(iv), tv);
        _mm256_store_si256(
            reinterpret_cast<__m256i*>(f),
            _mm256_blendv_epi8(_mm256_set1_epi32(6), cf.f, _mm256_castps_si256(cf.ok)));
        // cube_texel_x8's index from the same texels.
        _mm256_store_si256(reinterpret_cast<__m256i*>(t), cube_index_x8(cf.f, tu, tv, R, c.pitch));
        for (size_t i = 0; i < 8; ++i) {
          const size_t p = p0 + i;
          if (!m.hit[p]) {
            proj[p] = Proj{0, 0, 0, 6};
            continue;
          }
          proj[p] = Proj{dist[i], uint16_t(iu[i]), uint16_t(iv[i]), uint8_t(f[i])};
          c.pixel_texel[p] = uint32_t(t[i]);
        }
      }
    }
    for (size_t p = p0; p < en; ++p) {
      Proj& q = proj[p];
      q = Proj{0, 0, 0, 6};
      if (p < P && !m.hit[p]) continue;
      const glm::vec3 d = (p < P ? m.pos[p] : o.extra[p - P]) - s;  // a pixel or an eye-ray corner
      q.d = glm::length(d);
      const int f = face_of(d);
      float u = 0, v = 0;
      if (face_uv(d, f, u, v)) q.f = uint8_t(f);
      q.iu = face_texel(u, R), q.iv = face_texel(v, R);
      // Cube::texel(d) from the same face and coordinates (0, 0 where face_uv fails, as there).
      if (p < P)
        c.pixel_texel[p] = uint32_t((size_t(f) * size_t(R) + q.iv) * size_t(c.pitch) + q.iu);
    }
  });
  // 1. Every occluder's footprint records, in parallel over fixed blocks, kept per block in
  //    occluder order (quads and patches by id, then hidden samples) and bucketed by the (face,
  //    band of rows) tasks of step 2 they reach.
  const size_t nq = o.pixel.size(), nh = o.hidden.size(), n = nq + nh;
  constexpr size_t kGrain = 8192;
  std::vector<Buckets>& parts = w.empty_parts((n + kGrain - 1) / kGrain, R);
  parallel_blocks(n, kGrain, [&](size_t b, size_t en) {
    Buckets& out = parts[b / kGrain];
    const __m256 sv[3] = {_mm256_set1_ps(s.x), _mm256_set1_ps(s.y), _mm256_set1_ps(s.z)};
    for (size_t k = b; k < en; ++k) {
      if (k < nq) {
        const size_t f0 = o.first[k];
        const int nc = int(o.corners(k));
        // Every corner a pixel's point on one face (their faces' AND and OR agree, not 6): the
        // box from their projections (the same values footprint() computes), found in one
        // branch-free pass over the corners.
        const uint32_t* cp = &o.corner_px[f0];
        const Proj& a = proj[cp[0]];
        uint16_t u0 = a.iu, u1 = a.iu, v0 = a.iv, v1 = a.iv;
        float dmin = a.d;
        unsigned f_and = a.f, f_or = a.f;
        for (int i = 1; i < nc; ++i) {
          const Proj& q = proj[cp[i]];
          u0 = std::min(u0, q.iu), u1 = std::max(u1, q.iu), v0 = std::min(v0, q.iv);
          v1 = std::max(v1, q.iv), dmin = std::min(dmin, q.d);
          f_and &= q.f, f_or |= q.f;
        }
        if (f_and == f_or && a.f < 6) {
          out.push_back({dmin, o.pixel[k], uint16_t(a.f), u0, u1, v0, v1});
          continue;
        }
        glm::vec3 cs[kMaxPatch * kMaxPatch];
        float e2 = kInf;
        for (int i = 0; i < nc; ++i) {
          cs[i] = o.corner[f0 + size_t(i)] - s;
          e2 = std::min(e2, glm::dot(cs[i], cs[i]));
        }
        footprint(R, cs, nc, std::sqrt(e2), o.pixel[k], out);
      } else if (simd && k + 8 <= en) {
        // 8 hidden samples: sphere_footprint's single-face box on all lanes (its operations in
        // its order); a lane near a face's border (or the light inside its sphere) one at a time.
        const size_t h = k - nq;
        __m256 d[3];
        load_vec3x8(&o.hidden[h], d);
        for (size_t i = 0; i < 3; ++i) d[i] = _mm256_sub_ps(d[i], sv[i]);
        const __m256 dist = _mm256_sqrt_ps(dot_x8(d, d));
        const CubeFaceX8 cf = cube_face_x8(d);
        const __m256 rv = _mm256_set1_ps(r), one = _mm256_set1_ps(1.0f),
                     minus_one = _mm256_set1_ps(-1.0f), two_r = _mm256_set1_ps(2.0f * r);
        const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7FFFFFFF));
        const __m256 den = _mm256_sub_ps(cf.m, rv);
        const __m256 du = _mm256_div_ps(
            _mm256_mul_ps(rv, _mm256_add_ps(one, _mm256_and_ps(cf.u, abs_mask))), den);
        const __m256 dv = _mm256_div_ps(
            _mm256_mul_ps(rv, _mm256_add_ps(one, _mm256_and_ps(cf.v, abs_mask))), den);
        const __m256 u0 = _mm256_sub_ps(cf.u, du), u1 = _mm256_add_ps(cf.u, du);
        const __m256 v0 = _mm256_sub_ps(cf.v, dv), v1 = _mm256_add_ps(cf.v, dv);
        auto ge = [](__m256 x, __m256 y) { return _mm256_cmp_ps(x, y, _CMP_GE_OQ); };
        const __m256 boxed = _mm256_and_ps(
            _mm256_and_ps(_mm256_and_ps(gt_x8(dist, two_r), cf.ok), gt_x8(cf.m, two_r)),
            _mm256_and_ps(_mm256_and_ps(ge(u0, minus_one), ge(one, u1)),
                          _mm256_and_ps(ge(v0, minus_one), ge(one, v1))));
        alignas(32) int32_t f8[8], ti[4][8];
        alignas(32) float dm[8];
        _mm256_store_si256(reinterpret_cast<__m256i*>(f8), cf.f);
        _mm256_store_si256(reinterpret_cast<__m256i*>(ti[0]), face_texel_x8(u0, R));
        _mm256_store_si256(reinterpret_cast<__m256i*>(ti[1]), face_texel_x8(u1, R));
        _mm256_store_si256(reinterpret_cast<__m256i*>(ti[2]), face_texel_x8(v0, R));
        _mm256_store_si256(reinterpret_cast<__m256i*>(ti[3]), face_texel_x8(v1, R));
        _mm256_store_ps(dm, _mm256_sub_ps(dist, rv));
        const unsigned in_face = unsigned(_mm256_movemask_ps(boxed));
        for (size_t i = 0; i < 8; ++i) {
          const uint32_t id = kSampleBit | o.hidden_id[h + i];
          if (in_face >> i & 1) {
            out.push_back({dm[i], id, uint16_t(f8[i]), uint16_t(ti[0][i]), uint16_t(ti[1][i]),
                           uint16_t(ti[2][i]), uint16_t(ti[3][i])});
            continue;
          }
          const glm::vec3 ds = o.hidden[h + i] - s;
          const float dd = glm::length(ds);
          if (dd > 2.0f * r) sphere_footprint(R, ds, r, dd - r, id, out);
        }
        k += 7;
      } else {
        const glm::vec3 d = o.hidden[k - nq] - s;
        const float dist = glm::length(d);
        if (!(dist > 2.0f * r)) continue;  // the light is inside the sample's sphere
        sphere_footprint(R, d, r, dist - r, kSampleBit | o.hidden_id[k - nq], out);
      }
    }
  });
  fill_texels(parts, c);
}

// Draws the orthographic shadow map of a directional light toward unit L (size R x R over the
// occluders' extent across L) into w.cube: the same footprints as a cube face's, in the map's
// texel coordinates, distances from the plane through the occluder nearest the light.
void build_ortho(const PointLightMaps& m, const PointLightRelighter::Occluders& o, int size,
                 float r, const glm::vec3& L, FrameScratch& w) {
  PointLightRelighter::Cube& c = w.cube;
  c.R = std::max(8, size);
  c.pitch = c.R + PointLightRelighter::Cube::kRowPad;
  c.faces = 1;
  c.ortho = true;
  c.r = r;
  c.L = L;
  const glm::vec3 up = std::fabs(L.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
  c.ax = glm::normalize(glm::cross(up, L));
  c.ay = glm::cross(L, c.ax);
  const int R = c.R;
  // The extent: every occluder corner and hidden sample (with its box).
  float u0 = kInf, u1 = -kInf, v0 = kInf, v1 = -kInf, top = -kInf;
  auto grow = [&](const glm::vec3& x, float pad) {
    const float u = glm::dot(c.ax, x), v = glm::dot(c.ay, x), t = glm::dot(L, x);
    u0 = std::min(u0, u - pad), u1 = std::max(u1, u + pad), v0 = std::min(v0, v - pad);
    v1 = std::max(v1, v + pad), top = std::max(top, t + pad);
  };
  for (size_t q = 0; q < o.pixel.size(); ++q)
    for (size_t i = o.first[q]; i < o.first[q + 1]; ++i) grow(o.corner[i], 0.0f);
  for (const glm::vec3& x : o.hidden) grow(x, r);
  if (!(u1 >= u0)) u0 = u1 = v0 = v1 = top = 0.0f;  // no occluders
  const float extent = std::max({u1 - u0, v1 - v0, 1e-6f});
  c.u0 = u0, c.v0 = v0, c.top = top;
  c.inv = float(R) / (extent * (1.0f + 1e-6f));
  auto texel_of = [R](float t) { return uint16_t(std::clamp(int(std::floor(t)), 0, R - 1)); };
  // 0. Every hit pixel's point: its map coordinates (in texels), distance and texel.
  const size_t P = m.count();
  std::vector<OrthoProj>& proj = w.ortho_proj;
  proj.resize(P + o.extra.size());  // every entry written below (in parallel)
  c.pixel_texel.resize(P);
  parallel_blocks(P + o.extra.size(), 8192, [&](size_t b, size_t en) {
    for (size_t p = b; p < en; ++p) {
      OrthoProj& q = proj[p];
      q = OrthoProj{0, 0, 0};
      if (p < P && !m.hit[p]) continue;
      const glm::vec3& x = p < P ? m.pos[p] : o.extra[p - P];
      q.u = (glm::dot(c.ax, x) - c.u0) * c.inv;
      q.v = (glm::dot(c.ay, x) - c.v0) * c.inv;
      q.d = c.dist(x);
      if (p < P) c.pixel_texel[p] = uint32_t(c.ortho_texel(x));
    }
  });
  // 1. The footprints, bucketed as build_cube's.
  const size_t nq = o.pixel.size(), nh = o.hidden.size(), n = nq + nh;
  constexpr size_t kGrain = 8192;
  std::vector<Buckets>& parts = w.empty_parts((n + kGrain - 1) / kGrain, R);
  parallel_blocks(n, kGrain, [&](size_t b, size_t en) {
    Buckets& out = parts[b / kGrain];
    for (size_t k = b; k < en; ++k) {
      float u0k = kInf, u1k = -kInf, v0k = kInf, v1k = -kInf, dmin = kInf;
      uint32_t id = 0;
      auto add = [&](float u, float v, float d, float pad) {
        u0k = std::min(u0k, u - pad), u1k = std::max(u1k, u + pad);
        v0k = std::min(v0k, v - pad), v1k = std::max(v1k, v + pad), dmin = std::min(dmin, d - pad);
      };
      if (k < nq) {
        id = o.pixel[k];
        for (size_t i = o.first[k]; i < o.first[k + 1]; ++i) {
          const OrthoProj& q = proj[o.corner_px[i]];
          add(q.u, q.v, q.d, 0.0f);
        }
      } else {
        const glm::vec3& x = o.hidden[k - nq];
        id = kSampleBit | o.hidden_id[k - nq];
        const float pu = r * c.inv;
        u0k = (glm::dot(c.ax, x) - c.u0) * c.inv - pu, u1k = u0k + 2.0f * pu;
        v0k = (glm::dot(c.ay, x) - c.v0) * c.inv - pu, v1k = v0k + 2.0f * pu;
        dmin = c.dist(x) - r;
      }
      out.push_back({dmin, id, 0, texel_of(u0k), texel_of(u1k), texel_of(v0k), texel_of(v1k)});
    }
  });
  fill_texels(parts, c);
}

// Whether the entry `id` of texel t (the nearest occluder over it) leaves a receiver at x with
// geometric normal ng, at distance dist from the light, lit: its point lies in the receiver's
// tangent plane (2% of their distance plus `slack`: a plane does not shadow itself), or it is
// no nearer than dist less 1e-3·dist + slack (+ the box's half-size for a hidden sample).
// A directional light's occluder that faces away from it (N_g·L < 0) is lit from its other
// side: a shell between the light and the receiver, with no tangent-plane or neighbourhood
// slack (a wall just under a ceiling is in the ceiling's shadow, not on its concave corner).
inline bool back_facing(const PointLightMaps& m, const PointLightRelighter::Cube& c, uint32_t q) {
  if (!c.ortho) return false;
  const glm::vec3& n = (q & kSampleBit) ? m.indirect->ls_ng[q & ~kSampleBit] : m.ng[q];
  return glm::dot(n, c.L) < 0.0f;
}

// Fetches the point of texel entry `id` (a quad's pixel or a hidden sample) toward the cache.
inline void prefetch_occluder(const PointLightMaps& m, uint32_t id) {
  if (id == kNoQuad) return;
  if (id & kSampleBit)
    __builtin_prefetch(&m.indirect->ls_org[id & ~kSampleBit]);
  else
    __builtin_prefetch(&m.pos[id]);
}

inline bool entry_leaves_lit(const PointLightMaps& m, const PointLightRelighter::Cube& c, size_t t,
                             const glm::vec3& x, const glm::vec3& ng, float dist, float slack) {
  const uint32_t q = c.texels[t].id;
  if (q == kNoQuad) return true;
  const bool sample = (q & kSampleBit) != 0;
  if (back_facing(m, c, q)) return c.texels[t].depth >= dist * (1.0f - 1e-3f);
  const glm::vec3 y = sample ? m.indirect->ls_org[q & ~kSampleBit] : m.pos[q];
  const float extra = sample ? c.r : 0.0f;
  const glm::vec3 xy = y - x;
  if (std::fabs(glm::dot(ng, xy)) <= 0.02f * glm::length(xy) + slack + extra) return true;
  return c.texels[t].depth >= dist * (1.0f - 1e-3f) - slack - extra;
}

// Pixel p lit by the light at c.s (the shadow test only).
inline bool pixel_lit(const PointLightMaps& m, const PointLightRelighter::Cube& c, size_t p) {
  const size_t t = c.pixel_texel[p];
  const uint32_t q = c.texels[t].id;
  if (q == kNoQuad) return true;
  if (!(q & kSampleBit) && !back_facing(m, c, q)) {  // p's own ±2-pixel neighbourhood
    const int W = m.width;
    const int px = int(p % size_t(W)), py = int(p / size_t(W));
    const int qx = int(q % uint32_t(W)), qy = int(q / uint32_t(W));
    int dx = std::abs(px - qx);
    dx = std::min(dx, W - dx);
    if (dx <= 2 && std::abs(py - qy) <= 2) return true;
  }
  const float fp = glm::length(m.pos[p] - glm::vec3(m.eye)) * 6.2831853f / float(m.width);
  return entry_leaves_lit(m, c, t, m.pos[p], m.ng[p], c.dist(m.pos[p]), 2.0f * fp);
}

// The entries (id, depth) of texels t of the lanes set in `want` (the others: kNoQuad, 0).
inline void texel_entries_x8(const PointLightRelighter::Cube& c, __m256i t, __m256i want,
                             __m256i& q, __m256& depth) {
  const int* tex = reinterpret_cast<const int*>(c.texels.data());
  const __m256i t2 = _mm256_add_epi32(t, t);
  q = _mm256_mask_i32gather_epi32(_mm256_set1_epi32(-1), tex, t2, want, 4);
  depth = _mm256_mask_i32gather_ps(_mm256_setzero_ps(), reinterpret_cast<const float*>(tex) + 1, t2,
                                   _mm256_castsi256_ps(want), 4);
}

// entry_leaves_lit of 8 receivers at x (normal ng, slack per lane) whose texel entries are
// (q, depth), for the lanes set in `need` (the others: 0 bits), a point light's cube: the same
// single-precision operations in the same order, the occluders' points by AVX2 gathers (32-bit
// offsets: lit_x8_fits).
inline unsigned entry_leaves_lit_x8(const PointLightMaps& m, const PointLightRelighter::Cube& c,
                                    __m256i q, __m256 depth, const __m256 x[3], const __m256 ng[3],
                                    __m256 slack, __m256i need) {
  const __m256i none = _mm256_cmpeq_epi32(q, _mm256_set1_epi32(-1));
  unsigned lit = unsigned(_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_and_si256(none, need))));
  need = _mm256_andnot_si256(none, need);
  if (_mm256_testz_si256(need, need)) return lit;
  const __m256i sbit = _mm256_set1_epi32(int(kSampleBit));
  const __m256i sample = _mm256_cmpeq_epi32(_mm256_and_si256(q, sbit), sbit);
  __m256 xs[3], y[3], xy[3];
  for (int k = 0; k < 3; ++k) xs[k] = _mm256_sub_ps(x[k], _mm256_set1_ps(c.s[k]));
  const __m256 dist = _mm256_sqrt_ps(dot_x8(xs, xs));
  const __m256i quad_need = _mm256_andnot_si256(sample, need);
  const __m256i sample_need = _mm256_and_si256(sample, need);
  const __m256i i3 = _mm256_mullo_epi32(_mm256_andnot_si256(sbit, q), _mm256_set1_epi32(3));
  const float* pos = &m.pos[0].x;
  const float* ls = m.indirect && !m.indirect->ls_org.empty() ? &m.indirect->ls_org[0].x : pos;
  for (int k = 0; k < 3; ++k) {
    y[k] = _mm256_mask_i32gather_ps(_mm256_setzero_ps(), pos + k, i3,
                                    _mm256_castsi256_ps(quad_need), 4);
    y[k] = _mm256_mask_i32gather_ps(y[k], ls + k, i3, _mm256_castsi256_ps(sample_need), 4);
    xy[k] = _mm256_sub_ps(y[k], x[k]);
  }
  const __m256 extra = _mm256_and_ps(_mm256_castsi256_ps(sample), _mm256_set1_ps(c.r));
  const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7FFFFFFF));
  const __m256 dn = _mm256_and_ps(dot_x8(ng, xy), abs_mask);
  const __m256 tangent = _mm256_cmp_ps(
      dn,
      _mm256_add_ps(
          _mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(0.02f), _mm256_sqrt_ps(dot_x8(xy, xy))),
                        slack),
          extra),
      _CMP_LE_OQ);
  const __m256 deep = _mm256_cmp_ps(
      depth,
      _mm256_sub_ps(_mm256_sub_ps(_mm256_mul_ps(dist, _mm256_set1_ps(1.0f - 1e-3f)), slack), extra),
      _CMP_GE_OQ);
  return lit | unsigned(_mm256_movemask_ps(
                   _mm256_and_ps(_mm256_castsi256_ps(need), _mm256_or_ps(tangent, deep))));
}

// Whether the 8-wide shadow tests apply: a point light's cube (not an orthographic map), and
// the gathers' 32-bit offsets, 2·(cube texels) and 3·(pixels or samples), below 2^31.
inline bool lit_x8_fits(const PointLightMaps& m, const PointLightRelighter::Cube& c) {
  constexpr size_t kMax = size_t(1) << 31;
  const size_t samples = m.indirect ? m.indirect->ls_org.size() : 0;
  return !c.ortho && 2 * c.texels.size() < kMax && 3 * std::max(m.count(), samples) < kMax;
}

// pixel_lit of the 8 pixels p0 + i whose bit i is set in `cand` (the others: 0 bits), where
// lit_x8_fits: the same single-precision operations in the same order, every branch on all
// lanes, the texel entries and occluder points by AVX2 gathers, the pixels' columns and rows by
// a double-precision division (exact below 2^31).
inline unsigned pixel_lit_x8(const PointLightMaps& m, const PointLightRelighter::Cube& c, size_t p0,
                             unsigned cand) {
  const __m256i want = lanes_of_bits(cand);
  __m256i q;
  __m256 depth;
  texel_entries_x8(c, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(&c.pixel_texel[p0])),
                   want, q, depth);
  const __m256i ones = _mm256_set1_epi32(-1);
  const __m256i none = _mm256_cmpeq_epi32(q, ones);
  const __m256i sbit = _mm256_set1_epi32(int(kSampleBit));
  const __m256i sample = _mm256_cmpeq_epi32(_mm256_and_si256(q, sbit), sbit);
  // p's own ±2-pixel neighbourhood (a quad's entry): columns wrap.
  const int W = m.width;
  auto col_row = [W](__m256i i, __m256i& x, __m256i& y) {
    const __m256d w = _mm256_set1_pd(double(W));
    const __m128i lo = _mm256_castsi256_si128(i), hi = _mm256_extracti128_si256(i, 1);
    // i as unsigned (a pixel id is below 2^31): exact in double.
    const __m128i ylo = _mm256_cvttpd_epi32(_mm256_div_pd(_mm256_cvtepi32_pd(lo), w));
    const __m128i yhi = _mm256_cvttpd_epi32(_mm256_div_pd(_mm256_cvtepi32_pd(hi), w));
    y = _mm256_inserti128_si256(_mm256_castsi128_si256(ylo), yhi, 1);
    x = _mm256_sub_epi32(i, _mm256_mullo_epi32(y, _mm256_set1_epi32(W)));
  };
  __m256i px, py, qx, qy;
  col_row(_mm256_add_epi32(_mm256_set1_epi32(int(p0)), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)),
          px, py);
  col_row(_mm256_andnot_si256(sbit, q), qx, qy);
  __m256i dx = _mm256_abs_epi32(_mm256_sub_epi32(px, qx));
  dx = _mm256_min_epi32(dx, _mm256_sub_epi32(_mm256_set1_epi32(W), dx));
  const __m256i two = _mm256_set1_epi32(2);
  const __m256i near = _mm256_andnot_si256(
      _mm256_or_si256(
          sample,
          _mm256_or_si256(_mm256_cmpgt_epi32(dx, two),
                          _mm256_cmpgt_epi32(_mm256_abs_epi32(_mm256_sub_epi32(py, qy)), two))),
      ones);
  const __m256i lit_now = _mm256_or_si256(none, near);
  const __m256i need = _mm256_andnot_si256(lit_now, want);
  unsigned lit = unsigned(_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_and_si256(lit_now, want))));
  if (_mm256_testz_si256(need, need)) return lit;
  // entry_leaves_lit for the others.
  __m256 x[3], ng[3], xe[3];
  load_vec3x8(&m.pos[p0], x);
  load_vec3x8(&m.ng[p0], ng);
  const glm::vec3 e(m.eye);
  for (int k = 0; k < 3; ++k) xe[k] = _mm256_sub_ps(x[k], _mm256_set1_ps(e[k]));
  const __m256 fp =
      _mm256_div_ps(_mm256_mul_ps(_mm256_sqrt_ps(dot_x8(xe, xe)), _mm256_set1_ps(6.2831853f)),
                    _mm256_set1_ps(float(W)));
  const __m256 slack = _mm256_mul_ps(_mm256_set1_ps(2.0f), fp);
  return lit | entry_leaves_lit_x8(m, c, q, depth, x, ng, slack, need);
}

}  // namespace

// The cache light samples a frame tests (IndirectOperator::plan's b0_samples, or all), in that
// order as lanes: index, point, shading and geometric normal, each coordinate its own array.
struct PointLightRelighter::Samples {
  std::vector<uint32_t> index;
  std::array<std::vector<float>, 3> org, n, ng;
  size_t size() const { return index.size(); }
  uint64_t bytes() const { return size() * (sizeof(uint32_t) + 9 * sizeof(float)); }
};

// The pixels' BRDF inputs as BrdfLanes, one per block of kLanes pixels (l unused: each frame's
// L comes apart), for the 8-wide pixel pass: no per-lane gathers of the lit pixels.
struct PointLightRelighter::Pixels {
  std::vector<BrdfLanes> block;
  uint64_t bytes() const { return block.size() * sizeof(BrdfLanes); }
};

PointLightRelighter::PointLightRelighter(PointLightMaps maps, ShadowOptions opt)
    : m_(std::move(maps)), opt_(opt) {
  {
    auto px = std::make_shared<Pixels>();
    const size_t P = m_.count();
    px->block.resize((P + kLanes - 1) / kLanes);
    const BrdfParams none{};
    for (size_t p = 0; p < px->block.size() * kLanes; ++p) {
      BrdfLanes& b = px->block[p / kLanes];
      if (p < P)
        b.set(int(p % kLanes), m_.brdf[p], m_.n[p], m_.v[p], glm::vec3(0.0f));
      else  // finite values, never used
        b.set(int(p % kLanes), none, glm::vec3(0, 0, 1), glm::vec3(0, 0, 1), glm::vec3(0.0f));
    }
    pixels_ = std::move(px);
  }
  auto o = std::make_shared<Occluders>();
  build_quads(m_, opt_.continuity, *o);
  hidden_r_ = o->hidden.empty() ? 0.0f : float(kHiddenRadius * m_.indirect->cell);
  occ_ = std::move(o);
  if (const auto& g = m_.indirect) {
    auto sm = std::make_shared<Samples>();
    const size_t n = g->planned ? g->b0_samples.size() : g->ls_org.size();
    sm->index.resize(n);
    for (int k = 0; k < 3; ++k) sm->org[k].resize(n), sm->n[k].resize(n), sm->ng[k].resize(n);
    for (size_t j = 0; j < n; ++j) {
      const uint32_t i = g->planned ? g->b0_samples[j] : uint32_t(j);
      sm->index[j] = i;
      for (int k = 0; k < 3; ++k) {
        sm->org[size_t(k)][j] = g->ls_org[i][k];
        sm->n[size_t(k)][j] = g->ls_n[i][k];
        sm->ng[size_t(k)][j] = g->ls_ng[i][k];
      }
    }
    samples_ = std::move(sm);
  }
}

void PointLightRelighter::add(const Light& light, RelightAccum& acc, PointLightTimes* times) const {
  using clock = std::chrono::steady_clock;
  auto t0 = clock::now();
  if (acc.width != m_.width || acc.height != m_.height)
    throw std::invalid_argument("PointLightRelighter: accumulator size");
  const bool directional = light.type == LightType::Directional;
  const glm::dvec3 S = light.position;
  const glm::vec3 s(S);
  const PointScale scale(light);
  const glm::vec3 ld = directional ? glm::vec3(glm::normalize(light.direction)) : glm::vec3(0);
  const float ld_scale = float(light.intensity);
  // The 8-wide passes (ShadowOptions::simd) for the plain point light.
  const bool simd = opt_.simd && !directional && scale.plain;
  thread_local FrameScratch scratch;
  if (directional)
    build_ortho(m_, *occ_, opt_.ortho,
                hidden_r_ > 0 ? float(opt_.ortho_hidden * m_.indirect->cell) : 0.0f, ld, scratch);
  else
    build_cube(m_, *occ_, opt_.face, hidden_r_, glm::vec3(S), opt_.simd, scratch);
  const Cube& c = scratch.cube;
  auto t1 = clock::now();
  const glm::vec3 col(light.color);
  const size_t P = m_.count();
  // Indirect first (its gathered samples), then direct + indirect per pixel in one pass.
  const RgbVector* gathered = nullptr;
  const IndirectOperator* g = m_.indirect ? &*m_.indirect : nullptr;
  if (g) {
    const size_t L = g->ls_org.size();
    std::vector<float>& val = scratch.val;
    // Every listed sample is written below; the others are 0 from here on.
    if (val.size() != L) val.assign(L, 0.0f);
    const float bias = float(0.5 * g->cell);
    constexpr size_t kBlock = 1024;
    // Only the samples whose value reaches a pixel (IndirectOperator::plan): the others stay 0.
    const bool listed = g->planned;
    const size_t n = listed ? g->b0_samples.size() : L;
    const bool lanes = simd && samples_ && samples_->size() == n;
    const bool lit_x8 = lit_x8_fits(m_, c);
    parallel_blocks(n, kBlock, [&](size_t b, size_t e) {
      // The samples facing the light, their value unshadowed and their texel (prefetched: the
      // lookups are random reads into the cube), then the shadow tests (point_lit).
      uint32_t tex[kBlock], at[kBlock];
      float unshadowed[kBlock];
      size_t j = b;
      if (lanes) {  // 8 at a time: the loop below's operations, in its order
        const __m256 zero = _mm256_setzero_ps(), inten = _mm256_set1_ps(scale.intensity);
        const __m256 sv[3] = {_mm256_set1_ps(s.x), _mm256_set1_ps(s.y), _mm256_set1_ps(s.z)};
        const Samples& sm = *samples_;
        for (; j + 8 <= e; j += 8) {
          __m256 to[3], d[3], nn[3], ng[3], l[3];
          for (size_t k = 0; k < 3; ++k) {
            const __m256 o = _mm256_loadu_ps(&sm.org[k][j]);
            nn[k] = _mm256_loadu_ps(&sm.n[k][j]);
            ng[k] = _mm256_loadu_ps(&sm.ng[k][j]);
            to[k] = _mm256_sub_ps(sv[k], o);
            d[k] = _mm256_sub_ps(o, sv[k]);  // Cube::locate's x − s
          }
          const __m256 dist = _mm256_sqrt_ps(dot_x8(to, to));
          for (size_t k = 0; k < 3; ++k) l[k] = _mm256_div_ps(to[k], dist);
          const __m256 sc = _mm256_div_ps(inten, _mm256_mul_ps(dist, dist));
          const __m256 nl = dot_x8(nn, l);
          const __m256 ok =
              _mm256_and_ps(_mm256_and_ps(gt_x8(dist, zero), gt_x8(nl, zero)),
                            _mm256_and_ps(gt_x8(dot_x8(ng, l), zero), gt_x8(sc, zero)));
          const __m256i none = _mm256_set1_epi32(int32_t(kNoQuad));
          _mm256_storeu_si256(reinterpret_cast<__m256i*>(&at[j - b]),
                              _mm256_loadu_si256(reinterpret_cast<const __m256i*>(&sm.index[j])));
          _mm256_storeu_si256(
              reinterpret_cast<__m256i*>(&tex[j - b]),
              _mm256_blendv_epi8(none, cube_texel_x8(d, c.R, c.pitch), _mm256_castps_si256(ok)));
          _mm256_storeu_ps(&unshadowed[j - b], _mm256_mul_ps(sc, nl));
          for (unsigned bits = unsigned(_mm256_movemask_ps(ok)); bits; bits &= bits - 1)
            __builtin_prefetch(&c.texels[tex[j - b + size_t(__builtin_ctz(bits))]]);
        }
      }
      for (; j < e; ++j) {
        const size_t i = listed ? g->b0_samples[j] : j;
        at[j - b] = uint32_t(i);
        tex[j - b] = kNoQuad;
        glm::vec3 l = ld;
        float sc = ld_scale;
        if (!directional) {
          const glm::vec3 to = s - g->ls_org[i];
          const float dist = glm::length(to);
          if (!(dist > 0.0f)) continue;
          l = to / dist;
          sc = scale(to, dist);
        }
        const float nl = glm::dot(g->ls_n[i], l), gl = glm::dot(g->ls_ng[i], l);
        if (!(nl > 0.0f) || !(gl > 0.0f) || !(sc > 0.0f)) continue;
        tex[j - b] = uint32_t(c.locate(g->ls_org[i]));
        unshadowed[j - b] = sc * nl;
        __builtin_prefetch(&c.texels[tex[j - b]]);
      }
      // The nearest occluders' points are random reads too: fetched a pass ahead of the tests.
      for (size_t k = 0; k < e - b; ++k)
        if (tex[k] != kNoQuad) prefetch_occluder(m_, c.texels[tex[k]].id);
      size_t k0 = 0;
      if (lanes && lit_x8) {  // 8 at a time: entry_leaves_lit_x8 (the listed samples as lanes)
        const Samples& sm = *samples_;
        const __m256 slack = _mm256_set1_ps(bias);
        for (; k0 + 8 <= e - b; k0 += 8) {
          const __m256i t = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(&tex[k0]));
          const __m256i want = _mm256_xor_si256(
              _mm256_cmpeq_epi32(t, _mm256_set1_epi32(int32_t(kNoQuad))), _mm256_set1_epi32(-1));
          __m256i q;
          __m256 depth, x[3], ng[3];
          texel_entries_x8(c, t, want, q, depth);
          for (size_t d = 0; d < 3; ++d) {
            x[d] = _mm256_loadu_ps(&sm.org[d][b + k0]);
            ng[d] = _mm256_loadu_ps(&sm.ng[d][b + k0]);
          }
          const unsigned lit = entry_leaves_lit_x8(m_, c, q, depth, x, ng, slack, want);
          for (size_t i = 0; i < 8; ++i)
            val[at[k0 + i]] = (lit >> i & 1) ? unshadowed[k0 + i] : 0.0f;
        }
      }
      for (size_t k = k0; k < e - b; ++k) {
        const size_t i = at[k];
        val[i] = tex[k] != kNoQuad && entry_leaves_lit(m_, c, tex[k], g->ls_org[i], g->ls_ng[i],
                                                       c.dist(g->ls_org[i]), bias)
                     ? unshadowed[k]
                     : 0.0f;
      }
    });
    g->cache_b0(val, col, scratch.b0);
    gathered = &g->gather_cache(scratch.b0, scratch.gather);
  }
  auto t2 = clock::now();
  constexpr size_t kTask = 64;  // blocks of kLanes pixels per task
  parallel_blocks(acc.blocks, kTask, [&](size_t b, size_t e) {
    const size_t q0 = b * kLanes, q1 = std::min(P, e * kLanes);
    if (q0 >= q1) return;
    // 1. The lit pixels (facing the light, unshadowed): 8 at a time shaded in place (the plain
    //    point light), the others listed with L and scale for step 2.
    uint32_t lit[kTask * kLanes];
    glm::vec3 lit_l[kTask * kLanes];
    float lit_sc[kTask * kLanes];
    size_t nlit = 0;
    auto prefetch = [&](size_t p) {
      // The shadow lookups are random reads into the cube, then into the occluder's point:
      // the texel fetched 64 pixels ahead, its occluder's point 32 ahead.
      if (p + 64 < P) __builtin_prefetch(&c.texels[c.pixel_texel[p + 64]]);
      if (p + 32 < P) prefetch_occluder(m_, c.texels[c.pixel_texel[p + 32]].id);
    };
    // The task's light in the accumulator's layout (blocks of kLanes pixels, by channel).
    alignas(32) float rgb[3 * kTask * kLanes];
    const size_t nv = 3 * (e - b) * kLanes;
    std::fill(rgb, rgb + nv, 0.0f);
    size_t p0 = q0;
    const bool lit_x8 = lit_x8_fits(m_, c);
    if (simd) {  // 8 at a time: the loop below's operations, in its order
      const __m256 zero = _mm256_setzero_ps(), tiny = _mm256_set1_ps(1e-6f);
      alignas(32) float out8[3][8];
      const __m256 inten = _mm256_set1_ps(scale.intensity);
      const __m256 sv[3] = {_mm256_set1_ps(s.x), _mm256_set1_ps(s.y), _mm256_set1_ps(s.z)};
      alignas(32) float lv[3][8];
      for (; p0 + 8 <= q1; p0 += 8) {
        for (size_t i = 0; i < 8; ++i) prefetch(p0 + i);
        uint64_t hits;
        std::memcpy(&hits, &m_.hit[p0], 8);
        if (!hits) continue;
        __m256 o[3], nn[3], ng[3], to[3], l[3];
        load_vec3x8(&m_.origin[p0], o);
        load_vec3x8(&m_.n[p0], nn);
        load_vec3x8(&m_.ng[p0], ng);
        for (size_t k = 0; k < 3; ++k) to[k] = _mm256_sub_ps(sv[k], o[k]);
        const __m256 dist = _mm256_sqrt_ps(dot_x8(to, to));
        for (size_t k = 0; k < 3; ++k) l[k] = _mm256_div_ps(to[k], dist);
        const __m256 sc = _mm256_div_ps(inten, _mm256_mul_ps(dist, dist));
        const __m256 hit = _mm256_castsi256_ps(_mm256_cmpgt_epi32(
            _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(int64_t(hits))), _mm256_setzero_si256()));
        const __m256 ok =
            _mm256_and_ps(_mm256_and_ps(hit, _mm256_and_ps(gt_x8(dist, tiny), gt_x8(sc, zero))),
                          _mm256_and_ps(gt_x8(dot_x8(nn, l), zero), gt_x8(dot_x8(ng, l), zero)));
        unsigned bits = unsigned(_mm256_movemask_ps(ok));
        if (!bits) continue;
        unsigned shown = 0;
        if (lit_x8)
          shown = pixel_lit_x8(m_, c, p0, bits);
        else
          for (; bits; bits &= bits - 1) {
            const int i = __builtin_ctz(bits);
            if (pixel_lit(m_, c, p0 + size_t(i))) shown |= 1u << i;
          }
        if (!shown) continue;
        // The block's lit lanes shaded in place (brdf_cos_x8 per lane = brdf_cos), written
        // into rgb as step 2 writes them: out · colour · scale, 0 elsewhere.
        for (size_t k = 0; k < 3; ++k) _mm256_store_ps(lv[k], l[k]);
        brdf_cos_x8(pixels_->block[p0 / kLanes], lv, out8);
        const __m256 on = _mm256_castsi256_ps(lanes_of_bits(shown));
        float* r = &rgb[(p0 - q0) / kLanes * 3 * kLanes];
        for (size_t ch = 0; ch < 3; ++ch)
          _mm256_store_ps(r + ch * kLanes,
                          _mm256_and_ps(on, _mm256_mul_ps(_mm256_mul_ps(_mm256_loadu_ps(out8[ch]),
                                                                        _mm256_set1_ps(col[ch])),
                                                          sc)));
      }
    }
    for (size_t p = p0; p < q1; ++p) {
      prefetch(p);
      if (!m_.hit[p]) continue;
      glm::vec3 l = ld;
      float sc = ld_scale;
      if (!directional) {
        const glm::vec3 to = s - m_.origin[p];
        const float dist = glm::length(to);
        if (!(dist > 1e-6f)) continue;
        l = to / dist;
        sc = scale(to, dist);
      }
      if (!(sc > 0.0f) || !(glm::dot(m_.n[p], l) > 0.0f) || !(glm::dot(m_.ng[p], l) > 0.0f))
        continue;
      if (!pixel_lit(m_, c, p)) continue;
      lit[nlit] = uint32_t(p), lit_l[nlit] = l, lit_sc[nlit++] = sc;
    }
    // 2. The listed pixels' direct light (the scalar loop's), 8 at a time (brdf_cos_x8: brdf_cos
    //    bit for bit) · colour · scale, into rgb.
    auto at = [q0](size_t p, size_t ch) {
      const size_t i = p - q0;
      return (i / kLanes * 3 + ch) * kLanes + i % kLanes;
    };
    BrdfLanes in;
    float out[3][8];
    for (size_t k0 = 0; k0 < nlit; k0 += 8) {
      const int n = int(std::min<size_t>(8, nlit - k0));
      for (int i = 0; i < 8; ++i) {
        const size_t k = k0 + size_t(std::min(i, n - 1));  // spare lanes repeat the last
        in.set(i, m_.brdf[lit[k]], m_.n[lit[k]], m_.v[lit[k]], lit_l[k]);
      }
      brdf_cos_x8(in, out);
      for (int i = 0; i < n; ++i)
        for (size_t ch = 0; ch < 3; ++ch)
          rgb[at(lit[k0 + size_t(i)], ch)] = out[ch][i] * col[ch] * lit_sc[k0 + size_t(i)];
    }
    // 3. The indirect light, then into the accumulator (the padding lanes of its last block
    //    add 0).
    if (g) g->add_range(*gathered, q0, q1, rgb, kLanes);
    float* dst = &acc.v[b * 3 * kLanes];
    for (size_t i = 0; i < nv; ++i) dst[i] += rgb[i];
  });
  if (times) {
    auto sec = [](clock::duration d) { return std::chrono::duration<double>(d).count(); };
    times->cube = sec(t1 - t0);
    times->indirect = sec(t2 - t1);
    times->pixels = sec(clock::now() - t2);
  }
}

uint64_t PointLightRelighter::memory_bytes() const {
  const uint64_t P = m_.count();
  uint64_t b = P * (1 + 5 * sizeof(glm::vec3) + sizeof(BrdfParams));
  if (m_.indirect) b += m_.indirect->bytes();
  if (samples_) b += samples_->bytes();
  if (pixels_) b += pixels_->bytes();
  return b + uint64_t(6) * uint64_t(opt_.face) * uint64_t(opt_.face + Cube::kRowPad) * 8;
}

json PointLightRelighter::describe() const {
  return {
      {"model", "nearfield"},
      {"shadow", "ID shadow cube map from the panorama surface (pointlight.hpp)"},
      {"shadow_face", opt_.face},
      {"continuity", opt_.continuity},
      {"indirect", m_.indirect ? json(fmt::format("bake GI operators, {} bounces, {} cache points",
                                                  m_.indirect->bounces, m_.indirect->org.size()))
                               : json("none (the bake has no bounces)")}};
}

}  // namespace pano
