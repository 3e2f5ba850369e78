// Global illumination in the bake (gi.hpp) against closed forms inside a diffuse sphere, its
// noise (two seeds), thread independence and what the manifest records.
//   - Closed sphere, albedo ρ, radius R, point light I at the centre: every wall pixel is
//     ρI/R² · (1 − ρ^(N+1))/(1 − ρ) after N bounces.
//   - The same sphere with a polar opening (a share f of its area) and a directional light
//     straight through it: the wall outside the sun spot gets the integrating-sphere value
//     Σ_{n=1..N} ρ^(n+1) (1 − f)^(n−1) I·A⊥/A (A⊥ the opening's cross-section, A the sphere's
//     area): the spot reflects ρ·πI·A⊥ of flux spread evenly over the sphere (irradiance
//     ρπI·A⊥/A, value ρ/π of it on the wall), each further bounce keeps ρ(1 − f) of it.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "bake_testscenes.hpp"
#include "panorelight/bake/bake.hpp"
#include "panorelight/bake/manifest.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/io/image.hpp"
#include "testutil.hpp"

using namespace pano;
using namespace pano::test;
namespace fs = std::filesystem;

namespace {

constexpr float kR = 2.0f;
constexpr float kRho = 0.6f;

struct SphereScene {
  Scene scene;
  double area = 0, hole_area = 0, hole_cross = 0;  // polygon areas, hole cross-section (XZ)
};

// A double-sided Lambertian sphere of radius kR at the origin; triangles whose centroid lies
// above y = kR·cos(hole) are removed (hole = 0: closed).
SphereScene sphere(double hole) {
  SphereScene s;
  uint32_t mi = add_material(s.scene, lambert(glm::vec3(kRho), true));
  add_sphere(s.scene, {0, 0, 0}, kR, 96, 192, mi);
  std::vector<glm::uvec3> kept;
  std::vector<uint32_t> kept_m;
  for (size_t t = 0; t < s.scene.triangles.size(); ++t) {
    const glm::uvec3 i = s.scene.triangles[t];
    const glm::dvec3 a(s.scene.positions[i.x]), b(s.scene.positions[i.y]),
        c(s.scene.positions[i.z]);
    const glm::dvec3 cr = glm::cross(b - a, c - a);
    const double ar = 0.5 * glm::length(cr);
    s.area += ar;
    if (hole > 0 && (a.y + b.y + c.y) / 3 > kR * std::cos(hole)) {
      s.hole_area += ar;
      s.hole_cross += 0.5 * std::fabs(cr.y);
      continue;
    }
    kept.push_back(i);
    kept_m.push_back(s.scene.triangle_material[t]);
  }
  s.scene.triangles = kept;
  s.scene.triangle_material = kept_m;
  finish(s.scene);
  return s;
}

BakeOptions small_bake(int bounces) {
  BakeOptions o;
  o.pano.mapping = Mapping::Equirect;
  o.pano.width = 256;
  o.pano.height = 128;
  o.grid = "latlong:2x4";
  o.eye = glm::dvec3(0.01, -0.02, 0.015);  // off the exact centre: no degenerate directions
  o.write_ref = false;
  o.gi.bounces = bounces;
  return o;
}

Image bake_heldout(const Scene& s, const std::string& dir, BakeOptions o,
                   const std::vector<Light>& lights, size_t which = 0) {
  fs::create_directories(dir);
  std::ofstream(dir + "/lights.json") << lights_to_json(lights).dump();
  o.lights = {dir + "/lights.json"};
  Progress p;
  bake_scene(s, "sphere.gltf", dir + "/bake", o, "pano-bake", p, nullptr);
  return read_image(dir + "/bake/" + heldout_name(which));
}

Light centre_point(double intensity) {
  Light l;
  l.type = LightType::Point;
  l.position = {0, 0, 0};
  l.intensity = intensity;
  return l;
}

}  // namespace

TEST(BakeGi, ClosedSpherePointLightMatchesGeometricSeries) {
  // Tolerance 0.5%: the tessellation (96x192: wall distance within 0.03% of R) and the cache
  // (cells looked up from nearest neighbours) are the only departures from the closed form.
  SphereScene s = sphere(0);
  const std::string d = temp_dir("gi-closed");
  for (int n : {0, 1, 2, 3}) {
    Image img =
        bake_heldout(s.scene, d + "/n" + std::to_string(n), small_bake(n), {centre_point(8.0)});
    const double want = kRho * 8.0 / (kR * kR) * (1 - std::pow(kRho, n + 1)) / (1 - kRho);
    double sum = 0, worst = 0;
    size_t count = 0;
    for (size_t p = 0; p < img.npixels(); ++p) {
      const double v = img.data[p * 3];
      sum += v;
      worst = std::max(worst, std::fabs(v / want - 1));
      ++count;
    }
    EXPECT_EQ(count, img.npixels());  // a closed sphere: every pixel hits the wall
    EXPECT_NEAR(sum / double(count) / want, 1.0, 5e-3) << "N = " << n;
    EXPECT_LT(worst, 1e-2) << "N = " << n;
    std::printf("closed sphere N=%d: mean/closed form %.5f, worst pixel %.4f\n", n,
                sum / double(count) / want, worst);
  }
}

TEST(BakeGi, IntegratingSphereWithOpening) {
  const double hole = 0.5;  // radians: f ≈ 6%
  SphereScene s = sphere(hole);
  const double f = s.hole_area / s.area;
  Light sun;
  sun.direction = {0, 1, 0};
  sun.intensity = 2.0;
  const std::string d = temp_dir("gi-open");
  Image direct = bake_heldout(s.scene, d + "/n0", small_bake(0), {sun});
  const int W = direct.width, H = direct.height;
  // Wall pixels at least 3 pixels away from the sun spot, and hits (not the opening).
  Image pts = read_image(d + "/n0/bake/points.exr");
  const int ia = pts.channel_index("A");
  std::vector<uint8_t> use(direct.npixels(), 0);
  size_t used = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      bool ok = pts.data[(size_t(y) * W + x) * pts.nch() + size_t(ia)] > 0.5f;
      for (int dy = -3; ok && dy <= 3; ++dy)
        for (int dx = -3; ok && dx <= 3; ++dx) {
          int yy = std::clamp(y + dy, 0, H - 1), xx = ((x + dx) % W + W) % W;
          ok = direct.data[(size_t(yy) * W + xx) * 3] == 0.0f;
        }
      use[size_t(y) * W + x] = ok;
      used += ok;
    }
  ASSERT_GT(used, direct.npixels() / 2);
  for (int n : {1, 2, 3}) {
    Image img = bake_heldout(s.scene, d + "/n" + std::to_string(n), small_bake(n), {sun});
    double want = 0;
    for (int k = 1; k <= n; ++k)
      want +=
          std::pow(kRho, k + 1) * std::pow(1 - f, k - 1) * sun.intensity * s.hole_cross / s.area;
    double sum = 0, sq = 0;
    for (size_t p = 0; p < img.npixels(); ++p)
      if (use[p]) {
        sum += img.data[p * 3];
        sq += img.data[p * 3] * img.data[p * 3];
      }
    const double mean = sum / double(used),
                 sd = std::sqrt(std::max(0.0, sq / double(used) - mean * mean));
    // Mean within 2% (measured −0.5% to −0.7% at N = 1..3: the cache's cells, ~5 cm on a 2 m
    // sphere, carry the mean of 4 surface samples' direct light each, so the spot's edge is
    // resolved to a fraction of a cell); the spread over the wall (noise and any
    // non-uniformity) within 3% of the mean.
    EXPECT_NEAR(mean / want, 1.0, 0.02) << "N = " << n;
    EXPECT_LT(sd / mean, 0.03) << "N = " << n;
    std::printf("open sphere N=%d (f=%.4f): wall mean/closed form %.4f, spread %.4f\n", n, f,
                mean / want, sd / mean);
  }
}

TEST(BakeGi, NoiseBelowOnePercentAndThreadIndependent) {
  // Noise of a bake: RMS of the difference of two bakes with different --gi-seed, /√2,
  // relative to the RMS of the image, per held-out light (hit pixels).
  SphereScene s = sphere(0.5);
  Light sun;
  sun.direction = glm::normalize(glm::dvec3(0.1, 1, 0.05));
  Light lamp = centre_point(3.0);
  lamp.position = {0.5, -1.0, 0.3};
  const std::string d = temp_dir("gi-noise");
  BakeOptions a = small_bake(2), b = small_bake(2);
  b.gi.seed = 2;
  for (size_t which : {size_t(0), size_t(1)}) {
    Image ia = bake_heldout(s.scene, d + "/a", a, {sun, lamp}, which);
    Image ib = bake_heldout(s.scene, d + "/b", b, {sun, lamp}, which);
    double diff = 0, rms = 0;
    for (size_t i = 0; i < ia.data.size(); ++i) {
      diff += double(ia.data[i] - ib.data[i]) * (ia.data[i] - ib.data[i]);
      rms += double(ia.data[i]) * ia.data[i];
    }
    const double noise = std::sqrt(diff / 2) / std::sqrt(rms);
    EXPECT_GT(noise, 0.0);  // the seeds do differ
    EXPECT_LT(noise, 0.01) << "light " << which;
    std::printf("noise light %zu: %.5f of RMS\n", which, noise);
  }
  // Threads 1 and 2: the same bytes (same output folder, so the stamped paths agree too).
  auto slurp = [](const std::string& f) {
    std::ifstream x(f, std::ios::binary);
    std::stringstream ss;
    ss << x.rdbuf();
    return ss.str();
  };
  std::vector<std::string> one;
  const char* files[] = {"heldout/0000.exr", "heldout/0001.exr", "manifest.json"};
  set_threads(1);
  bake_heldout(s.scene, d + "/t", a, {sun, lamp});
  for (const char* f : files) one.push_back(slurp(d + "/t/bake/" + f));
  set_threads(2);
  bake_heldout(s.scene, d + "/t", a, {sun, lamp});
  set_threads(0);
  for (size_t i = 0; i < 3; ++i)
    EXPECT_TRUE(one[i] == slurp(d + "/t/bake/" + files[i])) << files[i];
}

TEST(BakeGi, ManifestRecordsBouncesOnlyWhenUsed) {
  SphereScene s = sphere(0);
  const std::string d = temp_dir("gi-manifest");
  bake_heldout(s.scene, d + "/n0", small_bake(0), {centre_point(1)});
  bake_heldout(s.scene, d + "/n2", small_bake(2), {centre_point(1)});
  BakeManifest m0 = read_manifest(d + "/n0/bake"), m2 = read_manifest(d + "/n2/bake");
  EXPECT_FALSE(m0.params.contains("gi"));  // direct-only bakes keep their earlier bake hash
  ASSERT_TRUE(m2.params.contains("gi"));
  EXPECT_EQ(m2.params["gi"]["bounces"], 2);
  EXPECT_NE(m0.bake_hash, m2.bake_hash);
  RunResult r = run_tool(
      "pano-bake", {data_path("good/triangle.gltf"), "-o", d + "/x", "--bounces", "17", "-q"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
}
