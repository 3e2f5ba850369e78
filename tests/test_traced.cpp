// The traced basis (direct_vis.hpp: the vis basis's surface, its direct light's visibility traced
// against the occluder proxy at relight time; relight/proxy_shadows.hpp): a pole's shadow on a
// plane has the closed-form length h / tan(elevation) for 50 suns; through the tools, any light
// (off-grid suns, point, spot) relights as the bake's own direct light where the proxy is the
// scene, far past the vis basis between grid directions; the same bytes at any thread count;
// bad input (a proxy from another bake, truncated, missing; options that do not apply).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "bake_testscenes.hpp"
#include "panorelight/bake/bake.hpp"
#include "panorelight/bake/gi.hpp"
#include "panorelight/bake/occluders.hpp"
#include "panorelight/bake/pointlight_file.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/fit/direct_vis.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/env_peaks.hpp"
#include "panorelight/math/envmap.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/relight/compare_info.hpp"
#include "panorelight/relight/model.hpp"
#include "panorelight/relight/pointlight.hpp"
#include "panorelight/relight/proxy_shadows.hpp"
#include "testutil.hpp"

using namespace pano;
using pano::test::tool_ok;
namespace fs = std::filesystem;

namespace {

// Axis-aligned box [lo, hi] as six outward quads.
void add_box(Scene& s, glm::vec3 lo, glm::vec3 hi, uint32_t mat) {
  const glm::vec3 d = hi - lo;
  const glm::vec3 ex(d.x, 0, 0), ey(0, d.y, 0), ez(0, 0, d.z);
  test::add_quad(s, lo, ey, ex, mat);       // −z
  test::add_quad(s, lo + ez, ex, ey, mat);  // +z
  test::add_quad(s, lo, ez, ey, mat);       // −x
  test::add_quad(s, lo + ex, ey, ez, mat);  // +x
  test::add_quad(s, lo, ex, ez, mat);       // −y
  test::add_quad(s, lo + ey, ez, ex, mat);  // +y
}

// Does the ray x + t·l (t > 0) hit the box [lo, hi]? (slabs)
bool ray_hits_box(const glm::dvec3& x, const glm::dvec3& l, const glm::dvec3& lo,
                  const glm::dvec3& hi) {
  double t0 = 0, t1 = 1e30;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(l[a]) < 1e-15) {
      if (x[a] < lo[a] || x[a] > hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - x[a]) / l[a], tb = (hi[a] - x[a]) / l[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

// A vertical pole of height h (a 6 cm square box) on a white Lambertian plane, 50 suns at
// elevations 10°..70° and azimuths all round (none on a grid: the traced basis has none): the
// relit plane is shadowed exactly where the closed form shadows it — a ground point X is dark
// when X + t·L hits the pole — at every pixel except those on the closed form's own shadow edge
// (a pixel whose 8 neighbours are not all on its side, where the bake's 1e-4·t ray offset may
// flip it), and the shadow's tip (its farthest point from the pole along −L_h) lies at
// h / tan(e) + the pole's half-width across, within one pixel's ground spacing there.
TEST(Traced, PoleShadowLengthIsHeightOverTanElevation) {
  Scene s;
  const uint32_t white = test::add_material(s, test::lambert(glm::vec3(0.8f), true));
  test::add_quad(s, {-20, 0, -20}, {0, 0, 40}, {40, 0, 0}, white);  // up: (0,0,40)×(40,0,0) = +y·
  const double h = 1.0, w = 0.03;
  const glm::dvec3 base(0.0, 0.0, -2.5);
  const glm::dvec3 lo = base + glm::dvec3(-w, 0, -w), hi = base + glm::dvec3(w, h, w);
  add_box(s, glm::vec3(lo), glm::vec3(hi), white);
  PanoramaSpec pano;
  pano.mapping = Mapping::Equirect;
  pano.width = 1024, pano.height = 512;
  const glm::dvec3 eye(0.0, 2.0, 1.0);
  const Baker baker(s, pano, eye);
  const OccluderProxy proxy = build_occluders(s, 0.0, "pole");
  auto m = make_model(direct_surface(baker, "pole"), nullptr, &proxy);
  ASSERT_EQ(m->basis(), Basis::Traced);
  const PrimaryData& d = baker.primary();
  const int W = pano.width, H = pano.height;
  size_t checked = 0, edge_flips = 0, shadow_px = 0;
  double worst_tip = 0;  // |measured − closed form| / pixel spacing
  for (int i = 0; i < 50; ++i) {
    const double elev = (10.0 + 60.0 * i / 49.0) * std::numbers::pi / 180.0;
    const double az = 2.0 * std::numbers::pi * (i * 0.381966 + 0.05);  // golden-ratio steps
    const glm::dvec3 L(std::cos(elev) * std::sin(az), std::sin(elev),
                       std::cos(elev) * std::cos(az));
    Light light;
    light.direction = L;
    RelightAccum acc(W, H);
    m->add_directional(light, acc);
    const Image img = acc.to_image({}, false);
    const double lit_value = 0.8 * L.y;
    // Ground pixels: hit, on the plane (y ≈ 0, not the pole).
    auto ground = [&](int x, int y) {
      const size_t p = size_t(y) * size_t(W) + size_t(x);
      return d.hit[p] && std::abs(d.py[p]) < 1e-4f && d.gy[p] > 0.99f;
    };
    auto point = [&](int x, int y) {
      const size_t p = size_t(y) * size_t(W) + size_t(x);
      return glm::dvec3(d.px[p], d.py[p], d.pz[p]);
    };
    auto analytic = [&](int x, int y) { return ray_hits_box(point(x, y), L, lo, hi); };
    const glm::dvec3 u = -glm::normalize(glm::dvec3(L.x, 0, L.z));  // along the shadow
    const double tip = h / std::tan(elev) + w * (std::abs(u.x) + std::abs(u.z));
    double far = -1, spacing = 0;
    for (int y = 1; y + 1 < H; ++y)
      for (int x = 1; x + 1 < W; ++x) {
        if (!ground(x, y)) continue;
        const float v = img.px(x, y)[1];
        const bool dark = v < 0.5 * lit_value;
        ASSERT_TRUE(std::abs(v - lit_value) < 1e-4 * lit_value || v == 0.0f)
            << "pixel " << x << "," << y << " value " << v << " (lit " << lit_value << ")";
        const bool want = analytic(x, y);
        ++checked;
        if (dark != want) {
          bool edge = false;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
              if (ground(x + dx, y + dy) && analytic(x + dx, y + dy) != want) edge = true;
          ASSERT_TRUE(edge) << "sun " << i << ": pixel " << x << "," << y << " relit "
                            << (dark ? "dark" : "lit") << ", the closed form says otherwise";
          ++edge_flips;
        }
        if (!dark) continue;
        ++shadow_px;
        const double along = glm::dot(point(x, y) - base, u);
        if (along > far) {
          far = along;
          spacing = 0;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
              if ((dx || dy) && ground(x + dx, y + dy))
                spacing = std::max(spacing, glm::length(point(x + dx, y + dy) - point(x, y)));
        }
      }
    ASSERT_GT(far, 0) << "sun " << i << ": no shadow on the ground";
    const double err = std::abs(far - tip) / spacing;
    worst_tip = std::max(worst_tip, err);
    EXPECT_LE(err, 1.0) << fmt::format(
        "sun {} (elevation {:.1f}°): tip at {:.4f} m, h/tan(e) "
        "+ half-width {:.4f} m, pixel spacing {:.4f} m",
        i, elev * 180 / std::numbers::pi, far, tip, spacing);
  }
  std::printf(
      "pole: 50 suns, %zu ground pixels checked, %zu shadowed, %zu flips on the closed "
      "form's edge; worst tip error %.3f pixel\n",
      checked, shadow_px, edge_flips, worst_tip);
  EXPECT_GT(shadow_px, size_t(5000));
  EXPECT_LT(double(edge_flips), 1e-3 * double(checked));
}

namespace {

// Off-grid suns (between latlong:8x16's rings and azimuths), a point light, a spot and a rect
// light over the sphere-plane scene.
const char* kLights = R"({"lights": [
  {"type": "directional", "direction": [0.3, 0.9, 0.2]},
  {"type": "directional", "direction": [-0.5, 0.7, 0.4]},
  {"type": "directional", "direction": [0.75, 0.45, 0.3]},
  {"type": "directional", "direction": [-0.1, 0.35, -0.9]},
  {"type": "point", "position": [1.5, 3.5, 1.0], "intensity": 12},
  {"type": "spot", "position": [-1.0, 4.0, 0.5], "intensity": 20, "spot_direction": [0.2, -1, -0.1],
   "inner_cone_angle": 0.3, "outer_cone_angle": 0.6},
  {"type": "rect", "position": [0.5, 3.8, -1.0], "u": [0.8, 0, 0], "v": [0, 0, 0.6],
   "intensity": 6}]})";

// A glossy sphere over a rough plane, baked at 128x64 on latlong:8x16 without bounces (direct
// light only), the proxy unsimplified (--proxy-error 0: the scene's triangles, welded), and its
// traced and vis fits and packs.
const std::string& sphere_plane() {
  static const std::string d = [] {
    const std::string dir = test::temp_dir("traced-sphere-plane");
    {
      std::ofstream f(dir + "/lights.json");
      f << kLights;
    }
    EXPECT_TRUE(tool_ok("pano-scenegen", {"sphere-plane", "-o", dir + "/scene.gltf", "--plane-size",
                                          "8", "--center", "0,1.2,0", "--roughness", "0.3",
                                          "--metallic", "0.4", "--albedo", "0.9,0.6,0.3"}));
    EXPECT_TRUE(tool_ok(
        "pano-bake", {dir + "/scene.gltf", "-o", dir + "/bake", "--mapping", "equirect", "--size",
                      "128x64", "--grid", "latlong:8x16", "--eye", "0,3.2,2.5", "--lights",
                      dir + "/lights.json", "--no-ref", "--proxy-error", "0", "-q"}));
    for (const char* b : {"traced", "vis"}) {
      const std::string fit = dir + "/fit-" + b;
      EXPECT_TRUE(tool_ok("pano-fit", {dir + "/bake", "-o", fit, "--basis", b, "-q"}));
      for (const char* f : {"u8", "half"})
        EXPECT_TRUE(
            tool_ok("pano-pack", {fit, "-o", dir + "/pack-" + f + "-" + b, "--format", f, "-q"}));
    }
    return dir;
  }();
  return d;
}

// pano-relight MODEL --compare BAKE/heldout into OUT; the per-light comparisons.
CompareInfo relight_compare(const std::string& model, const std::string& out,
                            const std::vector<std::string>& extra = {}) {
  std::vector<std::string> a = {model, "-o", out, "--compare", sphere_plane() + "/bake/heldout",
                                "-q"};
  a.insert(a.end(), extra.begin(), extra.end());
  EXPECT_TRUE(tool_ok("pano-relight", a));
  return read_compare_info(out);
}

}  // namespace

// Where the proxy is the scene, a traced model relights any light as the bake renders its
// direct light: the same origins (ray_origin.hpp), facing tests, BRDF and shadow rays. Every
// held-out light — four suns off latlong:8x16, a point, a spot and a rect light — within float
// rounding for the fit (relative RMS ≤ 1e-5 per light) and the half pack, and within the u8
// pack's quantisation of the surface (normals oct16, base colour sRGB 8-bit: ≤ 1e-2). The vis
// model of the same bake interpolates the grid's visibility between directions: its shadow
// edges are cross-fades, ten times (measured: far more) the error.
TEST(Traced, AnyLightIsTheBakesDirectLightWhereTheProxyIsTheScene) {
  const std::string d = sphere_plane();
  const json fj = read_json_file(d + "/fit-traced/fit.json");
  EXPECT_EQ(fj["basis"], "traced");
  EXPECT_TRUE(fj["indirect"].is_null());  // no bounces: no indirect model
  EXPECT_FALSE(fj.contains("grid"));
  const json pj = read_json_file(d + "/pack-u8-traced/pack.json");
  bool listed = false;
  for (const json& f : pj["files"]) listed |= f["name"] == "occluders.bin";
  EXPECT_TRUE(listed) << "the pack's files (and bytes) include occluders.bin";
  struct Case {
    const char* model;
    double max_rel;
  };
  double vis_worst = 0, traced_worst = 0;
  for (const Case& c : {Case{"fit-traced", 1e-5}, Case{"pack-half-traced", 2e-3},
                        Case{"pack-u8-traced", 1e-2}, Case{"fit-vis", 1e9}}) {
    // Point lights by the model itself (no near-field model: the bake has no bounces to add).
    const CompareInfo ci =
        relight_compare(d + "/" + c.model, d + "/relight-" + c.model, {"--point-model", "seed"});
    ASSERT_EQ(ci.lights.size(), 7u);
    for (const CompareEntry& e : ci.lights) {
      std::printf("%s light %zu: rel. RMS %.3g, max |error| %.3g\n", c.model, e.index,
                  e.stats.rel_rmse, e.stats.max_abs_error);
      EXPECT_LE(e.stats.rel_rmse, c.max_rel) << c.model << " light " << e.index;
      const std::string m = c.model;
      if (m == "fit-vis")
        vis_worst = std::max(vis_worst, e.stats.rel_rmse);
      else if (m == "fit-traced")
        traced_worst = std::max(traced_worst, e.stats.rel_rmse);
    }
  }
  EXPECT_GT(vis_worst, 10 * std::max(traced_worst, 1e-4));
}

// The same bytes at any thread count: each pixel's shadow ray and sum depend on that pixel only.
TEST(Traced, SameBytesAtAnyThreadCount) {
  const std::string d = sphere_plane();
  for (const char* t : {"1", "2"})
    ASSERT_TRUE(tool_ok("pano-relight",
                        {d + "/pack-u8-traced", "-o", d + "/threads-" + t, "--lights",
                         d + "/lights.json", "--threads", t, "--point-model", "seed", "-q"}));
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(d + "/threads-1")) {
    if (e.path().extension() != ".exr") continue;
    ++files;
    EXPECT_EQ(hash_file(e.path().string()),
              hash_file(d + "/threads-2/" + e.path().filename().string()))
        << e.path();
  }
  EXPECT_EQ(files, 7u);
}

// Bad input: refused with exit 2 (1 for options) naming the file, nothing written.
TEST(Traced, BadProxiesAndOptionsAreRefused) {
  const std::string d = sphere_plane(), w = test::temp_dir("traced-bad");
  auto expect = [&](const std::vector<std::string>& args, const std::string& tool, int code,
                    const std::string& what) {
    const test::RunResult r = test::run_tool(tool, args);
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  };
  // --vis-grid is the vis basis's.
  expect({d + "/bake", "-o", w + "/fit", "--basis", "traced", "--vis-grid", "latlong:8x16", "-q"},
         "pano-fit", 1, "--vis-grid");
  EXPECT_FALSE(fs::exists(w + "/fit/fit.json"));
  // A bake without its proxy.
  fs::create_directories(w + "/bake");
  for (const auto& e : fs::directory_iterator(d + "/bake"))
    if (e.path().filename() != "occluders.bin")
      fs::copy(e.path(), w + "/bake/" + e.path().filename().string(), fs::copy_options::recursive);
  expect({w + "/bake", "-o", w + "/fit", "--basis", "traced", "-q"}, "pano-fit", 3,
         w + "/bake/occluders.bin");
  EXPECT_FALSE(fs::exists(w + "/fit/fit.json"));
  // A fit whose proxy is another bake's (same scene, another --proxy-error: another bake hash),
  // or truncated.
  ASSERT_TRUE(tool_ok("pano-bake", {d + "/scene.gltf", "-o", w + "/other", "--mapping", "equirect",
                                    "--size", "128x64", "--grid", "latlong:8x16", "--eye",
                                    "0,3.2,2.5", "--no-ref", "--proxy-error", "0.01", "-q"}));
  fs::copy(d + "/fit-traced", w + "/fit-other", fs::copy_options::recursive);
  fs::copy_file(w + "/other/occluders.bin", w + "/fit-other/occluders.bin",
                fs::copy_options::overwrite_existing);
  expect({w + "/fit-other", "-o", w + "/relight", "--lights", d + "/lights.json", "-q"},
         "pano-relight", 2, w + "/fit-other/occluders.bin");
  expect({w + "/fit-other", "-o", w + "/pack", "--format", "u8", "-q"}, "pano-pack", 2,
         w + "/fit-other/occluders.bin");
  fs::copy(d + "/fit-traced", w + "/fit-cut", fs::copy_options::recursive);
  fs::resize_file(w + "/fit-cut/occluders.bin", fs::file_size(w + "/fit-cut/occluders.bin") / 2);
  expect({w + "/fit-cut", "-o", w + "/relight", "--lights", d + "/lights.json", "-q"},
         "pano-relight", 2, w + "/fit-cut/occluders.bin");
  // A pack whose proxy is not the one it lists (its hash).
  fs::copy(d + "/pack-u8-traced", w + "/pack-swapped", fs::copy_options::recursive);
  fs::copy_file(w + "/other/occluders.bin", w + "/pack-swapped/occluders.bin",
                fs::copy_options::overwrite_existing);
  expect({w + "/pack-swapped", "-o", w + "/relight", "--lights", d + "/lights.json", "-q"},
         "pano-relight", 2, w + "/pack-swapped/occluders.bin");
  EXPECT_FALSE(fs::exists(w + "/relight/relight.json"));
}

// An environment's compact bright source (math/env_peaks.hpp) becomes a directional light whose
// shadow the traced relighter traces: a uniform sky of radiance 0.02 plus one texel 1e5 brighter
// (256x128 equirect) splits into exactly that texel as a light toward its centre with
// colour · intensity = E ΔΩ / π, the rest keeping every other texel; the energy is conserved.
TEST(Traced, EnvironmentPeaksAreDirectionalLights) {
  EnvImage env;
  env.layout = EnvLayout::Equirect;
  env.image = Image(256, 128, {"R", "G", "B"});
  for (float& v : env.image.data) v = 0.02f;
  const int sx = 77, sy = 30;
  float* s = env.image.px(sx, sy);
  s[0] = 2000.0f, s[1] = 1800.0f, s[2] = 1500.0f;
  const EnvPeaks p = split_env_peaks(env);
  ASSERT_EQ(p.lights.size(), 1u);
  EXPECT_EQ(p.texels, 1u);
  const EnvPixel ep = env_pixel(env.layout, sx, sy, 256, 128);
  const Light& l = p.lights[0];
  EXPECT_LT(glm::length(l.direction - ep.dir), 1e-9);
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(l.intensity * l.color[c] * std::numbers::pi, s[c] * ep.solid_angle,
                1e-6 * s[c] * ep.solid_angle);
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 256; ++x)
      EXPECT_EQ(p.rest.image.px(x, y)[0], x == sx && y == sy ? 0.0f : 0.02f);
  // Below the ratio nothing is split.
  s[0] = s[1] = s[2] = 0.02f * float(kEnvPeakRatio) * 0.5f;
  EXPECT_TRUE(split_env_peaks(env).lights.empty());
}

// A plate hanging over a floor, seen by the eye from one side only, a point light on its other
// side (the issue's "occluder whose far side the eye does not see"): the traced model's umbra on
// the floor (the pixels whose segment to the light crosses the plate, with their 8 neighbours)
// is relit at most 0.05 of the lit floor around it (closed form: 0 direct light; no bounces
// here), measured: exactly 0 (the issue found 0.65 for the near-field model, whose shadow cube
// holds only the surfaces the eye sees, on a scene of this kind).
TEST(Traced, OneSidedOccluderCastsItsWholeUmbraUnderAPointLight) {
  Scene s;
  const uint32_t white = test::add_material(s, test::lambert(glm::vec3(0.8f), true));
  test::add_quad(s, {-10, 0, -10}, {0, 0, 20}, {20, 0, 0}, white);
  // The plate: x in [-0.6, 0.6], y in [0.4, 1.4] at z = 0, its front (+z) toward the eye.
  test::add_quad(s, {-0.6f, 0.4f, 0.0f}, {1.2f, 0, 0}, {0, 1.0f, 0}, white);
  PanoramaSpec pano;
  pano.mapping = Mapping::Equirect;
  pano.width = 512, pano.height = 256;
  const Baker baker(s, pano, glm::dvec3(0.0, 1.6, 3.0));
  const OccluderProxy proxy = build_occluders(s, 0.001, "plate");
  auto m = make_model(direct_surface(baker, "plate"), nullptr, &proxy);
  const PrimaryData& d = baker.primary();
  Image pts(pano.width, pano.height, {"P.X", "P.Y", "P.Z", "A"});
  for (size_t p = 0; p < d.count; ++p) {
    float* q = &pts.data[p * 4];
    q[0] = d.px[p], q[1] = d.py[p], q[2] = d.pz[p], q[3] = d.hit[p] ? 1.0f : 0.0f;
  }
  Light light;
  light.type = LightType::Point;
  light.position = {0.0, 1.2, -1.0};
  light.intensity = 4;
  RelightAccum acc(pano.width, pano.height);
  m->add_point(block_points(pts, "points"), light, acc);
  const Image img = acc.to_image({}, false);
  const glm::dvec3 S = light.position;
  auto floor_px = [&](int x, int y) {
    const size_t p = size_t(y) * size_t(pano.width) + size_t(x);
    return d.hit[p] && std::abs(d.py[p]) < 1e-4f;
  };
  auto umbra = [&](int x, int y) {  // the segment X → S crosses the plate's rectangle
    const size_t p = size_t(y) * size_t(pano.width) + size_t(x);
    const glm::dvec3 X(d.px[p], d.py[p], d.pz[p]);
    const double t = (0.0 - X.z) / (S.z - X.z);
    if (!(t > 0 && t < 1)) return false;
    const glm::dvec3 c = X + t * (S - X);
    return c.x > -0.6 && c.x < 0.6 && c.y > 0.4 && c.y < 1.4;
  };
  double in = 0, out = 0;
  size_t n_in = 0, n_out = 0;
  for (int y = 1; y + 1 < pano.height; ++y)
    for (int x = 1; x + 1 < pano.width; ++x) {
      if (!floor_px(x, y)) continue;
      const size_t p = size_t(y) * size_t(pano.width) + size_t(x);
      if (!(d.pz[p] > 0.0f) || d.pz[p] > 3.0f || std::abs(d.px[p]) > 2.0f) continue;
      bool all = true, none_ = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const bool u = floor_px(x + dx, y + dy) && umbra(x + dx, y + dy);
          all &= u, none_ &= !u;
        }
      const double v = img.px(x, y)[1];
      if (all) in += v, ++n_in;
      if (none_) out += v, ++n_out;
    }
  ASSERT_GT(n_in, 200u);
  ASSERT_GT(n_out, 200u);
  const double ratio = (in / double(n_in)) / (out / double(n_out));
  std::printf("one-sided plate: umbra %zu pixels, lit floor %zu pixels; umbra / lit = %.3g\n", n_in,
              n_out, ratio);
  EXPECT_LE(ratio, 0.05);
}

// The bounces of a traced model's point light: the near-field model's GI operators with the
// cache samples' visibility traced against the proxy (pointlight.hpp add_indirect) are the
// bake's own indirect light where the proxy is the scene (the same rays; float light vectors
// against the bake's double ones: relative RMS ≤ 1e-5 over the hit pixels, measured 4.2e-8),
// while the shadow cube rasterised from what the eye sees (add with direct = false) misses the
// plate's unseen side and the wall behind it: measured 0.0135.
TEST(Traced, PointLightBouncesSeeTheOccludersTheEyeDoesNot) {
  Scene s;
  const uint32_t white = test::add_material(s, test::lambert(glm::vec3(0.8f), true));
  test::add_quad(s, {-10, 0, -10}, {0, 0, 20}, {20, 0, 0}, white);
  test::add_quad(s, {-0.6f, 0.4f, 0.0f}, {1.2f, 0, 0}, {0, 1.0f, 0}, white);  // the plate
  test::add_quad(s, {-3, 0, -2.5f}, {0, 3, 0}, {6, 0, 0}, white);  // a wall behind it, facing +z
  test::finish(s);
  PanoramaSpec pano;
  pano.mapping = Mapping::Equirect;
  pano.width = 256, pano.height = 128;
  Baker baker(s, pano, glm::dvec3(0.0, 1.6, 3.0));
  GiOptions gi;
  gi.bounces = 1;
  gi.cache_points = 8192;
  gi.gather_rays = 64;
  baker.enable_indirect(s, gi);
  const OccluderProxy proxy = build_occluders(s, 0.0, "bounce");
  const ProxyShadows shadows(proxy);
  const PointLightRelighter nf(
      make_pointlight_maps(baker.primary(), baker.indirect(), baker.tracer(), "bounce"));
  Light light;
  light.type = LightType::Point;
  light.position = {0.0, 1.0, -1.0};
  light.intensity = 4;
  baker.set_part(RenderPart::Indirect);
  std::vector<float> truth(baker.primary().count * 3);
  baker.render(light, truth.data());
  auto rel_rms = [&](const RelightAccum& acc) {
    const Image img = acc.to_image({}, false);
    double e = 0, t = 0;
    for (size_t p = 0; p < baker.primary().count; ++p) {
      if (!baker.primary().hit[p]) continue;
      for (int c = 0; c < 3; ++c) {
        const double d = double(img.data[p * 3 + c]) - truth[p * 3 + c];
        e += d * d, t += double(truth[p * 3 + c]) * truth[p * 3 + c];
      }
    }
    return std::sqrt(e / t);
  };
  RelightAccum traced(pano.width, pano.height), cube(pano.width, pano.height);
  nf.add_indirect(light, shadows, traced);
  nf.add(light, cube, nullptr, false);
  const double et = rel_rms(traced), ec = rel_rms(cube);
  std::printf("bounces: traced against the proxy rel. RMS %.3g, the eye's shadow cube %.3g\n", et,
              ec);
  EXPECT_LE(et, 1e-5);
  EXPECT_GT(ec, 1e-3);
}
