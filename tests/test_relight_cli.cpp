// pano-relight as a subprocess on synthetic fit folders (the Lambertian sphere of
// test_relight_sphere.hpp): outputs, --sum, --env, --view, --compare, exit codes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/sh.hpp"
#include "panorelight/relight/pointlight.hpp"
#include "panorelight/relight/relight.hpp"
#include "test_relight_sphere.hpp"
#include "testutil.hpp"

using namespace pano;
using pano::test::run_tool;
using pano::test::Sphere;
namespace fs = std::filesystem;

namespace {

void write_text(const std::string& path, const std::string& s) {
  std::ofstream f(path);
  f << s;
}

// OUT/fit as pano-shfit writes it: fit.json, shmaps.exr (float32 c00.R ...), emissive.exr,
// points.exr.
std::string make_fit(const std::string& name, int k, const Sphere& s = {}) {
  std::string dir = test::temp_dir(name) + "/fit";
  fs::create_directories(dir);
  ShMaps m = test::sphere_maps(s, k);
  std::vector<std::string> ch;
  for (int i = 0; i < k; ++i)
    for (int c = 0; c < 3; ++c) ch.push_back(shmap_channel(i, c));
  Image img(m.width, m.height, ch);
  img.data = m.coeffs;
  img.meta["bake_hash"] = m.bake_hash;
  write_image(dir + "/shmaps.exr", img, WriteOptions{PixelType::Float});
  Image em(m.width, m.height, {"R", "G", "B"});
  for (size_t p = 0; p < em.npixels(); ++p) em.data[p * 3 + 2] = 0.0625f;
  write_image(dir + "/emissive.exr", em, WriteOptions{PixelType::Float});
  write_image(dir + "/points.exr", test::sphere_points(s), WriteOptions{PixelType::Float});
  json fit = {
      {"k", k}, {"bake_hash", m.bake_hash}, {"mapping", "equirect"}, {"size", {m.width, m.height}}};
  write_json_file(dir + "/fit.json", fit);
  return dir;
}

const char* kLights = R"({"lights": [
  {"type": "directional", "direction": [0.3, -0.5, 0.8], "color": [1, 0.5, 0.25], "intensity": 1},
  {"type": "point", "position": [0.5, 1.0, 4.0], "color": [1, 1, 1], "intensity": 10,
   "falloff": "inverse-square"}]})";

// Exact (untruncated) Lambertian truth with emissive B = 1/16, 0 on miss pixels except
// emissive: what a ray tracer would render for the directional light.
Image lambert_truth(const Sphere& s, glm::dvec3 L, glm::dvec3 col) {
  Image t(s.spec.width, s.spec.height, {"R", "G", "B"});
  L = glm::normalize(L);
  for (size_t p = 0; p < t.npixels(); ++p)
    for (int c = 0; c < 3; ++c)
      t.data[p * 3 + c] = float(s.albedo[c] * std::max(0.0, glm::dot(s.normal(p), L)) * col[c]) +
                          (c == 2 ? 0.0625f : 0.0f);
  return t;
}

std::string make_heldout(const std::string& root, const Sphere& s, int w = 0, int h = 0) {
  std::string dir = root + "/heldout";
  fs::create_directories(dir);
  write_text(dir + "/heldout.json", R"({"lights": [
    {"type": "directional", "direction": [0.3, -0.5, 0.8], "color": [1, 0.5, 0.25]},
    {"type": "directional", "direction": [0.0, 0.0, -1.0]}]})");
  Image a = lambert_truth(s, {0.3, -0.5, 0.8}, {1, 0.5, 0.25});
  Image b = lambert_truth(s, {0, 0, -1}, {1, 1, 1});
  if (w) a = Image(w, h, {"R", "G", "B"});
  write_image(dir + "/0000.exr", a, WriteOptions{PixelType::Float});
  write_image(dir + "/0001.exr", b, WriteOptions{PixelType::Float});
  return dir;
}

}  // namespace

TEST(RelightCli, HelpAndVersion) {
  auto r = run_tool("pano-relight", {"--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--compare"), std::string::npos);
  EXPECT_NE(r.out.find("--max-rmse"), std::string::npos);
  EXPECT_NE(r.out.find("-1"), std::string::npos);  // the --max-rmse default is shown
  r = run_tool("pano-relight", {"--version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("pano-relight"), std::string::npos);
  EXPECT_EQ(run_tool("pano-relight", {"a", "-o", "b", "--bogus"}).exit_code, 1);
  EXPECT_EQ(run_tool("pano-relight", {"a", "-o", "b", "--each", "--sum"}).exit_code, 1);
  EXPECT_EQ(run_tool("pano-relight", {"a"}).exit_code, 1);  // -o missing
}

TEST(RelightCli, EachLightMatchesTheLibrary) {
  std::string fit = make_fit("relight-each", 16);
  std::string root = fs::path(fit).parent_path().string();
  write_text(root + "/lights.json", kLights);
  auto r =
      run_tool("pano-relight", {fit, "--lights", root + "/lights.json", "-o", root + "/relight",
                                "--preview", "--view", "30,10,90,32x24", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"0000.exr", "0001.exr", "0000.png", "0001.png", "relight.json",
                        "view/0000.exr", "view/0001.png"})
    EXPECT_TRUE(fs::exists(root + "/relight/" + f)) << f;
  // The files hold the library's values (float32 EXR) plus emissive once.
  Sphere s;
  ShMaps m = test::sphere_maps(s, 16);
  for (size_t p = 0; p < m.emissive.size() / 3; ++p) m.emissive[p * 3 + 2] = 0.0625f;
  BlockedShMaps b = block_shmaps(m);
  RelightAccum acc(m.width, m.height);
  Light l = read_lights(root + "/lights.json")[0];
  std::vector<float> w = directional_weights(l, 16);
  relight_weights(b, w.data(), acc);
  Image want = acc.to_image(m.emissive, false);
  Image got = read_image(root + "/relight/0000.exr");
  ASSERT_EQ(got.data.size(), want.data.size());
  for (size_t i = 0; i < got.data.size(); ++i) ASSERT_EQ(got.data[i], want.data[i]) << i;
  // Self-describing: provenance, conventions, the light, the inputs' hashes.
  EXPECT_EQ(got.meta["provenance"]["tool"], "pano-relight");
  EXPECT_TRUE(got.meta.contains("conventions"));
  EXPECT_EQ(got.meta["relight"]["light"]["type"], "directional");
  EXPECT_EQ(got.meta["inputs"]["lights"], hash_file(root + "/lights.json"));
  Image v = read_image(root + "/relight/view/0000.exr");
  EXPECT_EQ(v.width, 32);
  EXPECT_EQ(v.height, 24);
  json rj = read_json_file(root + "/relight/relight.json");
  EXPECT_EQ(rj["outputs"].size(), 2u);
}

TEST(RelightCli, SumEqualsTheSumOfEachAndThreadsDoNotChangeBytes) {
  // sum.exr = 0000 + 0001 − emissive (emissive added once): tolerance 1e-6 absolute (two float
  // additions in a different order). --threads 1 and 2 give identical files.
  std::string fit = make_fit("relight-sum", 9);
  std::string root = fs::path(fit).parent_path().string();
  write_text(root + "/lights.json", kLights);
  std::string L = root + "/lights.json";
  ASSERT_EQ(
      run_tool("pano-relight", {fit, "--lights", L, "-o", root + "/a", "--threads", "1"}).exit_code,
      0);
  ASSERT_EQ(
      run_tool("pano-relight", {fit, "--lights", L, "-o", root + "/b", "--threads", "2"}).exit_code,
      0);
  auto r = run_tool("pano-relight", {fit, "--lights", L, "-o", root + "/s", "--sum"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Pixels and pano:* metadata compared (the files' bytes also hold OIIO's DateTime stamp).
  for (const char* f : {"0000.exr", "0001.exr"}) {
    Image x = read_image(root + "/a/" + f), y = read_image(root + "/b/" + f);
    ASSERT_EQ(x.data.size(), y.data.size());
    EXPECT_EQ(std::memcmp(x.data.data(), y.data.data(), x.data.size() * 4), 0) << f;
    EXPECT_EQ(x.meta.dump(), y.meta.dump()) << f;
  }
  Image a = read_image(root + "/a/0000.exr"), b = read_image(root + "/a/0001.exr"),
        s = read_image(root + "/s/sum.exr");
  for (size_t i = 0; i < s.data.size(); ++i) {
    float em = i % 3 == 2 ? 0.0625f : 0.0f;
    ASSERT_NEAR(s.data[i], a.data[i] + b.data[i] - em, 1e-6) << i;
  }
}

TEST(RelightCli, EnvironmentWhiteFurnace) {
  // Constant environment E = 1: I = albedo + emissive, tolerance 1e-4 relative (quadrature of
  // the 256x128 environment, measured 3.2e-5 in test_relight.cpp).
  std::string fit = make_fit("relight-env", 9);
  std::string root = fs::path(fit).parent_path().string();
  Image env(256, 128, {"R", "G", "B"});
  for (float& v : env.data) v = 1.0f;
  write_image(root + "/env.exr", env, WriteOptions{PixelType::Float});
  auto r = run_tool("pano-relight", {fit, "--env", root + "/env.exr", "-o", root + "/r"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Image img = read_image(root + "/r/env.exr");
  EXPECT_EQ(img.meta["relight"]["layout"], "equirect");  // no envmap attribute
  Sphere s;
  for (size_t p = 0; p < img.npixels(); ++p)
    for (int c = 0; c < 3; ++c) {
      double want = s.albedo[c] + (c == 2 ? 0.0625 : 0.0);
      ASSERT_NEAR(img.data[p * 3 + c], want, 1e-4 * want) << p;
    }
}

TEST(RelightCli, CompareWritesMetricsAndErrorMaps) {
  // Held-out truth = the exact (untruncated) Lambertian image; k = 25 relit against it: the
  // truncation error of the clamped cosine at L = 4 rings around the terminator and in the
  // dark half (measured relative RMSE 0.058, SSIM 0.68 and 0.82 on sRGB luminance, which
  // amplifies dark errors); asserted with margin: relative RMSE < 0.1, SSIM > 0.5, linear
  // PSNR > 20 dB. Both lights come from heldout.json.
  Sphere s;
  std::string fit = make_fit("relight-cmp", 25, s);
  std::string root = fs::path(fit).parent_path().string();
  std::string held = make_heldout(root, s);
  auto r = run_tool("pano-relight", {fit, "--compare", held, "-o", root + "/r"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  json c = read_json_file(root + "/r/compare.json");
  ASSERT_EQ(c["lights"].size(), 2u);
  for (const json& l : c["lights"]) {
    EXPECT_GT(l["rmse"].get<double>(), 0.0);
    EXPECT_LT(l["rel_rmse"].get<double>(), 0.1);
    EXPECT_GT(l["ssim"].get<double>(), 0.5);
    EXPECT_GT(l["psnr_linear"].get<double>(), 20.0);
    EXPECT_LT(l["min_value"].get<double>(), 0.0);  // truncated SH rings negative at the back
    EXPECT_GT(l["negative_pixels"].get<int>(), 0);
    EXPECT_EQ(l["pixels"].get<size_t>(),
              s.spec.width * s.spec.height - (s.spec.width * s.spec.height + 3) / 7);
  }
  EXPECT_TRUE(fs::exists(root + "/r/error/0000.exr"));
  EXPECT_TRUE(fs::exists(root + "/r/error/0001.exr"));
  // The same lights given explicitly are accepted; --max-rmse below the error exits 4 after
  // writing compare.json; --clamp removes the negative lobes.
  write_text(root + "/same.json", R"({"lights": [
    {"type": "directional", "direction": [0.6, -1.0, 1.6], "color": [1, 0.5, 0.25]},
    {"type": "directional", "direction": [0, 0, -2]}]})");
  r = run_tool("pano-relight", {fit, "--lights", root + "/same.json", "--compare", held, "-o",
                                root + "/r2", "--max-rmse", "1e-9", "--clamp"});
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("--max-rmse"), std::string::npos);
  json c2 = read_json_file(root + "/r2/compare.json");
  EXPECT_EQ(c2["lights"][0]["min_value"].get<double>(), 0.0);
  r = run_tool("pano-relight", {fit, "--compare", held, "-o", root + "/r3", "--max-rmse", "1"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(RelightCli, CompareRefusesMismatches) {
  Sphere s;
  std::string fit = make_fit("relight-cmpbad", 9, s);
  std::string root = fs::path(fit).parent_path().string();
  std::string held = make_heldout(root, s, 32, 16);  // 0000.exr of the wrong size
  auto r = run_tool("pano-relight", {fit, "--compare", held, "-o", root + "/r"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("0000.exr"), std::string::npos);
  write_text(root + "/other.json", kLights);  // not heldout.json's lights
  r = run_tool("pano-relight",
               {fit, "--lights", root + "/other.json", "--compare", held, "-o", root + "/r"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = run_tool("pano-relight", {fit, "--compare", held, "--sum", "-o", root + "/r"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  // heldout.json from another bake than the maps: 2, naming both hashes.
  write_text(held + "/heldout.json", R"({"bake_hash": "ffffffffffffffff", "lights": [
    {"type": "directional", "direction": [0.3, -0.5, 0.8], "color": [1, 0.5, 0.25]},
    {"type": "directional", "direction": [0.0, 0.0, -1.0]}]})");
  r = run_tool("pano-relight", {fit, "--compare", held, "-o", root + "/r"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("ffffffffffffffff"), std::string::npos) << r.err;
}

TEST(RelightCli, BadInputs) {
  std::string fit = make_fit("relight-bad", 9);
  std::string root = fs::path(fit).parent_path().string();
  auto run_lights = [&](const std::string& text) {
    write_text(root + "/l.json", text);
    return run_tool("pano-relight", {fit, "--lights", root + "/l.json", "-o", root + "/r"});
  };
  auto r = run_lights(R"({"lights": [{"type": "directional", "direction": [0, 0, 0]}]})");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("zero-length"), std::string::npos);
  r = run_lights(R"({"lights": [{"type": "directional", "direction": [NaN, 0, 1]}]})");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  // A number beyond double range: nlohmann's out_of_range, reported like any JSON error, naming
  // the file (found by fuzz_artifacts in a manifest; was "<tool>: error: <what>" only).
  r = run_lights(R"({"lights": [{"type": "point", "position": [0, 0, 1e999]}]})");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("pano-relight: error: " + root + "/l.json: invalid JSON"), std::string::npos)
      << r.err;
  // Missing maps folder: I/O (3); a folder that is not an SH map folder: bad input (2).
  write_text(root + "/ok.json", kLights);
  r = run_tool("pano-relight", {root + "/nope", "--lights", root + "/ok.json", "-o", root + "/r"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  fs::create_directories(root + "/empty");
  r = run_tool("pano-relight", {root + "/empty", "--lights", root + "/ok.json", "-o", root + "/r"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  // Missing lights file: 3. Nothing to relight: usage 1.
  r = run_tool("pano-relight", {fit, "--lights", root + "/none.json", "-o", root + "/r"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  r = run_tool("pano-relight", {fit, "-o", root + "/r"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  // Point light with no intersection map: 3 (missing file), naming it.
  fs::remove(fit + "/points.exr");
  r = run_tool("pano-relight", {fit, "--lights", root + "/ok.json", "-o", root + "/r"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("points.exr"), std::string::npos);
  // Intersection map of the wrong size: 2.
  Image small(8, 4, {"P.X", "P.Y", "P.Z", "A"});
  write_image(root + "/small.exr", small, WriteOptions{PixelType::Float});
  r = run_tool("pano-relight", {fit, "--lights", root + "/ok.json", "--points", root + "/small.exr",
                                "-o", root + "/r"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  // Bad --view: usage.
  r = run_tool("pano-relight",
               {fit, "--lights", root + "/ok.json", "--view", "0,0,200,8x8", "-o", root + "/r"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  // Negative environment radiance: 2.
  Image env(8, 4, {"R", "G", "B"});
  env.data[4] = -1;
  write_image(root + "/env.exr", env, WriteOptions{PixelType::Float});
  r = run_tool("pano-relight", {fit, "--env", root + "/env.exr", "-o", root + "/r"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

TEST(RelightCli, PackedU8MapsWithinTheirErrorBound) {
  // pano-pack --format u8 then relight OUT/pack: per pixel and channel
  // |relit_pack − relit_fit| ≤ Σ_i |Y_i(L)·colour_c| · error_bound_ic (pack.json's per-map
  // dequantisation bound) + 1e-6 (float summation).
  std::string fit = make_fit("relight-pack", 16);
  std::string root = fs::path(fit).parent_path().string();
  write_text(root + "/l.json", R"({"lights": [
    {"type": "directional", "direction": [0.3, -0.5, 0.8], "color": [1, 0.5, 0.25]}]})");
  auto r = run_tool("pano-pack", {fit, "-o", root + "/pack", "--format", "u8", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* src : {"fit", "pack"}) {
    r = run_tool("pano-relight",
                 {root + "/" + src, "--lights", root + "/l.json", "-o", root + "/r-" + src, "-q"});
    ASSERT_EQ(r.exit_code, 0) << src << ": " << r.err;
  }
  json pj = read_json_file(root + "/pack/pack.json");
  Light l = read_lights(root + "/l.json")[0];
  double y[16];
  sh_eval(l.direction, 16, y);
  double bound[3] = {1e-6, 1e-6, 1e-6};
  for (const json& m : pj["maps"]) {
    int i = m["i"].get<int>();
    std::string c = m["c"].get<std::string>();
    int ci = c == "R" ? 0 : c == "G" ? 1 : 2;
    bound[ci] += std::fabs(y[i] * l.color[ci]) * m["error_bound"].get<double>();
  }
  Image a = read_image(root + "/r-fit/0000.exr"), b = read_image(root + "/r-pack/0000.exr");
  ASSERT_EQ(a.data.size(), b.data.size());
  for (size_t i = 0; i < a.data.size(); ++i) ASSERT_NEAR(a.data[i], b.data[i], bound[i % 3]) << i;
  EXPECT_EQ(b.meta["params"]["maps_source"].get<std::string>().rfind("pack", 0), 0u);
}

// --point-model: auto (near-field when the folder has pointlight.bin, else the seed's model),
// nearfield (the file required), seed; bad values and bad files.
TEST(RelightCli, PointModelOptionAndBadPointLightFiles) {
  std::string fit = make_fit("relight-pointmodel", 9);
  std::string root = fs::path(fit).parent_path().string();
  write_text(root + "/ok.json", kLights);
  auto relight = [&](std::vector<std::string> extra, const std::string& out) {
    std::vector<std::string> a = {fit, "--lights", root + "/ok.json", "-o", out, "-q"};
    a.insert(a.end(), extra.begin(), extra.end());
    return run_tool("pano-relight", a);
  };
  auto r = relight({}, root + "/auto");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  json rj = read_json_file(root + "/auto/relight.json");
  ASSERT_TRUE(rj["params"]["point_model"].is_string());
  EXPECT_EQ(rj["params"]["point_model"].get<std::string>().rfind("seed", 0), 0u);
  r = relight({"--point-model", "bogus"}, root + "/bogus");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  // nearfield without the file: I/O, naming it, nothing written.
  r = relight({"--point-model", "nearfield"}, root + "/nf");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find(fit + "/pointlight.bin"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(root + "/nf/relight.json"));
  // --directional-model: a bad value is a usage error; nearfield needs the file.
  r = relight({"--directional-model", "bogus"}, root + "/dbogus");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  r = relight({"--directional-model", "nearfield"}, root + "/dnf");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find(fit + "/pointlight.bin"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(root + "/dnf/relight.json"));
  EXPECT_EQ(rj["params"]["directional_model"], "basis");
  // A model file from another bake: bad input, naming it, nothing written.
  PointLightMaps m;
  m.width = 16, m.height = 8;
  {
    json f = read_json_file(fit + "/fit.json");
    m.width = f["size"][0].get<int>(), m.height = f["size"][1].get<int>();
  }
  const size_t P = m.count();
  m.bake_hash = "another-bake";
  m.hit.assign(P, 0);
  m.pos.assign(P, glm::vec3(0)), m.origin = m.n = m.ng = m.v = m.pos;
  m.brdf.assign(P, BrdfParams{});
  write_pointlight(fit + "/pointlight.bin", m, {});
  r = relight({}, root + "/other");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("pointlight.bin: from bake another-bake"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(root + "/other/relight.json"));
  // Truncated: bad input.
  const std::string bytes = read_file(fit + "/pointlight.bin");
  write_text(fit + "/pointlight.bin", bytes.substr(0, bytes.size() - 9));
  r = relight({}, root + "/trunc");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
  // --point-model seed ignores the file.
  r = relight({"--point-model", "seed"}, root + "/seed");
  EXPECT_EQ(r.exit_code, 0) << r.err;
}
