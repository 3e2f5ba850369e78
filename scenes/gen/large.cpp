// pano-scenegen — the large benchmark scene: an open colonnade hall (floor 40 x 80 m, two rows
// of fluted columns under a stone entablature, no roof) with displaced-sphere "statues" on
// plinths, set in a hilly terrain. The triangle budget N is split ~40% columns, ~25% statues,
// the rest terrain; the terrain grid is sized last so the total is at least N.
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "gltf_writer.hpp"
#include "materials.hpp"
#include "panorelight/core/error.hpp"
#include "scenes.hpp"

namespace scenegen {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kColumns = 24, kStatues = 8, kColumnSegments = 64;
constexpr double kColumnHeight = 8.0, kColumnRadius = 0.6;

// Terrain height: flat hall floor (|x| < 22, |z| < 42), hills rising outside.
double terrain(double x, double z) {
  double dx = std::max(0.0, std::abs(x) - 22.0), dz = std::max(0.0, std::abs(z) - 42.0);
  double d = std::hypot(dx, dz);
  if (d <= 0) return 0.0;
  double ramp = 1.0 - std::exp(-d / 30.0);
  double hills =
      6.0 * value_noise(x / 25.0, z / 25.0, 81) + 2.0 * value_noise(x / 8.0, z / 8.0, 82);
  return ramp * (hills + d * 0.15);
}

}  // namespace

size_t write_large(const LargeOptions& o) {
  if (o.triangles < 10000 || o.triangles > 50000000)
    pano::throw_usage("--triangles must lie in [10000, 50000000] (got {})", o.triangles);
  GltfWriter w(o.out);
  const double budget = double(o.triangles);
  // Column shafts: kColumnSegments around x rings, 24 flutes; capitals and bases are boxes.
  const int rings = std::max(4, int(std::ceil(0.4 * budget / kColumns / (2.0 * kColumnSegments))));
  Mesh columns, stone;
  for (int c = 0; c < kColumns; ++c) {
    double x = (c % 2) ? 12.0 : -12.0, z = -33.0 + 6.0 * (c / 2);
    columns.grid_surface(kColumnSegments, rings, 4.0, 4.0, [&](double s, double t) {
      double phi = 2 * kPi * s;
      double r = kColumnRadius * (1.0 - 0.1 * t) *
                 (1.0 - 0.04 * std::pow(std::abs(std::cos(12 * phi)), 0.5));
      // phi turns from +x toward -z so that dP/ds x dP/dt points outward.
      return dvec3(x + r * std::cos(phi), 0.5 + kColumnHeight * t, z - r * std::sin(phi));
    });
    stone.box({x - 0.9, 0, z - 0.9}, {x + 0.9, 0.5, z + 0.9}, 1.0);
    stone.box({x - 0.8, kColumnHeight + 0.5, z - 0.8}, {x + 0.8, kColumnHeight + 0.9, z + 0.8},
              1.0);
  }
  for (double x : {-12.0, 12.0})
    stone.box({x - 1.0, kColumnHeight + 0.9, -34.0}, {x + 1.0, kColumnHeight + 2.0, 34.0}, 2.0);
  // Statues: displaced spheres on plinths along the hall's axis.
  int seg = int(std::ceil(std::sqrt(0.25 * budget / kStatues) / 2.0)) * 2;
  seg = std::max(8, seg);
  Mesh statues, plinths;
  for (int i = 0; i < kStatues; ++i) {
    double z = -28.0 + 8.0 * i, x = (i % 2) ? 4.0 : -4.0;
    plinths.box({x - 1.0, 0, z - 1.0}, {x + 1.0, 1.2, z + 1.0}, 1.0);
    const uint32_t sd = 90 + uint32_t(i);
    statues.displaced_sphere({x, 2.4, z}, 1.1, seg, [&](dvec3 d) {
      return 1.0 + 0.18 * (value_noise(3 * d.x + 7, 3 * d.y + 3 * d.z, sd) - 0.5) +
             0.06 * (value_noise(9 * d.x, 9 * d.z + 5 * d.y, sd + 100) - 0.5) +
             0.15 * std::max(0.0, d.y);
    });
  }
  // Terrain gets the rest of the budget.
  size_t used = columns.triangle_count() + stone.triangle_count() + statues.triangle_count() +
                plinths.triangle_count();
  double rest = std::max(2.0, budget - double(used));
  int n = std::max(2, int(std::ceil(std::sqrt(rest / 2.0))));
  Mesh ground;
  ground.heightfield(-150, 150, -150, 150, n, n, 4.0, terrain);

  int m_column = w.add_material(pbr_material("marble_columns", {0.85, 0.83, 0.8}, 0.35, 0.0));
  int m_stone = w.add_material(pbr_material("stone", {0.6, 0.58, 0.55}, 0.85, 0.0));
  json bronze = pbr_material("bronze", {0.8, 0.5, 0.3}, 0.3, 1.0);
  int m_bronze = w.add_material(bronze);
  int m_ground = w.add_material(pbr_material("grass", {0.25, 0.4, 0.15}, 0.95, 0.0));
  w.add_node(json{{"name", "columns"},
                  {"mesh", w.add_mesh("columns", {{&columns, m_column}, {&stone, m_stone}})}});
  w.add_node(json{{"name", "statues"},
                  {"mesh", w.add_mesh("statues", {{&statues, m_bronze}, {&plinths, m_stone}})}});
  w.add_node(json{{"name", "terrain"}, {"mesh", w.add_mesh("terrain", {{&ground, m_ground}})}});
  w.add_camera_node("viewpoint", {0.0, 1.7, 0.0});
  w.set_extras(scene_extras("large", json{{"triangles", o.triangles}}));
  w.write();
  return w.triangle_count();
}

}  // namespace scenegen
