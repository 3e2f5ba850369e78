// Embree ray tracing: exact hits on a box, culling, alpha masks (raytrace.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include "bake_testscenes.hpp"
#include "panorelight/bake/bake.hpp"
#include "panorelight/bake/raytrace.hpp"

using namespace pano;
using namespace pano::test;

namespace {

// Inward-facing box [-a, a]^3 (single-sided, front faces toward the centre).
Scene box_room(float a) {
  Scene s;
  uint32_t m = add_material(s, lambert());
  float w = 2 * a;
  add_quad(s, {-a, -a, -a}, {0, 0, w}, {w, 0, 0}, m);  // floor y = -a, normal +y
  add_quad(s, {-a, a, -a}, {w, 0, 0}, {0, 0, w}, m);   // ceiling, normal -y
  add_quad(s, {-a, -a, -a}, {w, 0, 0}, {0, w, 0}, m);  // z = -a, normal +z
  add_quad(s, {-a, -a, a}, {0, w, 0}, {w, 0, 0}, m);   // z = +a, normal -z
  add_quad(s, {-a, -a, -a}, {0, w, 0}, {0, 0, w}, m);  // x = -a, normal +x
  add_quad(s, {a, -a, -a}, {0, 0, w}, {0, w, 0}, m);   // x = +a, normal -x
  finish(s);
  return s;
}

}  // namespace

TEST(RayTrace, BoxDepthAndPointsAreExact) {
  Scene s = box_room(2.0f);
  PanoramaSpec spec;
  spec.mapping = Mapping::Equirect;
  spec.width = 64;
  spec.height = 32;
  glm::dvec3 eye(0.25, -0.5, 0.125);
  Baker b(s, spec, eye);
  const PrimaryData& d = b.primary();
  for (int y = 0; y < spec.height; ++y)
    for (int x = 0; x < spec.width; ++x) {
      size_t i = size_t(y) * spec.width + x;
      glm::dvec3 v = spec.pixel_direction(x, y);
      double t = 1e30;
      for (int k = 0; k < 3; ++k)
        if (v[k] != 0) t = std::min(t, ((v[k] > 0 ? 2.0 : -2.0) - eye[k]) / v[k]);
      ASSERT_TRUE(d.hit[i]) << x << "," << y;
      // float ray/triangle arithmetic: 1e-5 relative.
      EXPECT_NEAR(d.depth[i], t, 1e-5 * t) << x << "," << y;
      glm::dvec3 p = eye + t * v;
      EXPECT_NEAR(d.px[i], p.x, 1e-5 * t);
      EXPECT_NEAR(d.py[i], p.y, 1e-5 * t);
      EXPECT_NEAR(d.pz[i], p.z, 1e-5 * t);
      // The shading normal points into the room, toward the eye.
      EXPECT_GT(d.nx[i] * -v.x + d.ny[i] * -v.y + d.nz[i] * -v.z, 0.0);
    }
}

TEST(RayTrace, SingleSidedBackFacesAreCulledForPrimaryRaysOnly) {
  Scene s;
  uint32_t single = add_material(s, lambert());
  // A quad at z = -1 facing away from an eye at the origin (normal -z), and a wall at z = -3
  // facing the eye.
  add_quad(s, {-1, -1, -1}, {0, 2, 0}, {2, 0, 0}, single);
  add_quad(s, {-5, -5, -3}, {10, 0, 0}, {0, 10, 0}, single);
  finish(s);
  RayTracer rt(s);
  Hit h = rt.intersect({0, 0, 0}, {0, 0, -1});
  ASSERT_TRUE(h.valid());
  EXPECT_NEAR(h.t, 3.0f, 1e-6);  // the culled quad is skipped, the wall behind is hit
  // Shadow rays are blocked by both faces.
  EXPECT_TRUE(rt.occluded({0, 0, 0}, {0, 0, -1}, 0.0f, 2.0f));

  Scene s2 = s;
  s2.materials[0].double_sided = true;
  RayTracer rt2(s2);
  Hit h2 = rt2.intersect({0, 0, 0}, {0, 0, -1});
  ASSERT_TRUE(h2.valid());
  EXPECT_NEAR(h2.t, 1.0f, 1e-6);  // double-sided: the back face is hit
}

TEST(RayTrace, AlphaMaskLetsRaysAndLightThrough) {
  Scene s;
  Material mm = lambert(glm::vec3(1.0f), true);
  mm.alpha_mode = AlphaMode::Mask;
  mm.alpha_cutoff = 0.5f;
  Texture t;
  t.width = 2;
  t.height = 1;
  t.channels = 4;
  t.nearest = true;
  t.data = {1, 1, 1, 0.2f, 1, 1, 1, 0.9f};  // left texel transparent, right opaque
  s.textures.push_back(t);
  mm.base_color_texture.texture = 0;
  uint32_t m = add_material(s, mm);
  uint32_t wall = add_material(s, lambert());
  // Quad at z = -1 spanning x ∈ [-1, 1] (u = 0 at x = -1), facing +z.
  add_quad(s, {-1, -1, -1}, {2, 0, 0}, {0, 2, 0}, m);
  add_quad(s, {-5, -5, -3}, {10, 0, 0}, {0, 10, 0}, wall);
  finish(s);
  RayTracer rt(s);
  glm::vec3 left = glm::normalize(glm::vec3(-0.5f, 0, -1)),
            right = glm::normalize(glm::vec3(0.5f, 0, -1));
  Hit hl = rt.intersect({0, 0, 0}, left), hr = rt.intersect({0, 0, 0}, right);
  ASSERT_TRUE(hl.valid() && hr.valid());
  EXPECT_NEAR(hl.t * -left.z, 3.0f, 1e-5);   // through the transparent half to the wall
  EXPECT_NEAR(hr.t * -right.z, 1.0f, 1e-5);  // stopped by the opaque half
  EXPECT_FALSE(rt.occluded({0, 0, 0}, left, 0.0f, 2.0f));
  EXPECT_TRUE(rt.occluded({0, 0, 0}, right, 0.0f, 2.0f));
  // Packets give the same answers as single rays.
  RayPacket16 pk{};
  for (int k = 0; k < 16; ++k) {
    glm::vec3 d = k % 2 ? right : left;
    pk.org_x[k] = pk.org_y[k] = pk.org_z[k] = 0;
    pk.dir_x[k] = d.x, pk.dir_y[k] = d.y, pk.dir_z[k] = d.z;
    pk.tnear[k] = 0, pk.tfar[k] = 2.0f, pk.mask[k] = ~0u, pk.valid[k] = -1;
  }
  rt.occluded16(pk);
  for (int k = 0; k < 16; ++k)
    EXPECT_EQ(pk.tfar[k] == -std::numeric_limits<float>::infinity(), k % 2 == 1) << k;
}
