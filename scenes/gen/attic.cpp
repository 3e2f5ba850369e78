// pano-scenegen — the default scene: an attic interior in the spirit of Wong, Or and Fu's
// 'attic'. Floor y = 0, room x in [-3, 3], z in [-4, 4]; knee walls 1.2 m, ridge 3 m along z
// at x = 0 (roof pitch ~31 degrees). Openings let the bake's directional lights (from the
// whole sphere) in from many directions: a window in the back gable (z = -4), a door and a
// vent in the front gable (z = +4), a low window in the left knee wall, two skylights (one per
// roof slope) and a floor hatch (light from below). Solids overlap at their joints so the
// shell is light-tight except through the openings.
#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>

#include "gltf_writer.hpp"
#include "materials.hpp"
#include "scenes.hpp"

namespace scenegen {

namespace {

constexpr double kEave = 1.2, kRidge = 3.0, kHalfW = 3.0, kHalfL = 4.0;
constexpr double kWall = 0.15, kRoof = 0.1;

// Inner roof height over x.
double roof_y(double x) {
  return kRidge - (kRidge - kEave) / kHalfW * std::abs(x);
}

struct Parts {
  Mesh floor, bricks, plaster, roof, beams, varnish, chair, shelf, chest, bands, brass, chrome,
      lamp_base, shade, bulb, rug, mattress, cardboard, lattice, leaves, pot;
  Mesh books[5];
};

void build_shell(Parts& p) {
  // Floor slab with the hatch, top at y = 0 (u = +x, v = -z, w = +y).
  Frame ff{{0, -0.1, 0}, {1, 0, 0}, {0, 0, -1}, {0, 1, 0}};
  panel_with_holes(p.floor, ff,
                   {{-kHalfW - kWall, -kHalfL - kWall},
                    {kHalfW + kWall, -kHalfL - kWall},
                    {kHalfW + kWall, kHalfL + kWall},
                    {-kHalfW - kWall, kHalfL + kWall}},
                   {Rect{{0.6, 2.2}, {1.6, 3.2}}}, 0.1, 2.0);
  // Gable walls: pentagons whose top edge pokes 5 cm into the roof slabs.
  const double xw = kHalfW + kWall, ytop = roof_y(xw) + 0.05;
  std::vector<dvec2> gable{{-xw, 0}, {xw, 0}, {xw, ytop}, {0, kRidge + 0.05}, {-xw, ytop}};
  // Back (z = -4): inner face at z = -4 faces +z.
  panel_with_holes(p.bricks, Frame{{0, 0, -kHalfL - kWall}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, gable,
                   {Rect{{-0.7, 1.0}, {0.7, 2.0}}}, kWall, 1.5);
  // Front (z = +4): a door and a vent (u = -x).
  panel_with_holes(p.bricks, Frame{{0, 0, kHalfL + kWall}, {-1, 0, 0}, {0, 1, 0}, {0, 0, -1}},
                   gable, {Rect{{-0.6, 0.0}, {0.6, 2.0}}, Rect{{-0.4, 2.25}, {0.4, 2.6}}}, kWall,
                   1.5);
  // Knee walls, tops inside the roof slab. Left (x = -3) with a low window.
  std::vector<dvec2> knee{{-kHalfL - kWall, 0},
                          {kHalfL + kWall, 0},
                          {kHalfL + kWall, kEave + 0.02},
                          {-kHalfL - kWall, kEave + 0.02}};
  panel_with_holes(p.plaster, Frame{{-kHalfW - kWall, 0, 0}, {0, 0, -1}, {0, 1, 0}, {1, 0, 0}},
                   knee, {Rect{{-1.0, 0.4}, {0.2, 0.9}}}, kWall, 2.0);
  panel_with_holes(p.plaster, Frame{{kHalfW + kWall, 0, 0}, {0, 0, 1}, {0, 1, 0}, {-1, 0, 0}}, knee,
                   {}, kWall, 2.0);
  // Roof slabs: v up the slope from 0.5 m outside the eave to 0.15 m past the ridge, u along
  // the ridge with 0.3 m overhangs, w the outward normal. One skylight each.
  const double run = kHalfW, rise = kRidge - kEave, len = std::hypot(run, rise);
  for (int side = 0; side < 2; ++side) {
    double sx = side ? -1.0 : 1.0;
    dvec3 v(-sx * run / len, rise / len, 0), u(0, 0, -sx), w = glm::cross(u, v);
    dvec3 origin(sx * kHalfW, kEave, sx * (kHalfL + 0.3));
    std::vector<dvec2> outline{
        {0, -0.5}, {2 * kHalfL + 0.6, -0.5}, {2 * kHalfL + 0.6, len + 0.15}, {0, len + 0.15}};
    Rect sky = side ? Rect{{4.6, 1.0}, {5.8, 2.3}} : Rect{{2.2, 0.9}, {3.4, 2.2}};
    panel_with_holes(p.roof, Frame{origin, u, v, w}, outline, {sky}, kRoof, 2.0);
    // Rafters every 0.8 m under the slab (skipping the skylight), 8 x 14 cm.
    for (int i = 0; i <= 10; ++i) {
      double z = -kHalfL + 0.4 + 0.72 * i;
      double uu = sx > 0 ? (kHalfL + 0.3 - z) : (z + kHalfL + 0.3);
      if (uu > sky.lo.x - 0.05 && uu < sky.hi.x + 0.05) continue;
      dvec3 c = origin + u * uu + v * (len / 2 - 0.2) - w * 0.07;
      p.beams.oriented_box(c, v, w, u, {len / 2 + 0.2, 0.07, 0.04}, 1.0);
    }
  }
  // Ridge beam, collar ties, two posts.
  p.beams.box({-0.09, kRidge - 0.24, -kHalfL}, {0.09, kRidge + 0.02, kHalfL}, 1.0);
  for (double z : {-2.88, -0.72, 1.44, 3.6}) {
    double x = (kRidge - 2.16) / (kRidge - kEave) * kHalfW + 0.1;
    p.beams.box({-x, 2.02, z - 0.05}, {x, 2.16, z + 0.05}, 1.0);
  }
  for (double z : {-2.4, 2.4}) p.beams.box({-0.07, 0, z - 0.07}, {0.07, kRidge - 0.2, z + 0.07});
}

void build_table(Parts& p) {
  const double x = -0.9, z = -1.2, top = 0.77;
  p.varnish.box({x - 0.7, top - 0.05, z - 0.4}, {x + 0.7, top, z + 0.4}, 1.0);
  for (double dx : {-0.62, 0.62})
    for (double dz : {-0.32, 0.32})
      p.varnish.box({x + dx - 0.03, 0, z + dz - 0.03}, {x + dx + 0.03, top - 0.05, z + dz + 0.03});
  // Metallic globe on a stand, a chrome sphere and the emissive lamp.
  p.brass.cylinder({x + 0.35, top, z - 0.1}, 0.05, 0.08, 24);
  p.brass.uv_sphere({x + 0.35, top + 0.22, z - 0.1}, 0.14, 48);
  p.chrome.uv_sphere({x + 0.1, top + 0.06, z + 0.22}, 0.06, 24);
  const dvec3 lamp{x - 0.45, top, z - 0.15};
  p.lamp_base.cylinder(lamp, 0.08, 0.02, 24);
  p.lamp_base.cylinder(lamp + dvec3(0, 0.02, 0), 0.012, 0.33, 12);
  p.shade.frustum(lamp + dvec3(0, 0.24, 0), 0.16, 0.09, 0.18, 32);
  p.bulb.uv_sphere(lamp + dvec3(0, 0.32, 0), 0.045, 16);
  // Rug under the table.
  p.rug.box({x - 1.2, 0, z - 0.9}, {x + 1.2, 0.01, z + 0.9}, 2.4, true);
}

// The chair in its own frame: seat centre above the origin, the sitter faces -z.
void build_chair(Mesh& m) {
  m.box({-0.22, 0.42, -0.22}, {0.22, 0.46, 0.22}, 0.5);
  for (double dx : {-0.19, 0.19})
    for (double dz : {-0.19, 0.19}) m.box({dx - 0.02, 0, dz - 0.02}, {dx + 0.02, 0.42, dz + 0.02});
  for (double dx : {-0.19, 0.19}) m.box({dx - 0.02, 0.46, 0.17}, {dx + 0.02, 0.95, 0.21});
  for (double y : {0.62, 0.78, 0.92}) m.box({-0.19, y - 0.03, 0.18}, {0.19, y + 0.03, 0.2});
}

void build_shelf_and_books(Parts& p) {
  const double x0 = 2.55, x1 = 2.95, z0 = -1.6, z1 = 0.4, h = 1.0;
  p.shelf.box({x0, 0, z0}, {x1, h, z0 + 0.03}, 1.0);
  p.shelf.box({x0, 0, z1 - 0.03}, {x1, h, z1}, 1.0);
  p.shelf.box({x1 - 0.02, 0, z0}, {x1, h, z1}, 1.0);  // back
  const double shelves[] = {0.0, 0.32, 0.64, 0.975};
  for (double y : shelves) p.shelf.box({x0, y, z0 + 0.03}, {x1 - 0.02, y + 0.025, z1 - 0.03}, 1.0);
  int book = 0;
  for (int s = 0; s < 3; ++s) {
    double y = shelves[s] + 0.025, z = z0 + 0.05;
    while (true) {
      double t = 0.025 + 0.03 * hash01(book, s, 61);
      double hb = 0.18 + 0.1 * hash01(book, s, 62), d = 0.22 + 0.08 * hash01(book, s, 63);
      if (z + t > z1 - 0.05) break;
      p.books[book % 5].box({x1 - 0.03 - d, y, z}, {x1 - 0.03, y + hb, z + t}, 1.0, true);
      z += t + 0.004;
      ++book;
    }
  }
}

void build_chest_bed_boxes(Parts& p) {
  // Chest with lid and metal bands (front right).
  p.chest.box({2.1, 0, 2.0}, {2.7, 0.45, 3.0}, 1.0);
  p.chest.box({2.08, 0.45, 1.98}, {2.72, 0.55, 3.02}, 1.0);
  for (double z : {2.15, 2.85}) p.bands.box({2.07, 0.0, z - 0.03}, {2.73, 0.57, z + 0.03}, 1.0);
  p.bands.box({2.06, 0.3, 2.45}, {2.1, 0.45, 2.55}, 1.0);  // lock
  // Bed (front left): frame, mattress (checker quilt), pillow.
  p.varnish.box({-2.95, 0, 1.0}, {-1.55, 0.3, 3.2}, 1.0);
  p.mattress.box({-2.9, 0.3, 1.05}, {-1.6, 0.5, 3.15}, 1.0);
  p.mattress.box({-2.75, 0.5, 2.7}, {-1.75, 0.62, 3.1}, 1.0);
  // Cardboard boxes in the back right corner, slightly turned.
  const double boxes[][5] = {{2.2, -3.4, 0.5, 0.4, 10},
                             {2.35, -2.7, 0.4, 0.35, -8},
                             {2.25, -3.35, 0.4, 0.3, 25},
                             {1.6, -3.5, 0.35, 0.3, 5},
                             {2.4, -2.05, 0.3, 0.25, 40}};
  for (int i = 0; i < 5; ++i) {
    const double* b = boxes[i];
    double a = b[4] * std::numbers::pi / 180, base = (i == 2) ? 0.4 : 0.0;
    dvec3 ax(std::cos(a), 0, -std::sin(a)), ay(0, 1, 0);
    p.cardboard.oriented_box({b[0], base + b[3] / 2, b[1]}, ax, ay, glm::cross(ax, ay),
                             {b[2] / 2, b[3] / 2, b[2] / 2}, 1.0);
  }
}

void build_lattice_and_plant(Parts& p) {
  // A lattice screen (alpha-masked, double-sided) between the door and the bed.
  p.lattice.quad_metric({-1.2, 0, 3.4}, {-0.4, 0, 3.0}, {-0.4, 1.8, 3.0}, {-1.2, 1.8, 3.4}, 0.6);
  // A potted plant by the door: pot and leaf cards (alpha-masked, double-sided).
  const dvec3 pot{1.1, 0, 3.4};
  p.pot.cylinder(pot, 0.14, 0.28, 24);
  for (int i = 0; i < 8; ++i) {
    double a = 2 * std::numbers::pi * i / 8 + 0.3 * hash01(i, 0, 71);
    double lift = 0.35 + 0.25 * hash01(i, 1, 72), reach = 0.35 + 0.1 * hash01(i, 2, 73);
    dvec3 out(std::cos(a), 0, -std::sin(a)), side(std::sin(a), 0, std::cos(a));
    dvec3 b = pot + dvec3(0, 0.28, 0), tip = b + out * reach + dvec3(0, lift, 0);
    dvec3 wv = side * 0.09;
    p.leaves.quad(b - wv, b + wv, tip + wv, tip - wv, {0, 1}, {1, 1}, {1, 0}, {0, 0});
  }
}

}  // namespace

size_t write_attic(const AtticOptions& o) {
  GltfWriter w(o.out);
  Parts p;
  build_shell(p);
  build_table(p);
  build_chair(p.chair);
  build_shelf_and_books(p);
  build_chest_bed_boxes(p);
  build_lattice_and_plant(p);

  const int t_planks = w.add_texture(planks_texture(256));
  const int t_bricks = w.add_texture(bricks_texture(256));
  const int t_wood = w.add_texture(wood_texture(128));
  const uint8_t ca[3] = {200, 60, 50}, cb[3] = {235, 225, 200};
  const int t_checker = w.add_texture(checker_texture("checker", 128, 8, ca, cb));
  const int t_lattice = w.add_texture(lattice_texture(128));
  const int t_leaf = w.add_texture(leaf_texture(128));

  auto mat = [&](json m) { return w.add_material(std::move(m)); };
  const glm::dvec3 white(1.0);
  int m_floor = mat(pbr_material("floor_planks", white, 0.6, 0.0, t_planks));
  int m_bricks = mat(pbr_material("bricks", white, 0.9, 0.0, t_bricks));
  int m_plaster = mat(pbr_material("plaster", {0.82, 0.8, 0.75}, 0.95, 0.0));
  int m_roof = mat(pbr_material("roof_boards", {0.9, 0.85, 0.8}, 0.8, 0.0, t_planks));
  int m_beams = mat(pbr_material("beams", white, 0.7, 0.0, t_wood));
  json varnish = pbr_material("varnished_wood", white, 0.25, 0.0, t_wood);
  add_specular(varnish, 0.8, {1.0, 0.95, 0.85});
  int m_varnish = mat(varnish);
  int m_chair = mat(pbr_material("chair_wood", {0.7, 0.55, 0.45}, 0.35, 0.0, t_wood));
  int m_shelf = mat(pbr_material("shelf_wood", {0.8, 0.7, 0.6}, 0.5, 0.0, t_wood));
  int m_chest = mat(pbr_material("chest_wood", {0.75, 0.6, 0.5}, 0.4, 0.0, t_wood));
  int m_bands = mat(pbr_material("iron_bands", {0.3, 0.3, 0.32}, 0.4, 1.0));
  int m_brass = mat(pbr_material("brass", {0.91, 0.78, 0.42}, 0.25, 1.0));
  int m_chrome = mat(pbr_material("chrome", {0.95, 0.95, 0.95}, 0.2, 1.0));
  int m_lamp_base = mat(pbr_material("lamp_metal", {0.2, 0.2, 0.22}, 0.3, 1.0));
  // The shade's inside and outside are both modelled (Mesh::frustum), so it is single-sided.
  int m_shade = mat(pbr_material("lamp_shade", {0.9, 0.85, 0.7}, 0.9, 0.0));
  json bulb = pbr_material("lamp_bulb", {1.0, 1.0, 1.0}, 0.5, 0.0);
  add_emission(bulb, {1.0, 0.85, 0.6}, 20.0);
  int m_bulb = mat(bulb);
  int m_rug = mat(pbr_material("rug", white, 0.95, 0.0, t_checker));
  json quilt = pbr_material("quilt", {0.9, 0.9, 1.0}, 0.9, 0.0, t_checker);
  add_specular(quilt, 0.3, {1.0, 1.0, 1.0});
  int m_quilt = mat(quilt);
  int m_cardboard = mat(pbr_material("cardboard", {0.62, 0.46, 0.3}, 0.9, 0.0));
  json lattice = pbr_material("lattice", white, 0.7, 0.0, t_lattice);
  lattice["alphaMode"] = "MASK";
  lattice["alphaCutoff"] = 0.5;
  lattice["doubleSided"] = true;
  int m_lattice = mat(lattice);
  json leaf = pbr_material("leaf", white, 0.5, 0.0, t_leaf);
  leaf["alphaMode"] = "MASK";
  leaf["alphaCutoff"] = 0.5;
  leaf["doubleSided"] = true;
  int m_leaf = mat(leaf);
  int m_pot = mat(pbr_material("terracotta", {0.7, 0.35, 0.22}, 0.8, 0.0));
  const glm::dvec3 book_colours[5] = {
      {0.55, 0.1, 0.1}, {0.1, 0.25, 0.5}, {0.15, 0.4, 0.2}, {0.7, 0.6, 0.3}, {0.3, 0.2, 0.35}};
  int m_books[5];
  for (int i = 0; i < 5; ++i)
    m_books[i] = mat(pbr_material("book_" + std::to_string(i), book_colours[i], 0.6, 0.0));

  auto node = [&](const std::string& name, std::vector<std::pair<const Mesh*, int>> prims) {
    w.add_node(json{{"name", name}, {"mesh", w.add_mesh(name, prims)}});
  };
  node("shell", {{&p.floor, m_floor},
                 {&p.bricks, m_bricks},
                 {&p.plaster, m_plaster},
                 {&p.roof, m_roof},
                 {&p.beams, m_beams}});
  node("table", {{&p.varnish, m_varnish}});
  node("lamp", {{&p.lamp_base, m_lamp_base}, {&p.shade, m_shade}, {&p.bulb, m_bulb}});
  node("globe", {{&p.brass, m_brass}, {&p.chrome, m_chrome}});
  node("rug", {{&p.rug, m_rug}});
  node("bookshelf", {{&p.shelf, m_shelf},
                     {&p.books[0], m_books[0]},
                     {&p.books[1], m_books[1]},
                     {&p.books[2], m_books[2]},
                     {&p.books[3], m_books[3]},
                     {&p.books[4], m_books[4]}});
  node("chest", {{&p.chest, m_chest}, {&p.bands, m_bands}});
  node("bed", {{&p.mattress, m_quilt}});
  node("boxes", {{&p.cardboard, m_cardboard}});
  node("lattice_screen", {{&p.lattice, m_lattice}});
  node("plant", {{&p.pot, m_pot}, {&p.leaves, m_leaf}});
  // One chair mesh, two instances (node TRS: the second is turned -90 degrees about +Y).
  int chair = w.add_mesh("chair", {{&p.chair, m_chair}});
  const double s = std::sqrt(0.5);
  w.add_node(json{{"name", "chair_0"}, {"mesh", chair}, {"translation", {-0.9, 0.0, -0.45}}});
  w.add_node(json{{"name", "chair_1"},
                  {"mesh", chair},
                  {"rotation", {0.0, -s, 0.0, s}},
                  {"translation", {-2.0, 0.0, -1.2}}});
  w.add_camera_node("viewpoint", {0.0, 1.6, 0.8});
  w.set_extras(scene_extras("attic", json::object()));
  w.write();
  return w.triangle_count() + p.chair.triangle_count();  // the chair is drawn twice
}

}  // namespace scenegen
