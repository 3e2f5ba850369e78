// The bake against closed forms: Lambertian sphere, sphere shadow on a plane, point-light
// falloff and shadow, held-out lights, emissive, determinism (bake.hpp), on scenes built in
// code.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "bake_testscenes.hpp"
#include "panorelight/bake/bake.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/lightgrid.hpp"
#include "testutil.hpp"

using namespace pano;
using namespace pano::test;
namespace fs = std::filesystem;

namespace {

const double kPi = 3.14159265358979323846;
constexpr int kLat = 96, kLon = 192;  // sphere tessellation
const double kDelta = kPi / kLat;     // angular step of the tessellation

BakeResult run_bake(const Scene& s, const std::string& out, BakeOptions o) {
  Progress p;
  return bake_scene(s, "test.gltf", out, o, "pano-bake", p, nullptr);
}

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

Scene sphere_scene(glm::vec3 c, float r, Material m) {
  Scene s;
  uint32_t mi = add_material(s, m);
  add_sphere(s, c, r, kLat, kLon, mi);
  finish(s);
  return s;
}

}  // namespace

TEST(BakeAnalytic, LambertianSphereUnderDirectionalLights) {
  const glm::vec3 C(0, 0, -1.5f);
  Material m = lambert({0.8f, 0.6f, 0.4f});
  m.emissive_factor = {0.5f, 0.25f, 0.0f};
  m.emissive_strength = 2.0f;
  Scene s = sphere_scene(C, 1.0f, m);
  std::string out = temp_dir("bake-lambert");
  BakeOptions o;
  o.pano.mapping = Mapping::Equirect;
  o.pano.width = 128;
  o.pano.height = 64;
  o.grid = "latlong:4x8";
  o.eye = glm::dvec3(0, 0, 0);
  run_bake(s, out, o);
  Image pts = read_image(out + "/points.exr");
  // EXR keeps channels sorted by name: look them up.
  const int cx = pts.channel_index("P.X"), cy = pts.channel_index("P.Y"),
            cz = pts.channel_index("P.Z"), ca = pts.channel_index("A");
  ASSERT_TRUE(cx >= 0 && cy >= 0 && cz >= 0 && ca >= 0);
  Image emi = read_image(out + "/emissive.exr");
  Image alb = read_image(out + "/albedo.exr");
  LightGrid g = make_grid(o.grid);
  size_t compared = 0, lit = 0;
  double max_err = 0;
  for (size_t j = 0; j < g.size(); ++j) {
    Image ref = read_image(out + "/" + ref_name(j));
    ASSERT_EQ(ref.width, 128);
    ASSERT_EQ(ref.meta["light"]["grid_index"], j);
    glm::dvec3 L = g.dirs[j];
    for (size_t i = 0; i < ref.npixels(); ++i) {
      const float* p = &pts.data[i * 4];
      const float* v = &ref.data[i * 3];
      if (p[ca] == 0.0f) {  // miss: 0 everywhere
        EXPECT_EQ(v[0] + v[1] + v[2], 0.0f);
        continue;
      }
      glm::dvec3 N = glm::normalize(glm::dvec3(p[cx], p[cy], p[cz]) - glm::dvec3(C));
      double nl = glm::dot(N, L);
      // Near the terminator the facets' geometric normals decide: skip |N·L| < Δ.
      if (std::abs(nl) < kDelta) continue;
      double e = std::max(0.0, nl);
      const double albedo[3] = {0.8, 0.6, 0.4};
      for (int c = 0; c < 3; ++c) {
        double want = albedo[c] * e;
        // Half rounding (2^-11 relative) + normal interpolation on the tessellated sphere
        // (|ΔN| ≤ Δ²/2 = 5.4e-4 for Δ = π/96).
        EXPECT_NEAR(v[c], want, want * std::ldexp(1.0, -11) + kDelta * kDelta / 2)
            << "light " << j << " pixel " << i;
        max_err = std::max(max_err, std::abs(v[c] - want));
      }
      ++compared;
      if (nl > 0) ++lit;
    }
  }
  EXPECT_GT(compared, 2000u);
  EXPECT_GT(lit, 500u);
  // Emissive is written on its own (factor × strength), albedo is the base colour.
  size_t hits = 0;
  for (size_t i = 0; i < pts.npixels(); ++i) {
    if (pts.data[i * 4 + ca] == 0.0f) {
      EXPECT_EQ(emi.data[i * 3], 0.0f);
      continue;
    }
    ++hits;
    EXPECT_FLOAT_EQ(emi.data[i * 3], 1.0f);
    EXPECT_FLOAT_EQ(emi.data[i * 3 + 1], 0.5f);
    EXPECT_FLOAT_EQ(alb.data[i * 3 + 2], 0.4f);
  }
  EXPECT_GT(hits, 500u);
  std::printf("Lambert sphere: %zu pixel-lights compared, max |error| %.3g\n", compared, max_err);
}

TEST(BakeAnalytic, SphereShadowOnPlaneMatchesClosedForm) {
  Scene s;
  uint32_t white = add_material(s, lambert());
  add_quad(s, {-20, 0, -20}, {0, 0, 40}, {40, 0, 0}, white);  // y = 0, facing +y
  const glm::dvec3 C(0, 1, 0);
  const double r = 0.5;
  add_sphere(s, glm::vec3(C), float(r), kLat, kLon, white);
  finish(s);
  PanoramaSpec spec;
  spec.mapping = Mapping::Equirect;
  spec.width = 256;
  spec.height = 128;
  Baker b(s, spec, {0.3, 2.0, 2.5});
  const PrimaryData& d = b.primary();
  Light l;
  l.direction = glm::normalize(glm::dvec3(0.4, 1.0, 0.3));
  std::vector<float> rgb(d.count * 3);
  b.render(l, rgb.data());
  // On the polygonal sphere (inscribed) the shadow boundary moves inward by at most
  // r(1 − cos Δ) ≈ rΔ²/2; pixels within that band (plus 1e-4 r) may disagree.
  const double band = r * (kDelta * kDelta / 2 + 1e-4);
  size_t plane = 0, shadow = 0, mismatch_band = 0, mismatch = 0;
  for (size_t i = 0; i < d.count; ++i) {
    if (!d.hit[i] || std::abs(d.py[i]) > 1e-5f) continue;  // plane pixels only
    ++plane;
    glm::dvec3 P(d.px[i], d.py[i], d.pz[i]), w = C - P;
    double along = glm::dot(w, l.direction);
    double dist = glm::length(w - along * l.direction);
    bool want_shadow = along > 0 && dist < r;
    bool got_shadow = rgb[3 * i] == 0.0f;
    if (want_shadow) ++shadow;
    if (want_shadow != got_shadow) {
      if (std::abs(dist - r) <= band)
        ++mismatch_band;
      else
        ++mismatch;
    }
    if (!got_shadow) {  // lit plane: N·L exactly (float), 1e-6
      EXPECT_NEAR(rgb[3 * i], l.direction.y, 1e-6);
    }
  }
  EXPECT_GT(plane, 5000u);
  EXPECT_GT(shadow, 50u);
  EXPECT_EQ(mismatch, 0u);
  std::printf("shadow: %zu plane pixels, %zu in shadow, %zu boundary mismatches\n", plane, shadow,
              mismatch_band);
}

TEST(BakeAnalytic, PointLightFalloffAndShadow) {
  Scene s;
  uint32_t white = add_material(s, lambert());
  add_quad(s, {-20, 0, -20}, {0, 0, 40}, {40, 0, 0}, white);  // floor y = 0, facing +y
  // Occluder at y = 0.5 facing up (shadow rays hit its back face: both faces block).
  const double ox0 = 0.0, ox1 = 0.4, oz0 = -0.4, oz1 = 0.0;
  add_quad(s, {float(ox0), 0.5f, float(oz0)}, {0, 0, float(oz1 - oz0)}, {float(ox1 - ox0), 0, 0},
           white);
  // A ceiling above the light (y = 2, facing down): beyond S, so it must not shadow.
  add_quad(s, {-20, 2, -20}, {40, 0, 0}, {0, 0, 40}, white);
  finish(s);
  PanoramaSpec spec;
  spec.mapping = Mapping::Equirect;
  spec.width = 128;
  spec.height = 64;
  const glm::dvec3 S(0.3, 1.0, -0.2), E(-1.0, 0.3, 1.0);
  Baker b(s, spec, E);
  const PrimaryData& d = b.primary();
  for (Falloff f : {Falloff::InverseSquare, Falloff::Inverse, Falloff::None}) {
    Light l;
    l.type = LightType::Point;
    l.position = S;
    l.intensity = 10;
    l.color = {1.0, 0.5, 0.25};
    l.falloff = f;
    std::vector<float> rgb(d.count * 3);
    b.render(l, rgb.data());
    size_t floor_px = 0, shadow = 0, mismatch = 0;
    for (size_t i = 0; i < d.count; ++i) {
      if (!d.hit[i] || std::abs(d.py[i]) > 1e-5f) continue;
      ++floor_px;
      glm::dvec3 P(d.px[i], 0.0, d.pz[i]);
      glm::dvec3 Ld = S - P;
      double dist = glm::length(Ld);
      double nl = Ld.y / dist;
      double fall = f == Falloff::InverseSquare ? 1 / (dist * dist)
                    : f == Falloff::Inverse     ? 1 / dist
                                                : 1.0;
      // The segment P→S crosses y = 0.5 at Q; shadow iff Q lies on the occluder.
      glm::dvec3 Q = P + (0.5 / S.y) * Ld;
      bool want_shadow = Q.x > ox0 && Q.x < ox1 && Q.z > oz0 && Q.z < oz1;
      bool near_edge = std::min({std::abs(Q.x - ox0), std::abs(Q.x - ox1), std::abs(Q.z - oz0),
                                 std::abs(Q.z - oz1)}) < 1e-4;
      bool got_shadow = rgb[3 * i] == 0.0f;
      if (want_shadow) ++shadow;
      if (want_shadow != got_shadow && !near_edge) ++mismatch;
      if (!want_shadow && !got_shadow) {
        double want = 10 * nl * fall;
        // float P, L and distance: 1e-4 relative.
        EXPECT_NEAR(rgb[3 * i], want, 1e-4 * want) << "falloff " << falloff_name(f);
        EXPECT_NEAR(rgb[3 * i + 2], 0.25 * want, 1e-4 * want);
      }
    }
    EXPECT_GT(floor_px, 1000u);
    EXPECT_GT(shadow, 20u);
    EXPECT_EQ(mismatch, 0u) << falloff_name(f);
  }
}

TEST(BakeAnalytic, HeldOutGridDirectionEqualsRef) {
  Material m = lambert({0.9f, 0.9f, 0.9f});
  m.specular_factor = 1.0f;  // glossy dielectric: the full BRDF
  m.roughness_factor = 0.4f;
  Scene s = sphere_scene({0, 0, -2}, 1.0f, m);
  std::string out = temp_dir("bake-heldout");
  LightGrid g = make_grid("latlong:4x8");
  std::vector<Light> lights(2);
  lights[0].direction = g.dirs[9];
  lights[1].type = LightType::Point;
  lights[1].position = {1, 1, 0};
  {
    std::ofstream f(out + "/lights.json");
    f << lights_to_json(lights).dump(2);
  }
  BakeOptions o;
  o.pano.mapping = Mapping::Equirect;
  o.pano.width = 64;
  o.pano.height = 32;
  o.grid = "latlong:4x8";
  o.eye = glm::dvec3(0, 0, 0);
  o.lights = {out + "/lights.json"};
  BakeResult r = run_bake(s, out + "/bake", o);
  EXPECT_EQ(r.manifest.heldout_count, 2);
  Image ref = read_image(out + "/bake/" + ref_name(9));
  Image held = read_image(out + "/bake/" + heldout_name(0));
  ASSERT_EQ(ref.data.size(), held.data.size());
  double sum = 0;
  for (size_t i = 0; i < ref.data.size(); ++i) {
    // ref is half: equal to the float ground truth up to half rounding (2^-11 relative).
    EXPECT_NEAR(ref.data[i], held.data[i], std::ldexp(std::abs(held.data[i]), -11) + 1e-7);
    sum += held.data[i];
  }
  EXPECT_GT(sum, 10.0);
  json hj = read_json_file(out + "/bake/heldout/heldout.json");
  EXPECT_EQ(hj["lights"].size(), 2u);
  EXPECT_EQ(hj["lights_hash"], hash_file(out + "/lights.json"));
  EXPECT_TRUE(fs::exists(out + "/bake/" + heldout_name(1)));
  // The manifest reads back and validates.
  BakeManifest mm = read_manifest(out + "/bake");
  EXPECT_EQ(mm.bake_hash, r.manifest.bake_hash);
  EXPECT_EQ(mm.grid.size(), 32u);
  EXPECT_EQ(mm.heldout_count, 2);
}

TEST(BakeAnalytic, SameBytesAtOneAndTwoThreads) {
  // Textured, alpha-masked, glossy and metallic surfaces.
  Scene s;
  Texture t;
  t.width = 4;
  t.height = 4;
  t.channels = 4;
  for (int i = 0; i < 16; ++i) {
    float a = (i % 3 == 0) ? 0.1f : 1.0f;
    t.data.insert(t.data.end(), {0.2f + 0.05f * i, 0.5f, 1.0f - 0.05f * i, a});
  }
  s.textures.push_back(t);
  Material mask = lambert(glm::vec3(1.0f), true);
  mask.alpha_mode = AlphaMode::Mask;
  mask.base_color_texture.texture = 0;
  mask.specular_factor = 1;
  mask.roughness_factor = 0.3f;
  Material metal = lambert({0.9f, 0.7f, 0.3f});
  metal.metallic_factor = 1;
  metal.roughness_factor = 0.2f;
  uint32_t a = add_material(s, mask), b = add_material(s, metal), w = add_material(s, lambert());
  add_quad(s, {-20, -1, -20}, {0, 0, 40}, {40, 0, 0}, w);
  add_quad(s, {-1, -1, -2}, {2, 0, 0}, {0, 2, 0}, a);
  add_sphere(s, {1.5f, 0, -3}, 0.8f, 24, 48, b);
  finish(s);
  BakeOptions o;
  o.pano.width = 96;
  o.pano.height = 32;
  o.grid = "fibonacci:24";
  o.eye = glm::dvec3(0, 0.2, 0.5);
  std::string out = temp_dir("bake-threads");
  set_threads(1);
  run_bake(s, out + "/t1", o);
  set_threads(2);
  run_bake(s, out + "/t2", o);
  set_threads(0);
  size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(out + "/t1")) {
    if (!e.is_regular_file()) continue;
    std::string rel = fs::relative(e.path(), out + "/t1").string();
    ASSERT_TRUE(fs::exists(out + "/t2/" + rel)) << rel;
    EXPECT_EQ(slurp(e.path().string()), slurp(out + "/t2/" + rel)) << rel;
    ++files;
  }
  EXPECT_EQ(files, 8u + 24u);  // manifest + 5 maps + pointlight.bin + occluders.bin + 24 refs
}

TEST(BakeAnalytic, AlphaMaskedQuadLetsLightThrough) {
  // A masked quad at y = 1 over a floor, left half (x < 0) alpha 0.2, right half 0.9,
  // cutoff 0.5, light straight down: the floor is lit under the left half, shadowed under
  // the right half; primary rays see through the left half. The eye (below the quad, to the
  // side) sees the floor under both halves and the quad's back face.
  Scene s;
  Texture t;
  t.width = 2;
  t.height = 1;
  t.channels = 4;
  t.nearest = true;
  t.data = {1, 1, 1, 0.2f, 1, 1, 1, 0.9f};
  s.textures.push_back(t);
  Material mm = lambert(glm::vec3(0.5f), true);
  mm.alpha_mode = AlphaMode::Mask;
  mm.base_color_texture.texture = 0;
  uint32_t m = add_material(s, mm), w = add_material(s, lambert());
  add_quad(s, {-10, 0, -10}, {0, 0, 20}, {20, 0, 0}, w);  // floor, facing +y
  add_quad(s, {-1, 1, 1}, {2, 0, 0}, {0, 0, -2}, m);      // u along +x: x < 0 transparent
  finish(s);
  PanoramaSpec spec;
  spec.mapping = Mapping::Equirect;
  spec.width = 256;
  spec.height = 128;
  Baker b(s, spec, {1.6, 0.6, 0.2});
  const PrimaryData& d = b.primary();
  Light l;
  l.direction = {0, 1, 0};
  std::vector<float> rgb(d.count * 3);
  b.render(l, rgb.data());
  size_t lit = 0, dark = 0, quad = 0;
  for (size_t i = 0; i < d.count; ++i) {
    if (!d.hit[i]) continue;
    bool under =
        std::abs(d.pz[i]) < 0.99f && std::abs(d.px[i]) < 0.99f && std::abs(d.px[i]) > 0.01f;
    if (std::abs(d.py[i] - 1.0f) < 1e-5f) {  // seen on the quad: only its opaque half
      EXPECT_GT(d.px[i], 0.0f);
      EXPECT_EQ(rgb[3 * i], 0.0f);  // back face (flipped normal points down): back-lit
      ++quad;
      continue;
    }
    if (std::abs(d.py[i]) > 1e-5f || !under) continue;
    if (d.px[i] < 0) {
      EXPECT_NEAR(rgb[3 * i], 1.0f, 1e-6);  // through the transparent half: N·L = 1
      ++lit;
    } else {
      EXPECT_EQ(rgb[3 * i], 0.0f);  // in the opaque half's shadow
      ++dark;
    }
  }
  EXPECT_GT(lit, 100u);
  EXPECT_GT(quad, 20u);
  EXPECT_GT(dark, 100u);
}
