// The GL relighter's CPCA path (gl/cpca_gl.hpp) against the CPU relighter of the same model
// (make_model(CpcaModel), cpca_relight.cpp), within verify.hpp's cpca tolerance: directional
// lights on and between grid lights, at and near both poles and on both sides of the φ = 0
// seam, both directional variants, both function layouts (the packed one forced by a lower
// layer limit), point lights (falloffs, a spot with a range), a hemi-latlong grid; and the
// CLI: pano-glview --verify on a CPCA fit and its u8/u16/half packs against pano-relight.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <glm/geometric.hpp>
#include <numbers>

#include "gl_cpca_synthetic.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/gl/context.hpp"
#include "panorelight/gl/cpca_gl.hpp"
#include "panorelight/gl/relighter.hpp"
#include "panorelight/gl/verify.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/relight/model.hpp"
#include "panorelight/relight/relight.hpp"
#include "testutil.hpp"

using namespace pano;
namespace fs = std::filesystem;

namespace {

Image cpu_relight(const gltest::SyntheticCpca& s, const Light& L) {
  std::unique_ptr<RelightModel> m = make_model(s.model);
  RelightAccum acc(s.model.width, s.model.height);
  if (L.type == LightType::Point)
    m->add_point(block_points(s.points, "points"), L, acc);
  else
    m->add_directional(L, acc);
  return acc.to_image(m->emissive, false);
}

Light directional(glm::dvec3 d, double intensity = 1) {
  Light l;
  l.direction = glm::normalize(d);
  l.intensity = intensity;
  return l;
}

// On latlong:8x16 (grid_interp.hpp: ring j at θ = (j+½)π/8, light i at φ = (i+½)·2π/16 — the
// grid's own directions are lightgrid.hpp's).
std::vector<Light> directional_lights(const LightGrid& g) {
  std::vector<Light> ls;
  ls.push_back(directional(g.dirs[3 * g.n_phi + 5]));  // on a grid light
  ls.back().color = {1.0, 0.7, 0.4};
  ls.push_back(directional({0.3, 0.5, 0.8}, 1.5));  // between grid lights
  ls.push_back(directional({0.0, 0.0, 1.0}));       // at the +Z pole (φ = 0 by atan2)
  ls.push_back(directional({0.01, -0.02, 1.0}));    // near the +Z pole, beyond ring 0
  ls.push_back(directional({-0.03, 0.01, -1.0}));   // near the −Z pole
  ls.push_back(directional({1.0, -0.01, 0.2}));     // φ just below 2π: across the seam
  ls.push_back(directional({1.0, 0.01, -0.2}));     // φ just above 0
  ls.push_back(directional({1.0, 0.0, 0.1}));       // φ = 0 exactly
  return ls;
}

std::vector<Light> point_lights() {
  std::vector<Light> ls(3);
  ls[0].type = LightType::Point;
  ls[0].position = {0.5, 1.0, -0.5};
  ls[0].intensity = 4;
  ls[1].type = LightType::Point;
  ls[1].position = {-1.0, 0.2, 0.7};
  ls[1].falloff = Falloff::Inverse;
  ls[1].color = {0.2, 1.0, 0.5};
  ls[2] = ls[0];
  ls[2].spot = true;
  ls[2].cone.axis = glm::normalize(-ls[2].position);
  ls[2].cone.inner = 0.2;
  ls[2].cone.outer = 0.9;
  ls[2].range = 3.0;
  Light rect = ls[0];  // a 0.5 x 0.3 rect facing −y (lights.hpp)
  rect.rect = true;
  rect.rect_u = {0.5, 0.0, 0.0};
  rect.rect_v = {0.0, 0.0, 0.3};
  ls.push_back(rect);
  return ls;
}

const char* name(const Light& L) {
  return L.type == LightType::Point ? "point" : "directional";
}

// Renders every light on the given options and checks the stated tolerance; returns the worst
// error/peak seen.
double check_all(const gltest::SyntheticCpca& s, const gl::CpcaGlOptions& o,
                 const std::vector<Light>& lights, bool expect_packed) {
  gl::RelightInputs in;
  in.cpca = &s.model;
  in.points = &s.points;
  in.cpca_options = o;
  gl::Relighter r(in);
  EXPECT_EQ(r.basis(), Basis::Cpca);
  EXPECT_TRUE(r.has_path(gl::RenderPath::Modern));
  EXPECT_FALSE(r.has_path(gl::RenderPath::Seed));
  EXPECT_EQ(r.cpca()->layout().packed, expect_packed);
  double worst = 0;
  for (const Light& L : lights) {
    r.render(gl::RenderPath::Modern, L);
    Image frame = r.read_frame();
    Image ref = cpu_relight(s, L);
    const double peak = gl::image_peak(ref);
    EXPECT_GT(peak, 0.05);
    const bool filters = r.cpca()->filters(L);
    const double tol = gl::cpca_frame_tolerance(s.model, L, peak, filters, &s.points);
    gl::FrameCheck c = gl::compare_frame(frame, ref, tol, "cpu");
    EXPECT_TRUE(c.ok) << name(L) << " (" << L.direction.x << ", " << L.direction.y << ", "
                      << L.direction.z << "): max error " << c.max_error << " > tol " << tol
                      << " at " << c.x << "," << c.y << " GL " << c.gl_value << " CPU "
                      << c.ref_value;
    if (!filters) {
      EXPECT_DOUBLE_EQ(tol, 1e-3 * peak);
    }
    // A meaningful bound: a wrong filtering rule (half-texel offset, seam, pole rows) moves
    // values by a good part of the functions' range, far above this.
    EXPECT_LT(tol, 0.05 * peak);
    worst = std::max(worst, c.max_error / peak);
    std::printf("%s %s %s: max error %.2e of peak %.3g, tolerance %.2e of peak\n",
                gl::cpca_directional_name(o.directional).c_str(),
                expect_packed ? "packed" : "single", name(L), c.max_error / peak, peak, tol / peak);
  }
  return worst;
}

}  // namespace

TEST(GlCpca, DirectionalBothVariantsBothLayouts) {
  gl::HeadlessContext ctx;
  const auto s = gltest::make_synthetic_cpca(64, 32, "latlong:8x16", 3, 2);
  for (gl::CpcaDirectional d : {gl::CpcaDirectional::Buffer, gl::CpcaDirectional::Lookup}) {
    gl::CpcaGlOptions o;
    o.directional = d;
    check_all(s, o, directional_lights(s.model.grid), false);
    o.max_layers = 8;  // 3 clusters x 3 functions = 9 single layers > 8: packed (3 layers)
    check_all(s, o, directional_lights(s.model.grid), true);
  }
}

TEST(GlCpca, PointLights) {
  gl::HeadlessContext ctx;
  const auto s = gltest::make_synthetic_cpca(64, 32, "latlong:8x16", 3, 2);
  gl::CpcaGlOptions o;
  check_all(s, o, point_lights(), false);
  o.layout = gl::CpcaFunctionLayout::Packed;
  check_all(s, o, point_lights(), true);
}

// More terms than one coefficient layer holds (t = 5: two layers, 6 functions: two packed
// layers, the second half empty) on a hemi-latlong grid (t = θ'/π, below the horizon the last
// ring).
TEST(GlCpca, HemiLatlongFiveTerms) {
  gl::HeadlessContext ctx;
  const auto s = gltest::make_synthetic_cpca(48, 24, "hemi-latlong:4x16", 4, 5);
  std::vector<Light> ls = point_lights();
  for (glm::dvec3 d : {glm::dvec3(0.3, 0.5, 0.8), glm::dvec3(0.02, 0.01, 1.0),
                       glm::dvec3(1.0, -0.01, 0.05), glm::dvec3(0.4, 0.3, -0.5)})
    ls.push_back(directional(d));
  for (gl::CpcaFunctionLayout l : {gl::CpcaFunctionLayout::Single, gl::CpcaFunctionLayout::Packed})
    for (gl::CpcaDirectional d : {gl::CpcaDirectional::Buffer, gl::CpcaDirectional::Lookup}) {
      gl::CpcaGlOptions o;
      o.layout = l;
      o.directional = d;
      check_all(s, o, ls, l == gl::CpcaFunctionLayout::Packed);
    }
}

TEST(GlCpca, LayerLimitAndBadModels) {
  gl::HeadlessContext ctx;
  auto s = gltest::make_synthetic_cpca(16, 8, "latlong:8x16", 3, 2);
  gl::RelightInputs in;
  in.cpca = &s.model;
  in.points = &s.points;
  in.cpca_options.max_layers = 2;  // even packed needs 3 layers
  try {
    gl::Relighter r(in);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
    EXPECT_NE(std::string(e.what()).find("layers"), std::string::npos) << e.what();
  }
  in.cpca_options.max_layers = 0;
  s.model.basis.pop_back();
  try {
    gl::Relighter r(in);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
  }
  // A Fibonacci grid's functions (CPU only: barycentric, not texture filtering) are refused.
  auto f = gltest::make_synthetic_cpca(16, 8, "fibonacci:64", 3, 2);
  in.cpca = &f.model;
  in.points = &f.points;
  try {
    gl::Relighter r(in);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
    EXPECT_NE(std::string(e.what()).find("fibonacci:64"), std::string::npos) << e.what();
  }
}

// The SRGB8 colour texture is used only where this GL decodes sRGB within 1e−4 (relative);
// llvmpipe's shader decode is an approximation, so there the colour stays RGB32F.
TEST(GlCpca, SrgbDecodeMeasured) {
  gl::HeadlessContext ctx;
  double abs_err = 0;
  const double rel = gl::srgb8_decode_error(&abs_err);
  std::printf("SRGB8 decode on %s: max relative error %.3g, absolute %.3g\n",
              gl::gl_description().c_str(), rel, abs_err);
  EXPECT_TRUE(std::isfinite(rel));
  EXPECT_LT(abs_err, 1.0 / 255);  // any sRGB decode is within one 8-bit step
}

// ---- pano-glview on a CPCA fit and its packs -----------------------------------------------

namespace {

std::vector<Light> cli_lights() {
  std::vector<Light> ls;
  ls.push_back(directional({0.2, 0.6, 0.7}));
  ls.push_back(point_lights()[0]);
  ls.push_back(directional({-0.5, 0.1, -0.3}));
  ls.back().color = {0.5, 1.0, 0.25};
  ls.push_back(directional({0.0, 0.01, 1.0}));
  return ls;
}

void write_refs(const std::string& model_dir, const std::string& lights, const std::string& out) {
  auto c = test::run_tool("pano-relight", {model_dir, "--lights", lights, "-o", out, "-q"});
  ASSERT_EQ(c.exit_code, 0) << c.err;
}

}  // namespace

TEST(GlCpcaCli, VerifyFitAndPacks) {
  const std::string root = test::temp_dir("gl-cpca-cli");
  const auto s = gltest::make_synthetic_cpca(64, 32, "latlong:8x16", 3, 2);
  const std::string fit = root + "/fit", lights = root + "/lights.json";
  gltest::write_cpca_fit(s, fit);
  write_json_file(lights, lights_to_json(cli_lights()));
  std::vector<std::string> dirs{fit};
  for (const char* f : {"u8", "u16", "half"}) {
    const std::string pack = root + "/pack-" + f;
    auto p = test::run_tool("pano-pack", {fit, "-o", pack, "--format", f, "-q"});
    ASSERT_EQ(p.exit_code, 0) << p.err;
    dirs.push_back(pack);
  }
  for (const std::string& dir : dirs) {
    const std::string ref = dir + "-relight";
    write_refs(dir, lights, ref);
    for (const char* variant : {"buffer", "lookup"}) {
      auto r = test::run_tool(
          "pano-glview", {dir, "--lights", lights, "--verify", ref, "--cpca-directional", variant});
      EXPECT_EQ(r.exit_code, 0) << dir << " " << variant << "\n" << r.err << r.out;
      EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 4) << r.out;
      EXPECT_EQ(r.out.find("\"ok\":false"), std::string::npos) << r.out;
    }
    auto r = test::run_tool("pano-glview",
                            {dir, "--lights", lights, "--verify", ref, "--cpca-layout", "packed"});
    EXPECT_EQ(r.exit_code, 0) << dir << " packed\n" << r.err;
  }
  // --env: the environment frame of the fit and of every pack agrees with pano-relight --env.
  const std::string env = gltest::write_test_env(root);
  for (const std::string& dir : dirs) {
    const std::string ref = dir + "-env";
    auto c =
        test::run_tool("pano-relight", {dir, "--lights", lights, "--env", env, "-o", ref, "-q"});
    ASSERT_EQ(c.exit_code, 0) << c.err;
    auto r =
        test::run_tool("pano-glview", {dir, "--lights", lights, "--env", env, "--verify", ref});
    EXPECT_EQ(r.exit_code, 0) << dir << " env\n" << r.err << r.out;
    EXPECT_NE(r.out.find("\"light\":\"environment\""), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("\"ok\":false"), std::string::npos) << r.out;
  }
  // A perturbed reference: exit 4 naming the frame and pixel.
  const std::string ref = dirs[1] + "-relight", f = ref + "/0002.exr";
  Image img = read_image(f);
  img.px(10, 7)[1] += 0.2f;
  write_image(f, img);
  auto r = test::run_tool("pano-glview", {dirs[1], "--lights", lights, "--verify", ref});
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("worst pixel (10, 7) channel G"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("0002.exr"), std::string::npos) << r.err;
  // The seed path is SH's: a usage error.
  r = test::run_tool("pano-glview", {dirs[1], "--lights", lights, "--path", "seed"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("cpca"), std::string::npos) << r.err;
  // --bench: directional buffer and lookup, point; the textures chosen.
  r = test::run_tool("pano-glview",
                     {dirs[1], "--lights", lights, "--bench", "--bench-frames", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* k : {"\"light\":\"directional\",\"width\":64", "\"variant\":\"buffer\"",
                        "\"variant\":\"lookup\"", "\"light\":\"point\"",
                        "\"coefficients\":\"RGBA8\"", "\"basis\":\"cpca\""})
    EXPECT_NE(r.out.find(k), std::string::npos) << k << "\n" << r.out;
  // --screenshot of a CPCA frame equals the CPU image (float EXR).
  const std::string shot = root + "/shot.exr";
  r = test::run_tool("pano-glview", {fit, "--lights", lights, "--screenshot", shot});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Image a = read_image(shot), b = read_image(fit + "-relight/0000.exr");
  double worst = 0, peak = gl::image_peak(b);
  for (size_t i = 0; i < a.data.size(); ++i)
    worst = std::max(worst, double(std::abs(a.data[i] - b.data[i])));
  EXPECT_LT(worst, 1e-3 * peak);
}
