// The vis basis (direct_vis.hpp) through the tools: at a grid light its direct light is the
// bake's (visibility bits and BRDF, a glossy sphere casting a hard shadow), the Lambertian
// sphere's closed form at off-grid directional, point and environment lights, a hard-shadow
// scene where it must beat SH k = 16 at no more bytes, the bounces of its indirect model, the
// same bytes at any thread count, and bad input.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "lambert.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/lightgrid.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/relight/model.hpp"
#include "testutil.hpp"

using namespace pano;
using pano::test::lambert_error;
using pano::test::mean_srgb_psnr;
using pano::test::tool_ok;
namespace fs = std::filesystem;

namespace {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
}

// Six off-grid suns over the sphere-plane scene (as test_cpca.cpp's hard-shadow test).
const char* kSuns = R"({"lights": [)"
                    R"({"type": "directional", "direction": [0.3, 0.9, 0.2]},)"
                    R"({"type": "directional", "direction": [-0.5, 0.7, 0.4]},)"
                    R"({"type": "directional", "direction": [0.6, 0.6, -0.5]},)"
                    R"({"type": "directional", "direction": [-0.1, 0.8, -0.6]},)"
                    R"({"type": "directional", "direction": [0.75, 0.45, 0.3]},)"
                    R"({"type": "directional", "direction": [-0.7, 0.5, -0.3]}]})";

// A Lambertian sphere seen from outside (direct light only) on latlong:16x32, fitted as vis.
const std::string& sphere() {
  static const std::string d = [] {
    std::string dir = test::temp_dir("vis-sphere");
    EXPECT_TRUE(tool_ok("pano-scenegen", {"sphere", "-o", dir + "/sphere.gltf", "--lambert",
                                          "--albedo", "0.8,0.5,0.25"}));
    EXPECT_TRUE(tool_ok(
        "pano-bake", {dir + "/sphere.gltf", "-o", dir + "/bake", "--mapping", "equirect", "--size",
                      "96x48", "--grid", "latlong:16x32", "--eye", "0,0,1.8", "--no-ref", "-q"}));
    EXPECT_TRUE(tool_ok("pano-fit", {dir + "/bake", "-o", dir + "/fit", "--basis", "vis", "-q"}));
    EXPECT_TRUE(tool_ok("pano-pack", {dir + "/fit", "-o", dir + "/pack", "--format", "u8", "-q"}));
    return dir;
  }();
  return d;
}

}  // namespace

// At every grid light the vis fit's relight is the bake's reference panorama: the same lit
// test, the same BRDF (a glossy, slightly metallic sphere and a rough plane, the sphere's shadow
// on the plane), only rounded to half as ref/ stores it. Tolerance: half's rounding, 2^-11
// relative (+1e-7 absolute). The same holds for a fit of a coarser bake (latlong:8x16) whose
// visibility is traced on the finer grid (--vis-grid latlong:16x32): the fit traces its own rays.
TEST(Vis, GridLightsAreTheBakesDirectLight) {
  const std::string d = test::temp_dir("vis-grid-lights");
  ASSERT_TRUE(tool_ok("pano-scenegen", {"sphere-plane", "-o", d + "/scene.gltf", "--plane-size",
                                        "8", "--center", "0,1.2,0", "--roughness", "0.3",
                                        "--metallic", "0.4", "--albedo", "0.9,0.6,0.3"}));
  const std::vector<std::string> bake = {"--mapping", "equirect",  "--size", "64x32",
                                         "--eye",     "0,3.2,2.5", "-q"};
  auto bake_args = [&](const std::string& out, const std::string& grid, bool ref) {
    std::vector<std::string> a = {d + "/scene.gltf", "-o", out, "--grid", grid};
    a.insert(a.end(), bake.begin(), bake.end());
    if (!ref) a.push_back("--no-ref");
    return a;
  };
  ASSERT_TRUE(tool_ok("pano-bake", bake_args(d + "/bake", "latlong:16x32", true)));
  ASSERT_TRUE(tool_ok("pano-bake", bake_args(d + "/bake8", "latlong:8x16", false)));
  ASSERT_TRUE(tool_ok("pano-fit", {d + "/bake", "-o", d + "/fit", "--basis", "vis", "-q"}));
  ASSERT_TRUE(tool_ok("pano-fit", {d + "/bake8", "-o", d + "/fit8", "--basis", "vis", "--vis-grid",
                                   "latlong:16x32", "-q"}));
  const LightGrid g = make_grid("latlong:16x32");
  for (const char* f : {"fit", "fit8"}) {
    const auto m = load_model(d + "/" + f);
    EXPECT_EQ(m->basis(), Basis::Vis);
    double worst = 0;
    size_t lit = 0;
    for (size_t l = 0; l < g.size(); ++l) {
      Light light;
      light.direction = g.dirs[l];
      RelightAccum acc(m->width, m->height);
      m->add_directional(light, acc);
      const Image got = acc.to_image({}, false);
      const Image ref = read_image(fmt::format("{}/bake/ref/{:04d}.exr", d, l));
      for (int y = 0; y < m->height; ++y)
        for (int x = 0; x < m->width; ++x)
          for (int c = 0; c < 3; ++c) {
            const double r = ref.px(x, y)[c], v = got.px(x, y)[c];
            worst = std::max(worst, std::abs(v - r) / (std::abs(r) * std::ldexp(1.0, -11) + 1e-7));
            lit += r > 0 ? 1 : 0;
          }
    }
    std::printf("%s at the 512 grid lights: worst error %.3f of half's rounding, %zu lit values\n",
                f, worst, lit);
    EXPECT_GT(lit, size_t(100000));
    EXPECT_LE(worst, 1.0) << f;
    json fj = read_json_file(d + "/" + f + "/fit.json");
    EXPECT_EQ(fj["basis"], "vis");
    EXPECT_TRUE(fj["indirect"].is_null());  // no bounces: no indirect model
    EXPECT_EQ(fj["grid"]["spec"], "latlong:16x32");
  }
}

// Relative RMS error against a·max(0, N·L) at 5 off-grid lights. The vis model relights what the
// bake would (previous test); what is left is the bake's own departure from the smooth closed
// form at the terminator of the tessellated sphere (pixels with N·L > 0 but N_g·L ≤ 0, or
// shadowed by their neighbouring facets) and the u8 pack's quantisation (normals oct16, base
// colour sRGB 8-bit). Measured: fit 1.97e-3, u8 pack 4.19e-3 (cpca 16x3: 0.012, SH k = 16:
// 0.059, test_cpca.cpp).
TEST(Vis, LambertianSphereMatchesClosedForm) {
  const std::string d = sphere();
  const double fit = lambert_error(*load_model(d + "/fit"), d + "/bake", test::off_grid_lights());
  const double pack = lambert_error(*load_model(d + "/pack"), d + "/bake", test::off_grid_lights());
  std::printf("Lambertian sphere, relative RMS vs a max(0, N.L): vis fit %.2e, u8 pack %.2e\n", fit,
              pack);
  EXPECT_LT(fit, 3e-3);
  EXPECT_LT(pack, 6e-3);
  EXPECT_EQ(model_basis(d + "/pack"), Basis::Vis);
}

// A point light outside the sphere: a·max(0, N·L(p))/|S − P|² at every hit pixel (relative RMS
// below 1e-5 for the fit, measured 5.1e-8); a uniform white environment of radiance 1:
// (1/π)∫ a max(0, N·ω) dω = a, to the quadrature of the 16x32 grid (within 1.5%, measured 0.82%
// at the worst pixel).
TEST(Vis, PointRectAndEnvironmentLightsMatchClosedForms) {
  const std::string d = sphere();
  // A point light, and a 0.6 x 0.4 rect light at the same place facing the sphere (lights.hpp).
  const std::string list = R"({"lights": [
      {"type": "point", "position": [0.5, 1.5, 3.0], "intensity": 9},
      {"type": "rect", "position": [0.5, 1.5, 3.0], "u": [0.6, 0, 0], "v": [0, -0.4, 0.2],
       "intensity": 9}]})";
  write_text(d + "/point.json", list);
  const std::vector<Light> lights = parse_lights(nlohmann::ordered_json::parse(list), "point.json");
  ASSERT_TRUE(tool_ok("pano-relight", {d + "/fit", "--lights", d + "/point.json", "-o",
                                       d + "/rel-point", "--point-model", "seed", "-q"}));
  {
    Image env(16, 8, {"R", "G", "B"});
    std::fill(env.data.begin(), env.data.end(), 1.0f);
    write_image(d + "/white.exr", env, WriteOptions{});
  }
  ASSERT_TRUE(
      tool_ok("pano-relight", {d + "/fit", "--env", d + "/white.exr", "-o", d + "/rel-env", "-q"}));
  const Image pts = read_image(d + "/bake/points.exr"), nrm = read_image(d + "/bake/normals.exr"),
              alb = read_image(d + "/bake/albedo.exr");
  const Image en = read_image(d + "/rel-env/env.exr");
  const int ia = pts.channel_index("A"),
            ip[3] = {pts.channel_index("P.X"), pts.channel_index("P.Y"), pts.channel_index("P.Z")},
            in[3] = {nrm.channel_index("N.X"), nrm.channel_index("N.Y"), nrm.channel_index("N.Z")};
  for (size_t li = 0; li < lights.size(); ++li) {
    const Light& L = lights[li];
    const Image pl = read_image(d + "/rel-point/000" + std::to_string(li) + ".exr");
    double e2 = 0, t2 = 0, worst_env = 0;
    for (int y = 0; y < pts.height; ++y)
      for (int x = 0; x < pts.width; ++x) {
        if (pts.px(x, y)[ia] != 1.0f) continue;
        const glm::dvec3 P(pts.px(x, y)[ip[0]], pts.px(x, y)[ip[1]], pts.px(x, y)[ip[2]]);
        const glm::dvec3 N(nrm.px(x, y)[in[0]], nrm.px(x, y)[in[1]], nrm.px(x, y)[in[2]]);
        const glm::dvec3 to = L.position - P;
        const double c =
            std::max(0.0, glm::dot(N, glm::normalize(to))) * L.scale_toward(to, glm::length(to));
        for (int ch = 0; ch < 3; ++ch) {
          const double a = alb.px(x, y)[ch], v = pl.px(x, y)[ch];
          e2 += (v - a * c) * (v - a * c);
          t2 += a * c * a * c;
          worst_env = std::max(worst_env, std::abs(en.px(x, y)[ch] / a - 1.0));
        }
      }
    std::printf("sphere: %s light relative RMS %.2e; uniform environment worst %.4f\n",
                L.rect ? "rect" : "point", std::sqrt(e2 / t2), worst_env);
    EXPECT_GT(t2, 0.0);
    EXPECT_LT(std::sqrt(e2 / t2), 1e-5);
    EXPECT_LT(worst_env, 0.015);
  }
}

// Hard shadows (test_cpca.cpp's scene and suns): vis u8 must beat SH k = 16 u8 by ≥ 4 dB mean
// sRGB PSNR at no more bytes on disk (measured: SH 19.26 dB at 28.8 kB, vis 23.95 dB at 10.9 kB;
// cpca 24x4 22.26 dB at 27.2 kB). Its limit is the grid's: the sphere's shadow at an off-grid sun
// is the blend of its four neighbouring grid suns' shadows, 11.25° apart.
TEST(Vis, BeatsShOnHardShadowsAtEqualBytes) {
  const std::string d = test::temp_dir("vis-shadow");
  write_text(d + "/lights.json", kSuns);
  ASSERT_TRUE(
      tool_ok("pano-scenegen", {"sphere-plane", "-o", d + "/scene.gltf", "--plane-size", "8",
                                "--center", "0,1.2,0", "--plane-lambert", "--lambert"}));
  ASSERT_TRUE(tool_ok("pano-bake", {d + "/scene.gltf", "-o", d + "/bake", "--mapping", "equirect",
                                    "--size", "128x64", "--grid", "latlong:16x32", "--eye",
                                    "0,3.2,2.5", "--lights", d + "/lights.json", "-q"}));
  ASSERT_TRUE(tool_ok("pano-rebin", {d + "/bake", "-o", d + "/tiles", "-q"}));
  ASSERT_TRUE(tool_ok("pano-fit", {d + "/tiles", "-o", d + "/fit-sh", "-k", "16", "-q"}));
  ASSERT_TRUE(tool_ok("pano-fit", {d + "/bake", "-o", d + "/fit-vis", "--basis", "vis", "-q"}));
  for (const char* b : {"sh", "vis"}) {
    const std::string s(b);
    ASSERT_TRUE(tool_ok("pano-pack", {d + "/fit-" + s, "-o", d + "/pack-" + s, "-q"}));
    ASSERT_TRUE(tool_ok("pano-relight", {d + "/pack-" + s, "--compare", d + "/bake/heldout", "-o",
                                         d + "/rel-" + s, "-q"}));
  }
  const double sh = mean_srgb_psnr(d + "/rel-sh/compare.json");
  const double vis = mean_srgb_psnr(d + "/rel-vis/compare.json");
  const uint64_t sh_bytes = read_json_file(d + "/pack-sh/pack.json")["size_on_disk"];
  const uint64_t vis_bytes = read_json_file(d + "/pack-vis/pack.json")["size_on_disk"];
  std::printf("hard shadows: sh k=16 u8 %.2f dB at %llu bytes, vis u8 %.2f dB at %llu bytes\n", sh,
              (unsigned long long)sh_bytes, vis, (unsigned long long)vis_bytes);
  EXPECT_LE(vis_bytes, sh_bytes);
  EXPECT_GE(vis - sh, 4.0);
}

// With bounces: the sphere over the plane, one bounce (the plane lights the sphere's underside
// and the sphere the plane). Two bakes, without and with the bounce, share the visibility bits
// (the lit test knows no bounces), so the two vis models differ by the indirect model (16
// clusters x 2 terms on latlong:8x16 here) alone: at the 6 off-grid suns, relit(1) − relit(0)
// against truth(1) − truth(0) within 10% relative RMS (measured 7.9%), where the bounces are 3.2%
// of the truth's RMS.
TEST(Vis, IndirectModelCarriesTheBounces) {
  const std::string d = test::temp_dir("vis-bounces");
  write_text(d + "/lights.json", kSuns);
  ASSERT_TRUE(
      tool_ok("pano-scenegen", {"sphere-plane", "-o", d + "/scene.gltf", "--plane-size", "8",
                                "--center", "0,1.2,0", "--plane-lambert", "--lambert"}));
  for (const char* b : {"0", "1"}) {
    const std::string s(b);
    ASSERT_TRUE(tool_ok(
        "pano-bake", {d + "/scene.gltf", "-o", d + "/bake" + s, "--mapping", "equirect", "--size",
                      "128x64", "--grid", "latlong:16x32", "--eye", "0,3.2,2.5", "--lights",
                      d + "/lights.json", "--bounces", s, "--gi-cache", "4096", "--no-ref", "-q"}));
    ASSERT_TRUE(tool_ok("pano-fit", {d + "/bake" + s, "-o", d + "/fit" + s, "--basis", "vis",
                                     "--indirect-grid", "latlong:8x16", "--clusters", "16", "-q"}));
  }
  EXPECT_EQ(read_file(d + "/fit0/direct.bin").size() > 0, true);
  json fj = read_json_file(d + "/fit1/fit.json");
  EXPECT_EQ(fj["indirect"], "indirect");
  EXPECT_EQ(fj["indirect_grid"], "latlong:8x16");
  EXPECT_EQ(fj["clusters"], 16);
  const auto m0 = load_model(d + "/fit0"), m1 = load_model(d + "/fit1");
  const json lights = read_json_file(d + "/lights.json")["lights"];
  double e2 = 0, i2 = 0, t2 = 0;
  for (size_t l = 0; l < lights.size(); ++l) {
    Light light;
    const auto& v = lights[l]["direction"];
    light.direction =
        glm::normalize(glm::dvec3(v[0].get<double>(), v[1].get<double>(), v[2].get<double>()));
    RelightAccum a0(m0->width, m0->height), a1(m1->width, m1->height);
    m0->add_directional(light, a0);
    m1->add_directional(light, a1);
    const Image r0 = a0.to_image({}, false), r1 = a1.to_image({}, false);
    const Image t0 = read_image(fmt::format("{}/bake0/heldout/{:04d}.exr", d, l)),
                t1 = read_image(fmt::format("{}/bake1/heldout/{:04d}.exr", d, l));
    for (int y = 0; y < r1.height; ++y)
      for (int x = 0; x < r1.width; ++x)
        for (int c = 0; c < 3; ++c) {
          const double want = double(t1.px(x, y)[c]) - t0.px(x, y)[c];
          const double got = double(r1.px(x, y)[c]) - r0.px(x, y)[c];
          e2 += (got - want) * (got - want);
          i2 += want * want;
          t2 += double(t1.px(x, y)[c]) * t1.px(x, y)[c];
        }
  }
  std::printf(
      "one bounce: the indirect model's relative RMS error %.4f; the bounces are %.4f of "
      "the truth's RMS\n",
      std::sqrt(e2 / i2), std::sqrt(i2 / t2));
  EXPECT_LT(std::sqrt(e2 / i2), 0.1);
  EXPECT_GT(std::sqrt(i2 / t2), 0.01);  // the bounces are there to be carried
}

TEST(Vis, SameBytesAtAnyThreadCount) {
  const std::string d = sphere();
  for (const char* t : {"1", "2"})
    ASSERT_TRUE(tool_ok("pano-fit", {d + "/bake", "-o", d + "/fit-t" + std::string(t), "--basis",
                                     "vis", "--threads", t, "-q"}));
  for (const char* f : {"fit.json", "direct.bin"})
    EXPECT_EQ(read_file(d + "/fit-t1/" + f), read_file(d + "/fit-t2/" + f)) << f;
}

// Bad input: exit 2 naming the file (usage: exit 1), nothing written.
TEST(Vis, BadInputIsRefused) {
  const std::string d = sphere();
  auto refused = [&](const std::string& tool, const std::vector<std::string>& args, int code,
                     const std::string& names, const std::string& out) {
    test::RunResult r = test::run_tool(tool, args);
    EXPECT_EQ(r.exit_code, code) << tool << ": " << r.err;
    EXPECT_NE(r.err.find(names), std::string::npos) << r.err;
    if (!out.empty()) {
      EXPECT_FALSE(fs::exists(out)) << out << " was written";
    }
  };
  // Not a bake folder: a fit folder given to the fit.
  refused("pano-fit", {d + "/fit", "-o", d + "/x1", "--basis", "vis"}, 2, "not a bake folder",
          d + "/x1/fit.json");
  // A pack whose direct.bin is missing, truncated, or another bake's.
  auto copy_pack = [&](const std::string& name) {
    const std::string p = d + "/" + name;
    fs::remove_all(p);
    fs::copy(d + "/pack", p, fs::copy_options::recursive);
    return p;
  };
  refused("pano-fit", {d + "/bake", "-o", d + "/x2", "--basis", "vis", "--vis-grid", "latlong:0x4"},
          1, "--vis-grid", d + "/x2");
  write_text(d + "/one.json", R"({"lights": [{"type": "directional", "direction": [0, 0, 1]}]})");
  const std::string p1 = copy_pack("bad-missing");
  fs::remove(p1 + "/direct.bin");
  refused("pano-relight", {p1, "--lights", d + "/one.json", "-o", d + "/x3"}, 2, "direct.bin",
          d + "/x3/relight.json");
  // A fit without it.
  const std::string f1 = d + "/bad-fit-missing";
  fs::remove_all(f1);
  fs::copy(d + "/fit", f1, fs::copy_options::recursive);
  fs::remove(f1 + "/direct.bin");
  refused("pano-relight", {f1, "--lights", d + "/one.json", "-o", d + "/x3b"}, 2, "direct.bin",
          d + "/x3b/relight.json");
  const std::string p2 = copy_pack("bad-truncated");
  fs::resize_file(p2 + "/direct.bin", fs::file_size(p2 + "/direct.bin") / 2);
  refused("pano-relight", {p2, "--lights", d + "/one.json", "-o", d + "/x4"}, 2, "direct.bin",
          d + "/x4/relight.json");
  const std::string other = test::temp_dir("vis-other");
  ASSERT_TRUE(tool_ok("pano-scenegen", {"sphere", "-o", other + "/s.gltf", "--albedo", "0.3"}));
  ASSERT_TRUE(tool_ok("pano-bake",
                      {other + "/s.gltf", "-o", other + "/bake", "--mapping", "equirect", "--size",
                       "96x48", "--grid", "latlong:16x32", "--eye", "0,0,1.8", "--no-ref", "-q"}));
  ASSERT_TRUE(tool_ok("pano-fit", {other + "/bake", "-o", other + "/fit", "--basis", "vis", "-q"}));
  const std::string p3 = copy_pack("bad-other-bake");
  fs::copy_file(other + "/fit/direct.bin", p3 + "/direct.bin",
                fs::copy_options::overwrite_existing);
  refused("pano-relight", {p3, "--lights", d + "/one.json", "-o", d + "/x5"}, 2, "direct.bin",
          d + "/x5/relight.json");  // its hash is not the one pack.json records
  // A fit holding it: the bake's hash in direct.bin is not the fit's.
  const std::string f3 = d + "/bad-fit-other";
  fs::remove_all(f3);
  fs::copy(d + "/fit", f3, fs::copy_options::recursive);
  fs::copy_file(other + "/fit/direct.bin", f3 + "/direct.bin",
                fs::copy_options::overwrite_existing);
  refused("pano-relight", {f3, "--lights", d + "/one.json", "-o", d + "/x5b"}, 2, "from bake",
          d + "/x5b/relight.json");
  // The pack of that direct.bin: pano-pack checks it before writing anything.
  const std::string f4 = d + "/bad-fit";
  fs::remove_all(f4);
  fs::copy(d + "/fit", f4, fs::copy_options::recursive);
  fs::copy_file(other + "/fit/direct.bin", f4 + "/direct.bin",
                fs::copy_options::overwrite_existing);
  refused("pano-pack", {f4, "-o", d + "/x6"}, 2, "direct.bin", d + "/x6/pack.json");
  // An unknown basis in pack.json (pano-glview's refusal of vis: test_gl_vis.cpp).
  const std::string p5 = copy_pack("bad-basis");
  json pj = read_json_file(p5 + "/pack.json");
  pj["basis"] = "visx";
  write_json_file(p5 + "/pack.json", pj);
  refused("pano-relight", {p5, "--lights", d + "/one.json", "-o", d + "/x7"}, 2, "visx",
          d + "/x7/relight.json");
}
