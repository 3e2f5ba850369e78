// The near-field point-light model in OpenGL (gl/nearfield_gl.hpp) against the CPU model
// (relight/pointlight.hpp) it ports, on gl_nearfield_room.hpp's baked room (two bounces, a
// floating slab, a ball hiding cache samples from the eye, a glossy metal wall), for a plain, an
// inverse-falloff coloured, a ranged spot and a near-wall light; with and without the
// operators (direct light only).
// Tolerance (gl/verify.hpp nearfield_frame_check): every pixel within 1e-3·peak but a few
// whose shadow decision sits at a texel's or a test's exact boundary, where the GPU's rounding
// of one operation may decide the other way.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "gl_nearfield_room.hpp"
#include "panorelight/gl/context.hpp"
#include "panorelight/gl/relighter.hpp"
#include "panorelight/gl/verify.hpp"
#include "panorelight/relight/pointlight.hpp"
#include "panorelight/relight/relight.hpp"
#include "testutil.hpp"

using namespace pano;
using namespace pano::test;
namespace fs = std::filesystem;

namespace {

std::vector<Light> lights() {
  std::vector<Light> ls(4);
  for (Light& l : ls) l.type = LightType::Point;
  ls[0].position = {0.1, 1.6, -0.1};  // over the slab
  ls[0].intensity = 6;
  ls[1].position = {-1.2, 0.6, -0.9};
  ls[1].falloff = Falloff::Inverse;
  ls[1].color = {0.3, 1.0, 0.6};
  ls[2].position = {0.8, 2.5, 0.5};  // a ranged spot toward the ball
  ls[2].intensity = 8;
  ls[2].spot = true;
  ls[2].cone.axis = glm::normalize(glm::dvec3(1.2, 0.5, -1.2) - ls[2].position);
  ls[2].cone.inner = 0.2;
  ls[2].cone.outer = 0.6;
  ls[2].range = 5;
  ls[3].position = {1.9, 1.0, 0.0};  // 10 cm from a wall
  ls[3].intensity = 2;
  Light rect = ls[0];  // a 0.4 x 0.4 rect over the slab facing down (lights.hpp)
  rect.rect = true;
  rect.rect_u = {0.4, 0.0, 0.0};
  rect.rect_v = {0.0, 0.0, 0.4};
  ls.push_back(rect);
  return ls;
}

// CPU and GL frames of every light; returns the worst count of pixels off by more than
// 1e-3·peak (printed with the frame's RMSE).
void compare_all(const PointLightRelighter& cpu, const std::string& what) {
  const int W = cpu.maps().width, H = cpu.maps().height;
  gl::HeadlessContext ctx;
  // An SH k = 1 model of zeros: the relighter's target, emissive and directional path.
  ShMaps maps;
  maps.width = W, maps.height = H, maps.k = 1;
  maps.coeffs.assign(size_t(W) * H * 3, 0.0f);
  maps.emissive.assign(size_t(W) * H * 3, 0.0f);
  for (size_t p = 0; p < size_t(W) * H; ++p) maps.emissive[p * 3 + 1] = 0.01f;
  gl::RelightInputs in;
  in.maps = &maps;
  in.nearfield = &cpu;
  gl::Relighter r(in);
  ASSERT_EQ(r.point_model(gl::RenderPath::Modern), PointModel::Nearfield);
  const std::vector<Light> ls = lights();
  for (size_t i = 0; i < ls.size(); ++i) {
    RelightAccum acc(W, H);
    cpu.add(ls[i], acc);
    const Image want = acc.to_image(maps.emissive, false);
    r.render(gl::RenderPath::Modern, ls[i]);
    const Image got = r.read_frame();
    const gl::NearFieldCheck c = gl::nearfield_frame_check(got, want, "cpu");
    std::printf(
        "%s light %zu: peak %.4g, rmse %.3g, %zu of %zu pixels over 1e-3 peak (allowed %zu)\n",
        what.c_str(), i, c.frame.peak, c.frame.rmse, c.over, c.pixels, c.allowed);
    EXPECT_GT(c.frame.peak, 0.05) << "light " << i << " lights nothing";
    EXPECT_TRUE(c.ok) << what << " light " << i << ": " << c.over << " pixels over, worst ("
                      << c.frame.x << ", " << c.frame.y << ") GL " << c.frame.gl_value << " vs CPU "
                      << c.frame.ref_value;
  }
}

}  // namespace

// One test (one bake): with the operators, then the same maps without them (direct only).
TEST(GlNearField, AgreesWithTheCpuModelWithAndWithoutBounces) {
  PointLightMaps maps = read_pointlight(gltest::nearfield_room() + "/bake/pointlight.bin");
  {
    PointLightRelighter cpu(maps);
    ASSERT_TRUE(cpu.maps().indirect.has_value());
    ASSERT_FALSE(cpu.occluders().hidden.empty()) << "the scene should hide some cache samples";
    compare_all(cpu, "bounces");
  }
  maps.indirect.reset();
  maps.ls_hidden.clear();
  PointLightRelighter cpu(std::move(maps));
  compare_all(cpu, "direct");
}

// A directional light is not the GL pass's (pano-relight --directional-model is CPU only).
TEST(GlNearField, RefusesADirectionalLight) {
  PointLightMaps m;
  m.width = 8, m.height = 4;
  m.bake_hash = "tiny";
  m.hit.assign(m.count(), 0);
  m.pos.assign(m.count(), glm::vec3(0)), m.origin = m.n = m.ng = m.v = m.pos;
  m.brdf.assign(m.count(), BrdfParams{});
  PointLightRelighter cpu(std::move(m));
  gl::HeadlessContext ctx;
  gl::NearFieldPass pass(cpu);
  Light l;
  EXPECT_THROW(pass.draw(l, 0, 0), std::invalid_argument);
}
