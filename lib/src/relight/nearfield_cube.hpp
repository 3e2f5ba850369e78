// panorelight — the near-field point-light model's shadow maps (pointlight.hpp), private to
// lib/src/relight: the cube map of a point light and the orthographic map of a directional one,
// the occluders drawn into them (occluders.cpp, shadow_cube.cpp) and the per-frame work arrays.
#pragma once
#include <tbb/cache_aligned_allocator.h>
#include <glm/vec3.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "panorelight/bake/indirect_operator.hpp"
#include "panorelight/relight/cube_face.hpp"
#include "panorelight/relight/pointlight.hpp"

namespace pano {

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

  // A map of `faces` faces (6: a point light's cube, 1: a directional light's orthographic map)
  // of size max(8, size), hidden samples' boxes of half-size r.
  void begin(int size, int nfaces, float box) {
    R = std::max(8, size);
    pitch = R + kRowPad;
    faces = nfaces;
    ortho = nfaces == 1;
    r = box;
  }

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

namespace nearfield {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr uint32_t kNoQuad = PointLightRelighter::kNoOccluder;
constexpr uint32_t kSampleBit = PointLightRelighter::kSampleBit;
constexpr int kMaxPatch = 3;  // points along an occluder patch's side (build_quads)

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

// The occluders of the panorama's own surface (occluders.cpp).
void build_quads(const PointLightMaps& m, float continuity, PointLightRelighter::Occluders& o);
// Draws the shadow cube of the light at s into w.cube (simd: step 0's pixels 8 at a time).
void build_cube(const PointLightMaps& m, const PointLightRelighter::Occluders& o, int face, float r,
                const glm::vec3& s, bool simd, FrameScratch& w);
// Draws the orthographic shadow map of a directional light toward unit L (size R x R over the
// occluders' extent across L) into w.cube.
void build_ortho(const PointLightMaps& m, const PointLightRelighter::Occluders& o, int size,
                 float r, const glm::vec3& L, FrameScratch& w);

}  // namespace nearfield
}  // namespace pano
