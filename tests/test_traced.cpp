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
#include "panorelight/bake/occluders.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/fit/direct_vis.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/relight/compare_info.hpp"
#include "panorelight/relight/model.hpp"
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
