// Clustered PCA (cpca.hpp) through the tools: the Lambertian sphere's closed form at off-grid
// lights (as the SH chain reproduces Funk–Hecke), a hard-shadow scene where it must beat SH
// k = 16 at no more bytes, the same bytes at any thread count, and bad input.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "lambert.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/pack/pack.hpp"
#include "panorelight/relight/model.hpp"
#include "testutil.hpp"

using namespace pano;
using pano::test::lambert_error;
using pano::test::mean_srgb_psnr;
using pano::test::tool_ok;
namespace fs = std::filesystem;

namespace {

// A Lambertian sphere seen from outside (direct light only), baked on latlong:16x32.
const std::string& sphere_tiles() {
  static const std::string d = [] {
    std::string dir = test::temp_dir("cpca-sphere");
    EXPECT_TRUE(tool_ok("pano-scenegen", {"sphere", "-o", dir + "/sphere.gltf", "--lambert",
                                          "--albedo", "0.8,0.5,0.25"}));
    EXPECT_TRUE(tool_ok(
        "pano-bake", {dir + "/sphere.gltf", "-o", dir + "/bake", "--mapping", "equirect", "--size",
                      "96x48", "--grid", "latlong:16x32", "--eye", "0,0,1.8", "-q"}));
    EXPECT_TRUE(tool_ok("pano-rebin", {dir + "/bake", "-o", dir + "/tiles", "-q"}));
    return dir;
  }();
  return d;
}

}  // namespace

// Relative RMS error against a·max(0, N·L) at 5 off-grid lights (measured here: SH k = 16
// 0.059 — the clamped cosine's bands above 3, which SH k = 16 drops, ring most at the
// terminator; CPCA 16 clusters x 3 terms 0.012 as a float fit and as a u8 pack). Tolerances:
// SH 0.07, CPCA 0.02 and never worse than SH. CPCA's error sources: the bilinear
// interpolation of max(0, N·L) between 11.25° grid lights, its truncation, half tiles.
TEST(Cpca, LambertianSphereMatchesClosedFormAsShDoes) {
  const std::string d = sphere_tiles();
  ASSERT_TRUE(
      tool_ok("pano-fit", {d + "/tiles", "-o", d + "/fit-sh", "--basis", "sh", "-k", "16", "-q"}));
  ASSERT_TRUE(tool_ok("pano-fit", {d + "/tiles", "-o", d + "/fit-cpca", "--basis", "cpca",
                                   "--clusters", "16", "--terms", "3", "-q"}));
  ASSERT_TRUE(
      tool_ok("pano-pack", {d + "/fit-cpca", "-o", d + "/pack-cpca", "--format", "u8", "-q"}));
  const double sh = lambert_error(*load_model(d + "/fit-sh"), d + "/bake", test::off_grid_lights());
  const double fit =
      lambert_error(*load_model(d + "/fit-cpca"), d + "/bake", test::off_grid_lights());
  const double pack =
      lambert_error(*load_model(d + "/pack-cpca"), d + "/bake", test::off_grid_lights());
  std::printf(
      "Lambertian sphere, relative RMS vs a max(0, N.L): sh k=16 %.4f, cpca fit %.4f, "
      "cpca u8 pack %.4f\n",
      sh, fit, pack);
  EXPECT_LT(sh, 0.07);
  EXPECT_LT(fit, 0.02);
  EXPECT_LT(pack, 0.02);
  EXPECT_LE(fit, sh);
  EXPECT_LE(pack, sh);
  json fj = read_json_file(d + "/fit-cpca/fit.json");
  EXPECT_EQ(fj["basis"], "cpca");
  EXPECT_EQ(fj["clusters"], 16);
  EXPECT_EQ(fj["terms"], 3);
  EXPECT_EQ(model_basis(d + "/pack-cpca"), Basis::Cpca);
}

TEST(Cpca, SameBytesAtAnyThreadCount) {
  const std::string d = sphere_tiles();
  for (const char* t : {"1", "2"})
    ASSERT_TRUE(
        tool_ok("pano-fit", {d + "/tiles", "-o", d + "/fit-t" + std::string(t), "--basis", "cpca",
                             "--clusters", "12", "--terms", "2", "--threads", t, "-q"}));
  for (const char* f : {"fit.json", "cpca.exr", "bases.exr"})
    EXPECT_EQ(read_file(d + "/fit-t1/" + f), read_file(d + "/fit-t2/" + f)) << f;
}

// Hard shadows: a sphere over a plane under 6 off-grid suns; the shadow edges are what SH
// rings on. CPCA (24 clusters x 4 terms, u8) must beat SH k = 16 (u8) by ≥ 2 dB mean sRGB
// PSNR at no more bytes on disk (measured here: SH 19.26 dB at 28,812 bytes, CPCA 22.26 dB
// at 27,158 bytes).
TEST(Cpca, BeatsShOnHardShadowsAtEqualBytes) {
  const std::string d = test::temp_dir("cpca-shadow");
  {
    std::ofstream f(d + "/lights.json");
    f << R"({"lights": [)"
         R"({"type": "directional", "direction": [0.3, 0.9, 0.2]},)"
         R"({"type": "directional", "direction": [-0.5, 0.7, 0.4]},)"
         R"({"type": "directional", "direction": [0.6, 0.6, -0.5]},)"
         R"({"type": "directional", "direction": [-0.1, 0.8, -0.6]},)"
         R"({"type": "directional", "direction": [0.75, 0.45, 0.3]},)"
         R"({"type": "directional", "direction": [-0.7, 0.5, -0.3]}]})";
  }
  ASSERT_TRUE(
      tool_ok("pano-scenegen", {"sphere-plane", "-o", d + "/scene.gltf", "--plane-size", "8",
                                "--center", "0,1.2,0", "--plane-lambert", "--lambert"}));
  ASSERT_TRUE(tool_ok("pano-bake", {d + "/scene.gltf", "-o", d + "/bake", "--mapping", "equirect",
                                    "--size", "128x64", "--grid", "latlong:16x32", "--eye",
                                    "0,3.2,2.5", "--lights", d + "/lights.json", "-q"}));
  ASSERT_TRUE(tool_ok("pano-rebin", {d + "/bake", "-o", d + "/tiles", "-q"}));
  ASSERT_TRUE(tool_ok("pano-fit", {d + "/tiles", "-o", d + "/fit-sh", "-k", "16", "-q"}));
  ASSERT_TRUE(tool_ok("pano-fit", {d + "/tiles", "-o", d + "/fit-cpca", "--basis", "cpca",
                                   "--clusters", "24", "--terms", "4", "-q"}));
  for (const char* b : {"sh", "cpca"}) {
    const std::string s(b);
    ASSERT_TRUE(tool_ok("pano-pack", {d + "/fit-" + s, "-o", d + "/pack-" + s, "-q"}));
    ASSERT_TRUE(tool_ok("pano-relight", {d + "/pack-" + s, "--compare", d + "/bake/heldout",
                                         "--out", d + "/rel-" + s, "-q"}));
  }
  const double sh = mean_srgb_psnr(d + "/rel-sh/compare.json");
  const double cp = mean_srgb_psnr(d + "/rel-cpca/compare.json");
  const uint64_t sh_bytes = read_json_file(d + "/pack-sh/pack.json")["size_on_disk"];
  const uint64_t cp_bytes = read_json_file(d + "/pack-cpca/pack.json")["size_on_disk"];
  std::printf(
      "hard shadows: sh k=16 u8 %.2f dB at %llu bytes, cpca 24x4 u8 %.2f dB at %llu "
      "bytes\n",
      sh, (unsigned long long)sh_bytes, cp, (unsigned long long)cp_bytes);
  EXPECT_LE(cp_bytes, sh_bytes);
  EXPECT_GE(cp - sh, 2.0);
}

// Bad input: exit 2 naming the file, and nothing written.
TEST(Cpca, BadInputIsRefusedNamingTheFile) {
  const std::string d = sphere_tiles();
  ASSERT_TRUE(tool_ok("pano-fit", {d + "/tiles", "-o", d + "/bad-fit", "--basis", "cpca",
                                   "--clusters", "8", "--terms", "2", "-q"}));
  ASSERT_TRUE(tool_ok("pano-pack", {d + "/bad-fit", "-o", d + "/bad-pack", "-q"}));
  auto refused = [&](const std::string& tool, const std::vector<std::string>& args, int code,
                     const std::string& names, const std::string& out) {
    test::RunResult r = test::run_tool(tool, args);
    EXPECT_EQ(r.exit_code, code) << tool << ": " << r.err;
    EXPECT_NE(r.err.find(names), std::string::npos) << r.err;
    if (!out.empty()) {
      EXPECT_FALSE(fs::exists(out)) << out << " was written";
    }
  };
  // Terms or clusters out of range: usage (exit 1).
  refused("pano-fit", {d + "/tiles", "-o", d + "/x1", "--basis", "cpca", "--terms", "0"}, 1,
          "--terms", d + "/x1");
  refused("pano-fit", {d + "/tiles", "-o", d + "/x2", "--basis", "cpca", "--clusters", "0"}, 1,
          "--clusters", d + "/x2");
  refused("pano-fit", {d + "/tiles", "-o", d + "/x3", "--basis", "cpca", "--terms", "600"}, 1,
          "--terms", d + "/x3");
  refused("pano-fit", {d + "/tiles", "-o", d + "/x4", "--basis", "pca"}, 1, "pca", d + "/x4");
  // A missing basis file.
  fs::copy(d + "/bad-fit", d + "/no-bases", fs::copy_options::recursive);
  fs::remove(d + "/no-bases/bases.exr");
  refused("pano-pack", {d + "/no-bases", "-o", d + "/x5"}, 3, "bases.exr", d + "/x5/pack.json");
  refused("pano-relight", {d + "/no-bases", "--compare", d + "/bake/heldout", "--out", d + "/x6"},
          3, "bases.exr", d + "/x6/relight.json");
  // Bases from another fit (another bake: its stamp differs).
  fs::copy(d + "/bad-fit", d + "/mixed", fs::copy_options::recursive);
  {
    Image b = read_image(d + "/mixed/bases.exr");
    b.meta["bake_hash"] = "ffffffffffffffff";
    write_image(d + "/mixed/bases.exr", b, WriteOptions{PixelType::Float});
  }
  refused("pano-pack", {d + "/mixed", "-o", d + "/x7"}, 2, "bases.exr", d + "/x7/pack.json");
  // A cluster id out of range.
  fs::copy(d + "/bad-fit", d + "/bad-id", fs::copy_options::recursive);
  {
    Image px = read_image(d + "/bad-id/cpca.exr");
    px.data[px.channel_index("cluster")] = 8.0f;  // pixel (0, 0), 8 clusters: ids 0..7
    write_image(d + "/bad-id/cpca.exr", px, WriteOptions{PixelType::Float});
  }
  refused("pano-pack", {d + "/bad-id", "-o", d + "/x8"}, 2, "cpca.exr", d + "/x8/pack.json");
  // Terms in fit.json that disagree with cpca.exr's channels.
  fs::copy(d + "/bad-fit", d + "/bad-terms", fs::copy_options::recursive);
  {
    json fj = read_json_file(d + "/bad-terms/fit.json");
    fj["terms"] = 3;
    write_json_file(d + "/bad-terms/fit.json", fj);
  }
  refused("pano-relight", {d + "/bad-terms", "--compare", d + "/bake/heldout", "--out", d + "/x9"},
          2, "cpca.exr", d + "/x9/relight.json");
  // A pack whose basis the reader does not know.
  fs::copy(d + "/bad-pack", d + "/alien", fs::copy_options::recursive);
  {
    json pj = read_json_file(d + "/alien/pack.json");
    pj["basis"] = "wavelet";
    write_json_file(d + "/alien/pack.json", pj);
  }
  refused("pano-relight", {d + "/alien", "--compare", d + "/bake/heldout", "--out", d + "/x10"}, 2,
          "pack.json", d + "/x10/relight.json");
  // A cpca pack's cluster ids out of range (PNG edited): named.
  fs::copy(d + "/bad-pack", d + "/alien-id", fs::copy_options::recursive);
  {
    std::vector<uint16_t> ids = read_png_raw(d + "/alien-id/cluster.png", 96, 48, 1, 8);
    ids[5] = 200;
    write_png_raw(d + "/alien-id/cluster.png", 96, 48, 1, 8, ids, 9);
    json pj = read_json_file(d + "/alien-id/pack.json");  // keep the hashes consistent
    for (auto& f : pj["files"])
      if (f["name"] == "cluster.png") f["hash"] = hash_file(d + "/alien-id/cluster.png");
    write_json_file(d + "/alien-id/pack.json", pj);
  }
  refused("pano-relight", {d + "/alien-id", "--compare", d + "/bake/heldout", "--out", d + "/x11"},
          2, "cluster.png", d + "/x11/relight.json");
}

// The same sphere on a Fibonacci grid (512 lights, as many as latlong:16x32): the functions
// interpolated by the planar barycentric rule, fit and u8 pack within the same tolerance as on
// the lat-long grid (measured 0.0097 / 0.0111).
TEST(Cpca, FibonacciGridMatchesClosedForm) {
  const std::string d = sphere_tiles();
  const std::string g = test::temp_dir("cpca-fib");
  ASSERT_TRUE(tool_ok("pano-bake",
                      {d + "/sphere.gltf", "-o", g + "/bake", "--mapping", "equirect", "--size",
                       "96x48", "--grid", "fibonacci:512", "--eye", "0,0,1.8", "-q"}));
  ASSERT_TRUE(tool_ok("pano-rebin", {g + "/bake", "-o", g + "/tiles", "-q"}));
  ASSERT_TRUE(tool_ok("pano-fit", {g + "/tiles", "-o", g + "/fit", "--basis", "cpca", "--clusters",
                                   "16", "--terms", "3", "-q"}));
  ASSERT_TRUE(tool_ok("pano-pack", {g + "/fit", "-o", g + "/pack", "--format", "u8", "-q"}));
  const double fit = lambert_error(*load_model(g + "/fit"), g + "/bake", test::off_grid_lights());
  const double pack = lambert_error(*load_model(g + "/pack"), g + "/bake", test::off_grid_lights());
  std::printf("Lambertian sphere on fibonacci:512, relative RMS: cpca fit %.4f, u8 pack %.4f\n",
              fit, pack);
  EXPECT_LT(fit, 0.02);
  EXPECT_LT(pack, 0.02);
  EXPECT_EQ(read_json_file(g + "/fit/fit.json")["grid"]["spec"], "fibonacci:512");
}

// pano-ycube --model: one half cube-map per cluster (channels B0..Bt) and cpca_cubes.json
// listing them with their hashes, for a fit and a pack; an SH fit, the SH-only options and a bad
// size are refused.
TEST(Cpca, CubeMapsOfTheFunctions) {
  const std::string d = sphere_tiles();
  const std::string g = test::temp_dir("cpca-cubes");
  ASSERT_TRUE(tool_ok("pano-fit", {d + "/tiles", "-o", g + "/fit", "--basis", "cpca", "--clusters",
                                   "6", "--terms", "2", "-q"}));
  ASSERT_TRUE(tool_ok("pano-pack", {g + "/fit", "-o", g + "/pack", "--format", "u8", "-q"}));
  for (const char* m : {"fit", "pack"}) {
    SCOPED_TRACE(m);
    const std::string out = g + "/cubes-" + m;
    ASSERT_TRUE(tool_ok("pano-ycube", {"--model", g + "/" + m, "-o", out, "--size", "8", "-q"}));
    const json j = read_json_file(out + "/cpca_cubes.json");
    EXPECT_EQ(j["basis"], "cpca");
    EXPECT_EQ(j["clusters"], 6);
    EXPECT_EQ(j["terms"], 2);
    ASSERT_EQ(j["files"].size(), 6u);
    uint64_t total = 0;
    for (const auto& f : j["files"]) {
      const std::string path = out + "/" + f["name"].get<std::string>();
      EXPECT_EQ(hash_file(path), f["hash"]) << path;
      total += f["bytes"].get<uint64_t>();
    }
    EXPECT_EQ(j["size_on_disk"], total);
    const Image c = read_image(out + "/c0005.exr");
    EXPECT_EQ(c.width, 8);
    EXPECT_EQ(c.height, 48);
    EXPECT_EQ(c.channels, (std::vector<std::string>{"B0", "B1", "B2"}));
  }
  auto refused = [&](const std::vector<std::string>& args, int code, const std::string& names) {
    test::RunResult r = test::run_tool("pano-ycube", args);
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_NE(r.err.find(names), std::string::npos) << r.err;
  };
  ASSERT_TRUE(
      tool_ok("pano-fit", {d + "/tiles", "-o", g + "/sh", "--basis", "sh", "-k", "4", "-q"}));
  refused({"--model", g + "/sh", "-o", g + "/x1"}, 2, "fit.json");
  EXPECT_FALSE(fs::exists(g + "/x1/cpca_cubes.json"));
  refused({"--model", g + "/fit", "-o", g + "/x2", "-k", "9"}, 1, "-k");
  refused({"--model", g + "/fit", "-o", g + "/x3", "--size", "1"}, 1, "--size");
}
