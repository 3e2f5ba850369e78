// pano-bake against Blender's Cycles (issue 12): on a diffuse test room, `--bounces N` matches
// Cycles with N diffuse bounces within 2% relative RMSE away from shadow edges. Needs Blender
// (Debian's blender package, with its glTF exporter): every test here is skipped, saying so,
// where blender is not on PATH.
//
// tests/blender/cycles_scene.py builds the room in Blender (Diffuse BSDF materials, a hard sun
// through a skylight, a block on the floor, a camera at the eye), exports it with Blender's own
// glTF exporter (KHR_materials_specular specularFactor 0: panorelight's BRDF is then pure
// Lambertian with the same albedo) and renders it with Cycles as an equirectangular panorama
// whose pixels are panorelight's equirect directions (pixel centres; see the script's header).
// The units need no factor: a sun of S W/m² is exported as 683·S lux, which pano-bake reads as
// intensity S/π, the value Cycles gives a white Lambertian surface facing it.
//
// For each N in {0, 1, 2}: Cycles renders the room at 128x64 with N diffuse bounces
// (max_bounces = diffuse_bounces = N, no glossy or transmission, no clamping, light threshold or
// denoiser, fixed seed) and pano-bake bakes the exported file (`--mapping equirect --size 128x64
// --grid latlong:2x4 --lights scene --bounces N`) with its own sun held out. The two are
// compared away from edges:
//   relative RMSE = sqrt(Σ (ours − cycles)² / Σ cycles²) over R, G, B of the means of the 2x2
//   pixel blocks whose pixels are all kept,
// where a pixel is kept when nothing in its 3x3 neighbourhood is a miss (the sky through the
// skylight) and our direct-light render's 3x3 neighbourhood spans at most 2% of that image's peak
// (the direct image is piecewise constant: a directional light on flat Lambertian faces, so any
// spread marks a shadow edge, or a geometry edge in the sun). Block means average both
// renderers' noise down the same way. The tolerance, 2% (issue 12), includes both renderers'
// noise; PANO_CYCLES_NOISE=1 measures it with second seeds (Cycles --seed 2, pano-bake
// --gi-seed 2). Cycles' noise per render (relative RMSE of 2x2 block means; per pixel about
// 1.8x that): N = 0 (16 samples): 0; N = 1: 0.5% at 512 samples, so 1024 here (~0.35%);
// N = 2: 0.8% at 1024 samples, 0.57% at 2048 (here). Each test also prints diagnostics:
// the per-pixel figure, ours/Cycles and the relative RMSE in the sun and in shadow, and the
// figure away from creases and occlusion edges too.
//
// PANO_KEEP_TMP=1 keeps the renders, the bakes and sRGB PNG previews (cycles.png, ours.png,
// diff.png: |ours − cycles| x 10, signed.png: 20 x (ours − cycles) of the kept pixels' mean of
// R, G, B, red where ours is brighter, blue where darker, dark green where masked; kept.png: the
// mask) under <build>/test-tmp/cycles-N*.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "panorelight/bake/manifest.hpp"
#include "panorelight/io/image.hpp"
#include "testutil.hpp"

extern char** environ;

using namespace pano;
using namespace pano::test;
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kWidth = 128, kHeight = 64;
constexpr double kTolerance = 0.02;   // relative RMSE, issue 12
constexpr double kEdgeSpread = 0.02;  // of the direct image's peak, in a 3x3 neighbourhood
constexpr int kBlock = 2;             // compared: means of kBlock x kBlock pixel blocks
// Cycles samples per pixel for N bounces. N = 0 is noise-free with a delta sun and a 0.01 px
// pixel filter (only the masked edge pixels vary); N ≥ 1 carry path-tracing noise.
int cycles_samples(int bounces) {
  return bounces == 0 ? 16 : bounces == 1 ? 1024 : 2048;
}

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string blender_failure(const RunResult& r) {
  std::string hint;
  if (r.out.find("No module named 'numpy'") != std::string::npos)
    hint =
        "\nBlender's glTF exporter needs numpy, which Debian's blender package does not pull in: "
        "apt-get install python3-numpy";
  return fmt::format("blender exited {}{}\n{}", r.exit_code, hint, r.out);
}

// Builds and exports the room to DIR/scene.gltf and renders it with Cycles to `exr`.
RunResult cycles_render(const std::string& blender, const std::string& dir, const std::string& exr,
                        int bounces, int seed) {
  const unsigned threads = std::max(1u, std::min(16u, std::thread::hardware_concurrency()));
  return run_program({blender,
                      "-b",
                      "--factory-startup",
                      "--python-exit-code",
                      "1",
                      "--python",
                      std::string(PANO_SOURCE_DIR) + "/tests/blender/cycles_scene.py",
                      "--",
                      dir + "/scene.gltf",
                      "--render",
                      exr,
                      "--bounces",
                      std::to_string(bounces),
                      "--samples",
                      std::to_string(cycles_samples(bounces)),
                      "--seed",
                      std::to_string(seed),
                      "--size",
                      fmt::format("{}x{}", kWidth, kHeight),
                      "--threads",
                      std::to_string(threads)},
                     exr + ".log");
}

RunResult bake(const std::string& gltf, const std::string& out, int bounces,
               const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args{gltf,
                                "-o",
                                out,
                                "--mapping",
                                "equirect",
                                "--size",
                                fmt::format("{}x{}", kWidth, kHeight),
                                "--grid",
                                "latlong:2x4",
                                "--lights",
                                "scene",
                                "-q"};
  if (bounces >= 0) {
    args.push_back("--bounces");
    args.push_back(std::to_string(bounces));
  }
  args.insert(args.end(), extra.begin(), extra.end());
  return run_tool("pano-bake", args);
}

glm::dvec3 vec3(const json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

// RGB of pixel (x, y), x wrapping around the panorama's seam, y clamped at the poles.
const float* rgb(const Image& img, int x, int y) {
  x = (x % img.width + img.width) % img.width;
  y = std::clamp(y, 0, img.height - 1);
  return img.px(x, y);
}

// The pixels away from edges: no miss in the 3x3 neighbourhood and the direct render's spread
// there under kEdgeSpread of its peak.
std::vector<char> edge_mask(const Image& direct, const Image& points) {
  const int ca = points.channel_index("A");
  float peak = 0;
  for (float v : direct.data) peak = std::max(peak, v);
  std::vector<char> keep(direct.npixels(), 0);
  for (int y = 0; y < direct.height; ++y)
    for (int x = 0; x < direct.width; ++x) {
      bool ok = true;
      float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
      for (int dy = -1; dy <= 1 && ok; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (rgb(points, x + dx, y + dy)[ca] <= 0) ok = false;
          const float* v = rgb(direct, x + dx, y + dy);
          for (int c = 0; c < 3; ++c) {
            lo[c] = std::min(lo[c], v[c]);
            hi[c] = std::max(hi[c], v[c]);
          }
        }
      for (int c = 0; c < 3; ++c) ok = ok && hi[c] - lo[c] <= kEdgeSpread * peak;
      keep[size_t(y) * direct.width + x] = ok;
    }
  return keep;
}

// Diagnostics only (the issue's figure keeps them): pixels whose 3x3 neighbourhood holds a
// crease or an occlusion edge: a neighbour's normal off by more than 8°, or its point off the
// pixel's tangent plane by more than 2% of the pixel's distance from the eye.
std::vector<char> geometry_edges(const Image& points, const Image& normals, const glm::dvec3& eye) {
  const int cp = points.channel_index("P.X"), cn = normals.channel_index("N.X");
  std::vector<char> edge(points.npixels(), 0);
  if (cp < 0 || cn < 0) return edge;
  auto at = [](const Image& img, int c, int x, int y) {
    const float* v = rgb(img, x, y) + c;
    return glm::dvec3(v[0], v[1], v[2]);
  };
  for (int y = 0; y < points.height; ++y)
    for (int x = 0; x < points.width; ++x) {
      const glm::dvec3 p = at(points, cp, x, y), nrm = at(normals, cn, x, y);
      const double tol = 0.02 * glm::length(p - eye);
      bool e = false;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          e = e || glm::dot(at(normals, cn, x + dx, y + dy), nrm) < std::cos(8.0 * kPi / 180);
          e = e || std::abs(glm::dot(at(points, cp, x + dx, y + dy) - p, nrm)) > tol;
        }
      edge[size_t(y) * points.width + x] = e;
    }
  return edge;
}

struct Comparison {
  double rel_rmse = 0, rmse = 0, rms = 0;
  size_t kept = 0, lit = 0;  // kept blocks, and those of them with direct light
  // Diagnostics: Σ ours / Σ cycles over the kept blocks in the sun and in shadow (no direct
  // light), and the relative RMSE of each part.
  double ratio_lit = 0, ratio_shadow = 0, rel_lit = 0, rel_shadow = 0;
};

// Relative RMSE of the means of `block` x `block` pixel blocks whose pixels are all kept (the
// same box filter on both images: it averages path-tracing noise down, not differences of
// smooth light).
Comparison compare(const Image& ours, const Image& ref, const Image& direct,
                   const std::vector<char>& keep, int block) {
  Comparison c;
  double se = 0, sr = 0, sum_a[2] = {0, 0}, sum_b[2] = {0, 0}, part_se[2] = {0, 0},
         part_sr[2] = {0, 0};
  for (int by = 0; by + block <= ref.height; by += block)
    for (int bx = 0; bx + block <= ref.width; bx += block) {
      bool ok = true, lit = true;
      double a[3] = {0, 0, 0}, b[3] = {0, 0, 0};
      for (int y = by; y < by + block; ++y)
        for (int x = bx; x < bx + block; ++x) {
          const size_t i = size_t(y) * ref.width + x;
          ok = ok && keep[i];
          const float* d = direct.px(x, y);
          lit = lit && d[0] + d[1] + d[2] > 0;
          for (int ch = 0; ch < 3; ++ch) {
            a[ch] += ours.px(x, y)[ch];
            b[ch] += ref.px(x, y)[ch];
          }
        }
      if (!ok) continue;
      ++c.kept;
      c.lit += lit;
      for (int ch = 0; ch < 3; ++ch) {
        const double da = a[ch] / (block * block), db = b[ch] / (block * block);
        se += (da - db) * (da - db);
        sr += db * db;
        sum_a[lit] += da;
        sum_b[lit] += db;
        part_se[lit] += (da - db) * (da - db);
        part_sr[lit] += db * db;
      }
    }
  auto ratio = [](double a, double b) { return b > 0 ? a / b : 0.0; };
  c.ratio_lit = ratio(sum_a[1], sum_b[1]);
  c.ratio_shadow = ratio(sum_a[0], sum_b[0]);
  c.rel_lit = std::sqrt(ratio(part_se[1], part_sr[1]));
  c.rel_shadow = std::sqrt(ratio(part_se[0], part_sr[0]));
  const double n = 3.0 * double(std::max<size_t>(c.kept, 1));
  c.rmse = std::sqrt(se / n);
  c.rms = std::sqrt(sr / n);
  c.rel_rmse = sr > 0 ? std::sqrt(se / sr) : 0;
  return c;
}

// The first three channels (R, G, B) of an EXR, as a W x H x 3 image.
Image read_rgb(const std::string& path) {
  Image img = read_image(path);
  const int r = img.channel_index("R"), g = img.channel_index("G"), b = img.channel_index("B");
  EXPECT_TRUE(r >= 0 && g >= 0 && b >= 0) << path;
  Image out(img.width, img.height, {"R", "G", "B"});
  for (size_t i = 0; i < img.npixels(); ++i) {
    out.data[i * 3] = img.data[i * img.nch() + std::max(r, 0)];
    out.data[i * 3 + 1] = img.data[i * img.nch() + std::max(g, 0)];
    out.data[i * 3 + 2] = img.data[i * img.nch() + std::max(b, 0)];
  }
  return out;
}

// sRGB previews for a person to look at (kept with PANO_KEEP_TMP=1).
void write_previews(const std::string& dir, const Image& ours, const Image& ref,
                    const std::vector<char>& keep) {
  Image diff(ours.width, ours.height, {"R", "G", "B"}), mask = diff, sign = diff;
  for (size_t i = 0; i < ours.data.size(); ++i)
    diff.data[i] = 10.0f * std::abs(ours.data[i] - ref.data[i]);
  for (size_t i = 0; i < keep.size(); ++i) {  // luminance difference: red ours > Cycles, blue <
    double d = 0;
    for (int c = 0; c < 3; ++c) d += (ours.data[i * 3 + c] - ref.data[i * 3 + c]) / 3.0;
    sign.data[i * 3] = keep[i] ? float(std::max(d, 0.0) * 20) : 0.0f;
    sign.data[i * 3 + 1] = keep[i] ? 0.0f : 0.1f;
    sign.data[i * 3 + 2] = keep[i] ? float(std::max(-d, 0.0) * 20) : 0.0f;
  }
  for (size_t i = 0; i < keep.size(); ++i)
    for (int c = 0; c < 3; ++c) mask.data[i * 3 + c] = keep[i] ? 1.0f : 0.0f;
  write_preview_png(dir + "/cycles.png", ref);
  write_preview_png(dir + "/ours.png", ours);
  write_preview_png(dir + "/diff.png", diff);
  write_preview_png(dir + "/kept.png", mask);
  write_preview_png(dir + "/signed.png", sign);
}

bool env_on(const char* name) {
  const char* v = std::getenv(name);
  return v && std::string(v) == "1";
}

class BlenderCycles : public ::testing::TestWithParam<int> {};

}  // namespace

// N bounces of pano-bake against Cycles with N diffuse bounces, away from shadow edges.
TEST_P(BlenderCycles, BakeMatchesCyclesDiffuseBounces) {
  const int n = GetParam();
  std::optional<std::string> blender = find_on_path("blender");
  if (!blender)
    GTEST_SKIP() << "blender not installed (apt-get install blender): the comparison with "
                    "Cycles is skipped";
  const auto t0 = std::chrono::steady_clock::now();
  const std::string dir = temp_dir(fmt::format("cycles-N{}", n));
  const std::string gltf = dir + "/scene.gltf", cycles_exr = dir + "/cycles.exr";

  // 1. Blender: build, export, render.
  RunResult br = cycles_render(*blender, dir, cycles_exr, n, 1);
  ASSERT_EQ(br.exit_code, 0) << blender_failure(br);
  const json e = json::parse(slurp(dir + "/scene.expect.json"));
  const double blender_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // 2. pano-bake: N bounces (--bounces only once it exists), and direct light for the edge mask.
  RunResult r = bake(gltf, dir + "/bake", n);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string direct_dir = n == 0 ? dir + "/bake" : dir + "/direct";
  if (n != 0) {
    RunResult rd = bake(gltf, direct_dir, 0);
    ASSERT_EQ(rd.exit_code, 0) << rd.err;
  }

  // The file as the bake read it: the camera's position, the sun at intensity S/π.
  BakeManifest m = read_manifest(dir + "/bake");
  EXPECT_LT(glm::length(m.eye - vec3(e["camera"]["position"])), 1e-5);
  const json hj = json::parse(slurp(dir + "/bake/heldout/heldout.json"));
  ASSERT_EQ(hj["lights"].size(), 1u) << hj.dump(1);
  const json& sun = hj["lights"][0];
  EXPECT_EQ(sun.value("type", ""), "directional") << sun.dump();
  EXPECT_LT(glm::length(vec3(sun["direction"]) - vec3(e["sun"]["toward_light"])), 1e-5)
      << sun.dump();
  const double intensity = e["sun"]["intensity"].get<double>();
  EXPECT_NEAR(sun["intensity"].get<double>(), intensity, 1e-6 * intensity) << sun.dump();

  // 3. The comparison.
  Image ref = read_rgb(cycles_exr);
  Image ours = read_rgb(dir + "/bake/heldout/0000.exr");
  Image direct = read_rgb(direct_dir + "/heldout/0000.exr");
  Image points = read_image(dir + "/bake/points.exr");
  ASSERT_EQ(ref.width, kWidth);
  ASSERT_EQ(ref.height, kHeight);
  ASSERT_EQ(ours.npixels(), ref.npixels());
  ASSERT_EQ(direct.npixels(), ref.npixels());
  ASSERT_EQ(points.npixels(), ref.npixels());
  ASSERT_GE(points.channel_index("A"), 0);
  const std::vector<char> keep = edge_mask(direct, points);
  const Comparison c = compare(ours, ref, direct, keep, kBlock);
  const Comparison px = compare(ours, ref, direct, keep, 1);
  std::vector<char> smooth = keep;
  const std::vector<char> edges =
      geometry_edges(points, read_image(dir + "/bake/normals.exr"), m.eye);
  for (size_t i = 0; i < smooth.size(); ++i) smooth[i] = smooth[i] && !edges[i];
  const Comparison sm = compare(ours, ref, direct, smooth, kBlock);
  write_previews(dir, ours, ref, keep);
  const double total_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "[ cycles   ] N = %d: relative RMSE %.3g of %dx%d block means (tolerance %.2f; RMSE %.3g, "
      "Cycles RMS %.3g) over %zu of %d blocks away from edges and misses (%zu directly lit); "
      "per pixel %.4f; Cycles %d samples, Blender %.1f s (render %.1f s), total %.1f s\n",
      n, c.rel_rmse, kBlock, kBlock, kTolerance, c.rmse, c.rms, c.kept,
      (kWidth / kBlock) * (kHeight / kBlock), c.lit, px.rel_rmse, cycles_samples(n), blender_s,
      e["cycles"].value("render_seconds", 0.0), total_s);
  std::printf(
      "[ cycles   ] N = %d: in the sun: ours/Cycles %.4f, relative RMSE %.4f; in shadow: "
      "ours/Cycles %.4f, relative RMSE %.4f\n",
      n, c.ratio_lit, c.rel_lit, c.ratio_shadow, c.rel_shadow);
  std::printf(
      "[ cycles   ] N = %d: away from creases and occlusion edges too (diagnostic): relative RMSE "
      "%.4f over %zu blocks\n",
      n, sm.rel_rmse, sm.kept);
  // The comparison means something: most of the room is kept, and some of it in the sun.
  EXPECT_GT(c.kept, size_t(kWidth * kHeight / (kBlock * kBlock)) / 2);
  EXPECT_GT(c.lit, size_t(200 / (kBlock * kBlock)));
  EXPECT_LT(c.rel_rmse, kTolerance)
      << "N = " << n << " bounces against Cycles; previews in " << dir << " with PANO_KEEP_TMP=1";

  // The noise of each renderer at its sample count: a second seed, compared the same way.
  if (env_on("PANO_CYCLES_NOISE")) {
    fs::create_directories(dir + "/seed2");
    RunResult b2 = cycles_render(*blender, dir + "/seed2", dir + "/seed2/cycles.exr", n, 2);
    ASSERT_EQ(b2.exit_code, 0) << blender_failure(b2);
    Image ref2 = read_rgb(dir + "/seed2/cycles.exr");
    const Comparison s = compare(ref2, ref, direct, keep, kBlock);
    const Comparison spx = compare(ref2, ref, direct, keep, 1);
    std::printf(
        "[ cycles   ] N = %d: Cycles seed 2 against seed 1: relative RMSE %.4f of block means "
        "(%.4f per pixel), i.e. %.4f (%.4f) noise per render\n",
        n, s.rel_rmse, spx.rel_rmse, s.rel_rmse / std::sqrt(2.0), spx.rel_rmse / std::sqrt(2.0));
    if (n >= 1) {
      RunResult r2 = bake(gltf, dir + "/seed2/bake", n, {"--gi-seed", "2"});
      ASSERT_EQ(r2.exit_code, 0) << r2.err;
      Image ours2 = read_rgb(dir + "/seed2/bake/heldout/0000.exr");
      const Comparison o = compare(ours2, ours, direct, keep, kBlock);
      const Comparison opx = compare(ours2, ours, direct, keep, 1);
      std::printf(
          "[ cycles   ] N = %d: pano-bake --gi-seed 2 against 1: relative RMSE %.4f of block "
          "means (%.4f per pixel), i.e. %.4f (%.4f) noise per bake\n",
          n, o.rel_rmse, opx.rel_rmse, o.rel_rmse / std::sqrt(2.0), opx.rel_rmse / std::sqrt(2.0));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Bounces, BlenderCycles, ::testing::Values(0, 1, 2),
                         [](const ::testing::TestParamInfo<int>& p) {
                           return "N" + std::to_string(p.param);
                         });
