// GL relight (gl/relighter.hpp), both paths, against a CPU reference computed here from the
// same maps with sh_eval in double (relight.hpp's formulas), directional and point lights,
// within verify.hpp's stated tolerances.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>

#include "gl_synthetic.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/gl/context.hpp"
#include "panorelight/gl/relighter.hpp"
#include "panorelight/gl/seed_inputs.hpp"
#include "panorelight/gl/verify.hpp"

using namespace pano;

namespace {

struct Fixture {
  gltest::Synthetic syn = gltest::make_synthetic(64, 32, 16);
  gl::SeedMaps seed = gl::seed_maps_from_float(syn.maps);
  gl::SeedCubes cubes = gl::make_seed_cubes(16, 64, true);
  gl::RelightInputs inputs() {
    gl::RelightInputs in;
    in.maps = &syn.maps;
    in.points = &syn.points;
    in.seed = &seed;
    in.cubes = &cubes;
    return in;
  }
};

std::vector<Light> test_lights() {
  std::vector<Light> ls(4);
  ls[0].direction = glm::normalize(glm::dvec3(0.3, 0.5, 0.8));
  ls[0].color = {1.0, 0.8, 0.6};
  ls[0].intensity = 1.5;
  ls[1].direction = glm::normalize(glm::dvec3(0.01, -0.02, -1.0));  // near the −Z pole
  ls[2].type = LightType::Point;
  ls[2].position = {0.5, 1.0, -0.5};
  ls[2].intensity = 4;
  ls[3].type = LightType::Point;
  ls[3].position = {-1.0, 0.2, 0.7};
  ls[3].falloff = Falloff::Inverse;
  ls[3].color = {0.2, 1.0, 0.5};
  // A KHR_lights_punctual spot with a range window, aimed at the origin (lights.hpp).
  Light spot = ls[2];
  spot.spot = true;
  spot.cone.axis = glm::normalize(-spot.position);
  spot.cone.inner = 0.2;
  spot.cone.outer = 0.9;
  spot.range = 3.0;
  ls.push_back(spot);
  Light rect = ls[2];  // a 0.5 x 0.3 rect facing the origin's side, −y (lights.hpp)
  rect.rect = true;
  rect.rect_u = {0.5, 0.0, 0.0};
  rect.rect_v = {0.0, 0.0, 0.3};
  ls.push_back(rect);
  return ls;
}

}  // namespace

TEST(GlRelight, ModernMatchesCpu) {
  gl::HeadlessContext ctx;
  Fixture f;
  gl::Relighter r(f.inputs());
  ASSERT_TRUE(r.has_path(gl::RenderPath::Modern));
  for (const Light& L : test_lights()) {
    r.render(gl::RenderPath::Modern, L);
    Image frame = r.read_frame();
    Image ref = gltest::cpu_relight(f.syn, L);
    const double peak = gl::image_peak(ref);
    ASSERT_GT(peak, 0.05);
    const double tol =
        gl::frame_tolerance(gl::RenderPath::Modern, L, peak, nullptr, nullptr, nullptr);
    gl::FrameCheck c = gl::compare_frame(frame, ref, tol, "cpu");
    // Stated tolerance: 1e-3·peak (verify.hpp).
    EXPECT_TRUE(c.ok) << "max error " << c.max_error << " tol " << tol << " at " << c.x << ","
                      << c.y;
    EXPECT_LE(c.max_error, 1e-3 * peak);
    std::printf("modern %s: max error %.3g (%.2e of peak %.3g), tolerance %.3g\n",
                L.type == LightType::Point ? "point" : "directional", c.max_error,
                c.max_error / peak, peak, tol);
  }
}

TEST(GlRelight, SeedMatchesCpuWithinQuantisationBound) {
  gl::HeadlessContext ctx;
  Fixture f;
  gl::Relighter r(f.inputs());
  ASSERT_TRUE(r.has_path(gl::RenderPath::Seed));
  for (const Light& L : test_lights()) {
    r.render(gl::RenderPath::Seed, L);
    Image frame = r.read_frame();
    Image ref = gltest::cpu_relight(f.syn, L);
    const double peak = gl::image_peak(ref);
    const double tol =
        gl::frame_tolerance(gl::RenderPath::Seed, L, peak, &f.seed, &f.cubes, &f.syn.points);
    gl::FrameCheck c = gl::compare_frame(frame, ref, tol, "cpu");
    EXPECT_TRUE(c.ok) << "max error " << c.max_error << " tol " << tol << " peak " << peak;
    // The bound must be meaningful: below 10% of the peak for 8-bit maps at k = 16 (a loose
    // bound would pass anything), and the 8-bit path must really differ from float (> 0).
    EXPECT_LT(tol, 0.1 * peak);
    EXPECT_GT(c.max_error, 0.0);
    std::printf("seed %s: max error %.3g, tolerance %.3g, peak %.3g\n",
                L.type == LightType::Point ? "point" : "directional", c.max_error, tol, peak);
  }
}

TEST(GlRelight, FloatCubesAndReducedK) {
  gl::HeadlessContext ctx;
  Fixture f;
  f.cubes = gl::make_seed_cubes(16, 32, false);
  gl::Relighter r(f.inputs());
  Light L = test_lights()[0];
  // k_used = 4: only bands 0 and 1 — compare with a CPU relight of the first 4 coefficients.
  gltest::Synthetic s4 = f.syn;
  for (size_t p = 0; p < s4.maps.coeffs.size() / (16 * 3); ++p)
    for (int i = 4; i < 16; ++i)
      for (int c = 0; c < 3; ++c) s4.maps.coeffs[(p * 16 + i) * 3 + c] = 0.0f;
  Image ref = gltest::cpu_relight(s4, L);
  const double peak = gl::image_peak(ref);
  r.render(gl::RenderPath::Modern, L, 4);
  gl::FrameCheck cm = gl::compare_frame(r.read_frame(), ref, 1e-3 * peak, "cpu");
  EXPECT_TRUE(cm.ok) << cm.max_error;
  r.render(gl::RenderPath::Seed, L, 4);
  // Seed with float cube-maps (y_step ~ 0) and k_used = 4: the 16-coefficient bound holds.
  const double tol = gl::frame_tolerance(gl::RenderPath::Seed, L, peak, &f.seed, &f.cubes, nullptr);
  gl::FrameCheck cs = gl::compare_frame(r.read_frame(), ref, tol, "cpu");
  EXPECT_TRUE(cs.ok) << cs.max_error << " > " << tol;
}

TEST(GlRelight, PointLightNeedsPoints) {
  gl::HeadlessContext ctx;
  Fixture f;
  gl::RelightInputs in = f.inputs();
  in.points = nullptr;
  gl::Relighter r(in);
  Light L = test_lights()[2];
  try {
    r.render(gl::RenderPath::Modern, L);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
  }
}
