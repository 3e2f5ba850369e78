// The occluder proxy (bake/occluders.hpp): simplification against its stated error, masked
// triangles kept with their alpha, the file's round trip, and bad files refused.
//   - A flat 40x40-quad floor simplifies to a handful of triangles at 0 error (it is a plane).
//   - A 64x32 UV sphere of radius 1 at a 5 mm bound: the reached error is stated and ≤ the
//     bound, every source vertex lies within 1.5x it of the simplified surface (point-to-
//     triangle distance, measured: 1.35x), and there are fewer triangles.
//   - An alpha-masked quad (a tileable 300x200 RGBA texture: reduced to 256x171) keeps its
//     two triangles; its alpha at 2,000 random points equals the bake's surface_alpha to the
//     reduction's error (0.02, about the alpha's change over half a source texel; 0 where the
//     texture needs no reduction) plus u8 storage's
//     0.5/255, and no point is on the other side of the cutoff beyond that.
//   - ProxyShadows (opaque BVH first, then the masked one) blocks exactly the rays one BVH over
//     the whole proxy blocks.
//   - occluders.bin round-trips value for value; truncated, corrupt, foreign (other bake hash),
//     out-of-range indices, NaN vertices, a mask of the wrong size and a dangling material are
//     refused as BadInput naming the file, with what is wrong.
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "bake_testscenes.hpp"
#include "panorelight/bake/occluders.hpp"
#include "panorelight/bake/raytrace.hpp"
#include "panorelight/bake/shading.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/math/lanes.hpp"
#include "panorelight/relight/proxy_shadows.hpp"
#include "testutil.hpp"

using namespace pano;
using namespace pano::test;
namespace fs = std::filesystem;

namespace {

void add_floor(Scene& s, uint32_t m, int n) {
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      add_quad(s, {-2.0f + 4.0f * float(i) / float(n), 0, -2.0f + 4.0f * float(j) / float(n)},
               {4.0f / float(n), 0, 0}, {0, 0, 4.0f / float(n)}, m);
}

Texture rgba(int w, int h) {
  Texture t;
  t.width = w, t.height = h, t.channels = 4;
  t.data.resize(size_t(w) * size_t(h) * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = &t.data[(size_t(y) * size_t(w) + size_t(x)) * 4];
      p[0] = p[1] = p[2] = 1.0f;
      // Leaves: smooth blobs of alpha, tileable (the repeat wrap blends the first and last
      // texels: a seam in the alpha would be one no reduction keeps).
      const double pi2 = 6.283185307179586;
      p[3] =
          float(0.5 + 0.5 * std::sin(pi2 * 3 * (x + 0.5) / w) * std::cos(pi2 * 2 * (y + 0.5) / h));
    }
  return t;
}

// A masked quad with the texture, its factor alpha 0.9 and a cutoff of 0.4.
Scene masked_quad(int w, int h) {
  Scene s;
  s.textures.push_back(rgba(w, h));
  Material mm = lambert(glm::vec3(1.0f), true);
  mm.alpha_mode = AlphaMode::Mask;
  mm.alpha_cutoff = 0.4f;
  mm.base_color_factor.w = 0.9f;
  mm.base_color_texture.texture = 0;
  add_quad(s, {-1, 1, -1}, {2, 0, 0}, {0, 0, 2}, add_material(s, mm));
  add_floor(s, add_material(s, lambert()), 4);
  finish(s);
  return s;
}

double point_triangle_distance(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                               const glm::dvec3& c) {
  // Ericson, Real-Time Collision Detection 5.1.5: the closest point by Voronoi regions.
  const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return glm::length(p - a);
  const glm::dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return glm::length(p - b);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return glm::length(p - (a + ab * (d1 / (d1 - d3))));
  const glm::dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return glm::length(p - c);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return glm::length(p - (a + ac * (d2 / (d2 - d6))));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return glm::length(p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))));
  const double den = 1.0 / (va + vb + vc);
  return glm::length(p - (a + ab * (vb * den) + ac * (vc * den)));
}

double distance_to(const OccluderProxy& p, const glm::dvec3& x) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t t = 0; t < p.triangles(); ++t)
    best = std::min(best, point_triangle_distance(x, p.positions[p.indices[t * 3]],
                                                  p.positions[p.indices[t * 3 + 1]],
                                                  p.positions[p.indices[t * 3 + 2]]));
  return best;
}

// p written to <a fresh temp dir named `name`>/occluders.bin; returns that path.
std::string written(const OccluderProxy& p, const std::string& name) {
  const std::string path = temp_dir(name) + "/occluders.bin";
  write_occluders(path, p, {});
  return path;
}

void expect_refused(const std::string& path, const std::string& what,
                    const std::string& hash = "") {
  try {
    if (hash.empty())
      read_occluders(path);
    else
      read_occluders(path, hash);
    ADD_FAILURE() << path << ": accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput) << e.what();
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(Occluders, FlatFloorSimplifiesToAFewTrianglesAtNoError) {
  Scene s;
  add_floor(s, add_material(s, lambert()), 40);
  finish(s);
  const OccluderProxy p = build_occluders(s, 0.005, "h");
  std::printf("floor: %zu source triangles -> %zu, error %.2e m\n", s.triangles.size(),
              p.triangles(), p.error_m);
  EXPECT_EQ(p.source_triangles, 3200u);
  // Simplified per 2 m cell with its border locked (occluders.cpp): the 4 m floor's 4 cells
  // keep their outlines of 80 vertices, each filled by the fewest triangles, 78.
  EXPECT_LE(p.triangles(), 4u * 78u);
  EXPECT_GE(p.triangles(), 2u);
  EXPECT_LE(p.error_m, 1e-6);
  EXPECT_EQ(p.masked_triangles(), 0u);
}

TEST(Occluders, SphereStaysWithinItsStatedError) {
  Scene s;
  add_sphere(s, {0, 1, 0}, 1.0f, 32, 64, add_material(s, lambert()));
  finish(s);
  const double bound = 0.005;
  const OccluderProxy p = build_occluders(s, bound, "h");
  double worst = 0;
  for (const glm::vec3& v : s.positions) worst = std::max(worst, distance_to(p, glm::dvec3(v)));
  std::printf("sphere: %zu source triangles -> %zu, stated error %.4f m, worst vertex %.4f m\n",
              s.triangles.size(), p.triangles(), p.error_m, worst);
  // The facets' own sag is 1.2 mm (r(1 − cos π/64)): 5 mm allows edges about twice as long.
  EXPECT_LT(p.triangles(), s.triangles.size() * 3 / 4);
  EXPECT_GT(p.error_m, 0.0);
  EXPECT_LE(p.error_m, bound * 1.0001);
  // meshopt's error is its quadric estimate: the source vertices' measured distance to the
  // proxy reached 1.35x it here (the file states meshopt's figure; DESIGN.md says so).
  EXPECT_LE(worst, 1.5 * p.error_m);
  const OccluderProxy exact = build_occluders(s, 0.0, "h");
  EXPECT_EQ(exact.error_m, 0.0);
}

TEST(Occluders, MaskedTrianglesKeepTheBakesAlpha) {
  for (auto [w, h, tol] : {std::tuple{300, 200, 0.02}, std::tuple{64, 32, 1e-6}}) {
    const Scene s = masked_quad(w, h);
    const OccluderProxy p = build_occluders(s, 0.005, "h");
    ASSERT_EQ(p.masked_triangles(), 2u);
    ASSERT_EQ(p.masks.size(), 1u);
    EXPECT_EQ(p.masks[0].width, w > kMaxMaskSize ? kMaxMaskSize : w);
    EXPECT_EQ(p.masks[0].height, w > kMaxMaskSize ? 171 : h);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    double worst = 0;
    size_t disagree = 0;
    for (int k = 0; k < 2000; ++k) {
      float u = U(rng), v = U(rng);
      if (u + v > 1) u = 1 - u, v = 1 - v;
      const uint32_t t = uint32_t(k % 2);  // the quad's triangles come first in the scene
      const float want = surface_alpha(s, t, u, v), got = p.masked_alpha(t, u, v);
      worst = std::max(worst, double(std::fabs(want - got)));
      // On which side of the cutoff: off only within the alpha's error of it.
      disagree += (want < 0.4f) != p.lets_light_through(t, u, v) &&
                  std::fabs(want - 0.4f) > tol + 0.5 / 255.0;
    }
    std::printf("masked %dx%d: worst alpha error %.2e\n", w, h, worst);
    // u8 storage: 0.5/255 · 0.9 at most, plus the reduction's filter error where reduced.
    EXPECT_LE(worst, tol + 0.5 / 255.0);
    EXPECT_EQ(disagree, 0u);
  }
}

// ProxyShadows traces the opaque BVH, then the masked one for the lanes still lit: every ray is
// blocked exactly as by one BVH over the whole proxy. Rays from the floor up through the masked
// quad (partly covered by an opaque roof above it) toward 1,024 directions: lit, blocked by the
// roof, by a leafy texel and let through by a clear one all occur.
TEST(Occluders, ProxyShadowsBlockAsOneBvhOverTheWholeProxy) {
  Scene s = masked_quad(300, 200);
  add_quad(s, {-1, 2, -1}, {1, 0, 0}, {0, 0, 2}, add_material(s, lambert()));
  finish(s);
  const OccluderProxy p = build_occluders(s, 0.0, "hash");
  ASSERT_EQ(p.masked_triangles(), 2u);
  const ProxyShadows shadows(p);
  const Scene all_scene = occluder_scene(p);
  const RayTracer all(all_scene);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> U(-1.0f, 1.0f);
  int counts[2][2] = {};  // [one BVH blocks][ProxyShadows lights]
  for (int b = 0; b < 128; ++b) {
    alignas(32) float ox[8], oy[8], oz[8], dx[8], dy[8], dz[8], tf[8];
    RayPacket8 r{};
    for (int k = 0; k < 8; ++k) {
      const glm::vec3 d = glm::normalize(glm::vec3(U(rng), 1.5f, U(rng)));
      ox[k] = 0.8f * U(rng), oy[k] = 0.01f, oz[k] = 0.8f * U(rng);
      dx[k] = d.x, dy[k] = d.y, dz[k] = d.z;
      tf[k] = (k & 1) ? std::numeric_limits<float>::infinity() : 1.5f;  // lanes past the roof
      r.valid[k] = -1, r.org_x[k] = ox[k], r.org_y[k] = oy[k], r.org_z[k] = oz[k];
      r.dir_x[k] = dx[k], r.dir_y[k] = dy[k], r.dir_z[k] = dz[k], r.tfar[k] = tf[k];
      r.mask[k] = ~0u, r.id[k] = unsigned(k);
    }
    all.occluded8(r);
    const M8 on{_mm256_castsi256_ps(_mm256_set1_epi32(-1))};
    const unsigned lit =
        bits_of(shadows.lit(on, {F8::load(ox), F8::load(oy), F8::load(oz)},
                            {F8::load(dx), F8::load(dy), F8::load(dz)}, F8::load(tf)));
    for (int k = 0; k < 8; ++k) {
      const bool blocked = r.tfar[k] < 0.0f, l = (lit >> k) & 1u;
      EXPECT_NE(blocked, l) << "packet " << b << " lane " << k;
      ++counts[blocked][l];
    }
  }
  std::printf("one BVH: %d blocked, %d lit; ProxyShadows agrees on all\n", counts[1][0],
              counts[0][1]);
  EXPECT_GT(counts[1][0], 100);
  EXPECT_GT(counts[0][1], 100);
}

TEST(Occluders, FileRoundTripsValueForValue) {
  const Scene s = masked_quad(300, 200);
  const OccluderProxy p = build_occluders(s, 0.005, "0123456789abcdef");
  const std::string path = written(p, "occluders-rt");
  EXPECT_EQ(write_occluders(path, p, {}), fs::file_size(path));  // the bytes it reports
  const OccluderProxy q = read_occluders(path, "0123456789abcdef");
  EXPECT_EQ(q.positions, p.positions);
  // meshopt's index codec keeps the triangles' order and winding but may rotate their corners.
  auto same_triangles = [](const std::vector<uint32_t>& a, const std::vector<uint32_t>& b) {
    if (a.size() != b.size()) return false;
    for (size_t t = 0; t < a.size(); t += 3) {
      bool any = false;
      for (int r = 0; r < 3; ++r)
        any = any || (a[t] == b[t + size_t(r)] && a[t + 1] == b[t + size_t(r + 1) % 3] &&
                      a[t + 2] == b[t + size_t(r + 2) % 3]);
      if (!any) return false;
    }
    return true;
  };
  EXPECT_TRUE(same_triangles(q.indices, p.indices));
  EXPECT_TRUE(same_triangles(q.masked_indices, p.masked_indices));
  EXPECT_EQ(q.masked_material, p.masked_material);
  ASSERT_EQ(q.masked_vertices.size(), p.masked_vertices.size());
  for (size_t i = 0; i < p.masked_vertices.size(); ++i) {
    EXPECT_EQ(q.masked_vertices[i].p, p.masked_vertices[i].p);
    EXPECT_EQ(q.masked_vertices[i].uv, p.masked_vertices[i].uv);
    EXPECT_EQ(q.masked_vertices[i].alpha, p.masked_vertices[i].alpha);
  }
  ASSERT_EQ(q.masks.size(), 1u);
  EXPECT_EQ(q.masks[0].data, p.masks[0].data);
  EXPECT_EQ(q.error_m, p.error_m);
  EXPECT_EQ(q.source_triangles, p.source_triangles);
  EXPECT_EQ(q.masked_materials[0].cutoff, 0.4f);
}

TEST(Occluders, BadFilesAreRefused) {
  const Scene s = masked_quad(64, 32);
  const OccluderProxy good = build_occluders(s, 0.005, "0123456789abcdef");
  const std::string path = written(good, "occluders-bad");
  const std::string dir = fs::path(path).parent_path().string();
  std::string bytes;
  {
    std::ifstream f(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), {});
  }
  auto put = [&](const std::string& name, const std::string& b) {
    const std::string p = dir + "/" + name;
    std::ofstream(p, std::ios::binary) << b;
    return p;
  };
  expect_refused(put("truncated.bin", bytes.substr(0, bytes.size() - 7)), "");
  std::string flipped = bytes;
  flipped[flipped.size() - 20] = char(flipped[flipped.size() - 20] ^ 0x5a);
  expect_refused(put("corrupt.bin", flipped), "");
  expect_refused(put("magic.bin", "PANOPL02" + bytes.substr(8)), "");
  expect_refused(path, "from bake 0123456789abcdef, the panorama is from bake ffff",
                 "ffffffffffffffff");

  auto write_bad = [&](const std::string& name, auto&& edit) {
    OccluderProxy b = good;
    edit(b);
    const std::string p = dir + "/" + name;
    write_occluders(p, b, {});
    return p;
  };
  expect_refused(write_bad("index.bin", [](OccluderProxy& b) { b.indices[4] = 1000000; }),
                 "is 1000000, there are");
  expect_refused(write_bad("nan.bin",
                           [](OccluderProxy& b) {
                             b.positions[1].y = std::numeric_limits<float>::quiet_NaN();
                           }),
                 "opaque vertex 1 is not finite");
  expect_refused(write_bad("uv.bin",
                           [](OccluderProxy& b) {
                             b.masked_vertices[0].uv.x = std::numeric_limits<float>::infinity();
                           }),
                 "masked vertex 0 is not finite");
  expect_refused(write_bad("mask.bin", [](OccluderProxy& b) { b.masks[0].data.resize(100); }),
                 "mask.0");
  expect_refused(write_bad("material.bin", [](OccluderProxy& b) { b.masked_material[1] = 7; }),
                 "masked triangle 1: material 7 of 1");
  expect_refused(
      write_bad("dangling.bin", [](OccluderProxy& b) { b.masked_materials[0].mask = 3; }),
      "masked material 0: mask 3 of 1");
  expect_refused(
      write_bad("cutoff.bin", [](OccluderProxy& b) { b.masked_materials[0].cutoff = 2.0f; }),
      "masked material 0: cutoff 2");
  expect_refused(write_bad("big.bin",
                           [](OccluderProxy& b) {
                             b.masks[0].width = 4096;
                             b.masks[0].data.resize(4096 * 32);
                           }),
                 "mask 0: size 4096x32");
}
