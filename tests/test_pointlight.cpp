// The near-field point-light model (pointlight.hpp) against closed forms, its file, and bad input.
//   - A point light above an opaque disc floating over the floor of a closed box (direct light
//     only): on the floor the umbra is the disc's central projection from the light (a regular
//     64-gon, tested exactly) and the lit floor is ρ·I·cosθ/d². The relit floor must match both
//     on every floor pixel outside a band around the outline — 2 floor pixels, and one of the
//     disc's own pixels (the panorama samples the occluder: its outline is known to that, seen
//     obliquely from the eye) — umbra pixels exactly 0, lit pixels within 0.2% (the shadow-ray
//     origin's offset along N_g and float arithmetic are the only departures).
//   - The seed's model (the tile at L = S − P) is black there: the test states how much better.
//   - pointlight.bin round-trips; a truncated, foreign or corrupt file is refused naming it.
//   - The 8-wide passes (cube_face.hpp, ShadowOptions::simd) are the scalar ones bit for bit.
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "bake_testscenes.hpp"
#include "gl_nearfield_room.hpp"
#include "panorelight/bake/bake.hpp"
#include "panorelight/bake/manifest.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/relight/cube_face.hpp"
#include "panorelight/relight/pointlight.hpp"
#include "panorelight/relight/relight.hpp"
#include "testutil.hpp"

using namespace pano;
using namespace pano::test;
namespace fs = std::filesystem;

namespace {

constexpr float kRho = 0.5f;
constexpr int kSides = 64;
const glm::vec3 kDiscC(0.3f, 0.8f, -0.2f);
constexpr float kDiscR = 0.5f;
const glm::dvec3 kLight(0.25, 1.8, -0.15);
constexpr double kIntensity = 5.0;

// Signed distance from (x, z) to the outline of the regular kSides-gon of circumradius kDiscR
// around kDiscC in the plane y = kDiscC.y (vertex k at angle 2πk/kSides from +x toward +z),
// negative inside (the distance to the nearest edge's line).
double polygon_distance(double x, double z) {
  const double pi = 3.14159265358979323846;
  const double dx = x - kDiscC.x, dz = z - kDiscC.z;
  const double r = std::hypot(dx, dz);
  double a = std::atan2(dz, dx);
  if (a < 0) a += 2 * pi;
  const double seg = 2 * pi / kSides;
  const double t = std::fmod(a, seg) - seg / 2;  // angle from the edge's midpoint normal
  return r * std::cos(t) - kDiscR * std::cos(seg / 2);
}

// The disc: a fan of kSides triangles, double-sided (material m).
void add_disc(Scene& s, uint32_t m) {
  const double pi = 3.14159265358979323846;
  const uint32_t c = add_vertex(s, kDiscC, {0, 1, 0}, {0.5f, 0.5f});
  for (int k = 0; k < kSides; ++k) {
    const double a0 = 2 * pi * k / kSides, a1 = 2 * pi * (k + 1) / kSides;
    const uint32_t v0 =
        add_vertex(s, kDiscC + kDiscR * glm::vec3(float(std::cos(a0)), 0, float(std::sin(a0))),
                   {0, 1, 0}, {0, 0});
    const uint32_t v1 =
        add_vertex(s, kDiscC + kDiscR * glm::vec3(float(std::cos(a1)), 0, float(std::sin(a1))),
                   {0, 1, 0}, {0, 0});
    s.triangles.push_back({c, v1, v0});  // counter-clockwise seen from +y
    s.triangle_material.push_back(m);
  }
}

Scene disc_box() {
  Scene s;
  const uint32_t m = add_material(s, lambert(glm::vec3(kRho), true));
  // Box x, z in [-2, 2], y in [0, 3], faces toward the inside.
  add_quad(s, {-2, 0, 2}, {4, 0, 0}, {0, 0, -4}, m);  // floor, normal +y
  add_quad(s, {-2, 3, -2}, {4, 0, 0}, {0, 0, 4}, m);  // ceiling, normal −y
  add_quad(s, {-2, 0, -2}, {4, 0, 0}, {0, 3, 0}, m);  // back wall z = −2, normal +z
  add_quad(s, {2, 0, 2}, {-4, 0, 0}, {0, 3, 0}, m);   // front wall z = 2, normal −z
  add_quad(s, {-2, 0, 2}, {0, 0, -4}, {0, 3, 0}, m);  // left wall x = −2, normal +x
  add_quad(s, {2, 0, -2}, {0, 0, 4}, {0, 3, 0}, m);   // right wall x = 2, normal −x
  add_disc(s, m);
  finish(s, "disc-box");
  return s;
}

// The disc scenes' bake: 512x256 equirect from above the disc, direct light, no references.
BakeOptions disc_bake_options() {
  BakeOptions o;
  o.pano.mapping = Mapping::Equirect;
  o.pano.width = 512;
  o.pano.height = 256;
  o.grid = "latlong:2x4";
  o.eye = glm::dvec3(-0.6, 2.6, 0.9);
  o.write_ref = false;
  return o;
}

Light the_light() {
  Light l;
  l.type = LightType::Point;
  l.position = kLight;
  l.intensity = kIntensity;
  return l;
}

// A 0.4 x 0.3 rect light at the point light's place, facing down (lights.hpp): its visibility
// is the point light's (taken toward its centre), its scale the rectangle's.
Light the_rect() {
  Light l = the_light();
  l.rect = true;
  l.rect_u = {0.4, 0.0, 0.0};
  l.rect_v = {0.0, 0.0, 0.3};
  return l;
}

// Bakes the box (direct light, the light as held-out) into dir/bake once per process.
std::string baked() {
  static std::string dir;
  if (!dir.empty()) return dir;
  dir = temp_dir("pointlight-disc");
  fs::create_directories(dir);
  std::ofstream(dir + "/lights.json") << lights_to_json({the_light(), the_rect()}).dump();
  BakeOptions o = disc_bake_options();
  o.lights = {dir + "/lights.json"};
  Progress p;
  bake_scene(disc_box(), "disc-box.gltf", dir + "/bake", o, "pano-bake", p, nullptr);
  return dir;
}

}  // namespace

namespace {

// The disc's umbra and the lit floor ρ·cosθ·scale_toward under held-out light `heldout`.
void check_disc_floor(const Light& light, size_t heldout) {
  const std::string dir = baked();
  PointLightRelighter nf(read_pointlight(dir + "/bake/pointlight.bin"));
  const PointLightMaps& m = nf.maps();
  const int W = m.width, H = m.height;
  RelightAccum acc(W, H);
  nf.add(light, acc);
  const Image relit = acc.to_image({}, false);
  const Image truth = read_image(dir + "/bake/" + heldout_name(heldout));

  // The closed form on floor pixels: umbra flag and value.
  std::vector<int8_t> umbra(m.count(), -1);  // -1: not floor
  std::vector<uint8_t> occluder_band(m.count(), 0);
  std::vector<double> want(m.count(), 0.0);
  const glm::dvec3 E = m.eye;
  for (size_t p = 0; p < m.count(); ++p) {
    if (!m.hit[p] || std::fabs(m.pos[p].y) > 1e-3f || m.ng[p].y < 0.999f) continue;
    const glm::dvec3 P(m.pos[p]);
    const glm::dvec3 to = kLight - P;
    const double d = glm::length(to);
    const double t = (double(kDiscC.y) - P.y) / to.y;
    const glm::dvec3 X = P + t * to;
    const double edge = polygon_distance(X.x, X.z);
    umbra[p] = edge < 0 ? 1 : 0;
    // Within one of the disc's own pixel footprints of its outline (the panorama samples the
    // occluder there: its outline is known to that, seen obliquely from the eye).
    const double de = glm::length(X - E);
    const double fp_disc = de * 2 * 3.14159265358979323846 / W / std::max(0.2, (E.y - X.y) / de);
    occluder_band[p] = std::fabs(edge) < fp_disc;
    want[p] = umbra[p] ? 0.0 : kRho * (to.y / d) * light.scale_toward(to, d);
  }
  size_t lit = 0, dark = 0, band = 0, bad_lit = 0, bad_dark = 0, truth_bad = 0;
  double worst = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t p = size_t(y) * size_t(W) + size_t(x);
      if (umbra[p] < 0) continue;
      bool near_outline = false;
      for (int dy = -2; dy <= 2 && !near_outline; ++dy)
        for (int dx = -2; dx <= 2 && !near_outline; ++dx) {
          const int yy = y + dy, xx = ((x + dx) % W + W) % W;
          if (yy < 0 || yy >= H) continue;
          const int8_t u = umbra[size_t(yy) * size_t(W) + size_t(xx)];
          near_outline = u >= 0 && u != umbra[p];
        }
      if (near_outline || occluder_band[p]) {
        ++band;
        continue;
      }
      const double v = relit.data[p * 3], tv = truth.data[p * 3];
      if (umbra[p]) {
        ++dark;
        bad_dark += v != 0.0;
        truth_bad += tv != 0.0;
      } else {
        ++lit;
        const double e = std::fabs(v / want[p] - 1);
        worst = std::max(worst, e);
        bad_lit += e > 2e-3;
        truth_bad += std::fabs(tv / want[p] - 1) > 2e-3;
      }
    }
  std::printf(
      "disc box, %s: %zu lit floor pixels (worst rel. error %.2e), %zu umbra, %zu in the band\n",
      light.rect ? "rect" : "point", lit, worst, dark, band);
  ASSERT_GT(lit, 5000u);
  ASSERT_GT(dark, 1000u);  // the umbra is in view
  EXPECT_EQ(truth_bad, 0u) << "the bake itself departs from the closed form";
  EXPECT_EQ(bad_dark, 0u) << "umbra pixels lit";
  EXPECT_EQ(bad_lit, 0u) << "lit floor pixels off the closed form (worst " << worst << ")";
  // The band is a pixel or two: well below the umbra's own size.
  EXPECT_LT(band, dark);
}

}  // namespace

TEST(PointLight, DiscOverFloorMatchesCentralProjectionAndInverseSquare) {
  check_disc_floor(the_light(), 0);
}

// The rect light through the same relighter and bake: the umbra of its centre, the lit floor
// scaled by the rectangle's factor (test_rect_light.cpp holds that to closed forms).
TEST(PointLight, RectLightOverDiscMatchesItsFactor) {
  check_disc_floor(the_rect(), 1);
}

TEST(PointLight, EveryValueIsFiniteForALightOnASurface) {
  // A light exactly on the floor and one just under the ceiling: pixels within 1e-6 of the
  // light give 0 (pointlight.hpp), all others finite.
  const std::string dir = baked();
  PointLightRelighter nf(read_pointlight(dir + "/bake/pointlight.bin"));
  for (glm::dvec3 s : {glm::dvec3(0.5, 0.0, 0.5), glm::dvec3(-0.4, 2.999999, 0.1)}) {
    Light l = the_light();
    l.position = s;
    RelightAccum acc(nf.maps().width, nf.maps().height);
    nf.add(l, acc);
    for (float v : acc.v) ASSERT_TRUE(std::isfinite(v)) << "light at " << s.y;
  }
}

TEST(PointLight, FileRoundTripsAndBadFilesAreRefused) {
  const std::string dir = baked();
  const std::string f = dir + "/bake/pointlight.bin";
  const PointLightMaps a = read_pointlight(f);
  const std::string g = dir + "/copy.bin";
  write_pointlight(g, a, {});
  const PointLightMaps b = read_pointlight(g);
  EXPECT_EQ(a.bake_hash, b.bake_hash);
  EXPECT_EQ(a.pos, b.pos);
  EXPECT_EQ(a.hit, b.hit);
  EXPECT_FALSE(b.indirect.has_value());  // bounces 0: no operator

  auto refused = [&](const std::string& bytes, const std::string& what) {
    const std::string p = dir + "/bad.bin";
    std::ofstream(p, std::ios::binary) << bytes;
    try {
      read_pointlight(p);
      ADD_FAILURE() << what << ": accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), Exit::BadInput) << what;
      EXPECT_EQ(e.file(), p) << what << ": " << e.what();
    }
  };
  std::ifstream in(f, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  refused(bytes.substr(0, bytes.size() / 2), "truncated");
  refused("PANOXX01" + bytes.substr(8), "another magic");
  refused(bytes.substr(0, 12), "header cut");
  // A corrupt frame: a byte of the data (after the header) flipped; the frame sizes stay valid.
  uint64_t hl = 0;
  std::memcpy(&hl, bytes.data() + 8, 8);
  std::string flipped = bytes;
  flipped[16 + hl + (bytes.size() - 16 - hl) / 2] ^= 0x5A;
  refused(flipped, "a corrupt zstd frame");
  // A model with a NaN hit point, written by the writer: refused on reading.
  PointLightMaps nan = read_pointlight(f);
  size_t first_hit = 0;
  while (!nan.hit[first_hit]) ++first_hit;
  nan.pos[first_hit].y = std::nanf("");
  const std::string nf = dir + "/nan.bin";
  write_pointlight(nf, nan, {});
  std::ifstream nin(nf, std::ios::binary);
  refused(std::string((std::istreambuf_iterator<char>(nin)), std::istreambuf_iterator<char>()),
          "a NaN hit point");
}

// A directional light over the disc floating above an open floor (direct light only): on the
// floor the umbra is the disc's parallel projection along L (the 64-gon moved by −L·h/L.y) and
// the lit floor is ρ·I·(N·L); the near-field directional relight (an orthographic shadow map
// from the panorama surface) matches both outside the same band as the point light's test.
TEST(PointLight, DirectionalLightOverDiscMatchesParallelProjection) {
  static std::string dir;
  if (dir.empty()) {
    dir = temp_dir("pointlight-disc-open");
    Scene s;
    const uint32_t m = add_material(s, lambert(glm::vec3(kRho), true));
    add_quad(s, {-4, 0, 4}, {8, 0, 0}, {0, 0, -8}, m);  // the floor only
    add_disc(s, m);
    finish(s, "disc-open");
    const BakeOptions o = disc_bake_options();
    Progress p;
    bake_scene(s, "disc-open.gltf", dir + "/bake", o, "pano-bake", p, nullptr);
  }
  PointLightRelighter nf(read_pointlight(dir + "/bake/pointlight.bin"));
  const PointLightMaps& m = nf.maps();
  const int W = m.width, H = m.height;
  const glm::dvec3 L = glm::normalize(glm::dvec3(0.35, 1.0, -0.25));
  Light l;
  l.direction = L;
  l.intensity = 2;
  RelightAccum acc(W, H);
  nf.add(l, acc);
  const Image relit = acc.to_image({}, false);
  std::vector<int8_t> umbra(m.count(), -1);
  std::vector<uint8_t> band(m.count(), 0);
  const glm::dvec3 E = m.eye;
  for (size_t p = 0; p < m.count(); ++p) {
    if (!m.hit[p] || std::fabs(m.pos[p].y) > 1e-3f || m.ng[p].y < 0.999f) continue;
    const glm::dvec3 P(m.pos[p]);
    const glm::dvec3 X = P + (double(kDiscC.y) - P.y) / L.y * L;  // up along L to the disc
    const double edge = polygon_distance(X.x, X.z);
    umbra[p] = edge < 0 ? 1 : 0;
    const double de = glm::length(X - E);
    band[p] =
        std::fabs(edge) < de * 2 * 3.14159265358979323846 / W / std::max(0.2, (E.y - X.y) / de);
  }
  size_t lit = 0, dark = 0, bad_lit = 0, bad_dark = 0;
  double worst = 0;
  const double want = kRho * 2 * L.y;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t p = size_t(y) * size_t(W) + size_t(x);
      if (umbra[p] < 0 || band[p]) continue;
      bool near_outline = false;
      for (int dy = -2; dy <= 2 && !near_outline; ++dy)
        for (int dx = -2; dx <= 2 && !near_outline; ++dx) {
          const int yy = y + dy, xx = ((x + dx) % W + W) % W;
          if (yy < 0 || yy >= H) continue;
          const int8_t u = umbra[size_t(yy) * size_t(W) + size_t(xx)];
          near_outline = u >= 0 && u != umbra[p];
        }
      if (near_outline) continue;
      const double v = relit.data[p * 3];
      if (umbra[p]) {
        ++dark;
        bad_dark += v != 0.0;
      } else {
        ++lit;
        worst = std::max(worst, std::fabs(v / want - 1));
        bad_lit += std::fabs(v / want - 1) > 1e-5;
      }
    }
  std::printf("open disc, directional: %zu lit floor pixels (worst rel. error %.2e), %zu umbra\n",
              lit, worst, dark);
  ASSERT_GT(lit, 5000u);
  ASSERT_GT(dark, 1000u);
  EXPECT_EQ(bad_dark, 0u) << "umbra pixels lit";
  EXPECT_EQ(bad_lit, 0u) << "lit floor pixels off ρ·I·(N·L) (worst " << worst << ")";
}

// cube_face.hpp: cube_texel_x8 is cube_texel bit for bit (rows R or R + 8 texels apart): random
// directions of every length, the axes and the cube's edges and corners (face ties), both signs
// of zero, a zero vector.
TEST(PointLight, EightWideCubeTexelIsTheScalarOne) {
  std::vector<glm::vec3> d;
  uint64_t st = 0x9E3779B97F4A7C15ull;
  auto uni = [&] {
    st = st * 6364136223846793005ull + 1442695040888963407ull;
    return float(double(st >> 11) / 9007199254740992.0) * 2.0f - 1.0f;
  };
  for (int i = 0; i < 20000; ++i) {
    const float s = std::ldexp(1.0f, int(uni() * 20.0f));
    d.push_back(s * glm::vec3(uni(), uni(), uni()));
  }
  for (float a : {-1.0f, -0.0f, 0.0f, 1.0f})
    for (float b : {-1.0f, -0.0f, 0.0f, 1.0f})
      for (float c : {-1.0f, -0.0f, 0.0f, 1.0f}) d.push_back({a, b, c});
  d.push_back({1e-30f, 1.0f, 1e-30f});
  while (d.size() % 8) d.push_back(d[d.size() % 7]);
  for (int R : {8, 512, 1000}) {
    for (int pitch : {R, R + 8}) {
      for (size_t i = 0; i < d.size(); i += 8) {
        __m256 lanes[3];
        load_vec3x8(&d[i], lanes);
        alignas(32) int32_t got[8];
        _mm256_store_si256(reinterpret_cast<__m256i*>(got), cube_texel_x8(lanes, R, pitch));
        for (size_t k = 0; k < 8; ++k)
          ASSERT_EQ(size_t(got[k]), cube_texel(d[i + k], R, pitch))
              << "R " << R << " pitch " << pitch << " d (" << d[i + k].x << ", " << d[i + k].y
              << ", " << d[i + k].z << ")";
      }
    }
    // The row pitch: texel (i, j) of face f at (f·R + j)·pitch + i.
    EXPECT_EQ(cube_texel(glm::vec3(-1, 1e-3f, 1e-3f), R, R + 8),
              (size_t(1) * size_t(R) + size_t(R / 2)) * size_t(R + 8) + size_t(R / 2));
  }
}

// ShadowOptions::simd: the 8-wide pixel and cache-sample passes of a plain point light give the
// scalar passes' bytes, on a room with two bounces and hidden samples (gl_nearfield_room.hpp),
// for lights over the slab, by a wall and in a corner; a spot light (always scalar) alike.
TEST(PointLight, EightWidePassesGiveTheScalarBytes) {
  const PointLightMaps maps = read_pointlight(gltest::nearfield_room() + "/bake/pointlight.bin");
  ASSERT_TRUE(maps.indirect.has_value());
  ShadowOptions scalar;
  scalar.simd = false;
  const PointLightRelighter a(maps), b(maps, scalar);
  std::vector<Light> ls(7);
  for (Light& l : ls) l.type = LightType::Point, l.intensity = 5;
  ls[0].position = {0.1, 1.6, -0.1};
  ls[1].position = {1.9, 1.0, 0.0};
  ls[2].position = {-1.8, 2.8, -1.8};
  // Behind the ball and beside it: shadows of its hidden samples (the eye sees its front only).
  ls[4].position = {1.8, 0.3, -1.8};
  ls[5].position = {1.5, 1.0, -1.9};
  ls[6].position = {1.9, 0.5, -0.6};
  ls[3].position = {0.8, 2.5, 0.5};
  ls[3].spot = true;
  ls[3].cone.axis = glm::normalize(glm::dvec3(1.2, 0.5, -1.2) - ls[3].position);
  ls[3].cone.outer = 0.6;
  for (size_t i = 0; i < ls.size(); ++i) {
    RelightAccum x(maps.width, maps.height), y(maps.width, maps.height);
    a.add(ls[i], x);
    b.add(ls[i], y);
    double sum = 0;
    for (float v : x.v) sum += v;
    EXPECT_GT(sum, 0.0) << "light " << i << " lights nothing";
    EXPECT_EQ(0, std::memcmp(x.v.data(), y.v.data(), x.v.size() * sizeof(float))) << "light " << i;
  }
}
