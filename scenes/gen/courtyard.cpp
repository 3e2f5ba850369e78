// pano-scenegen — the outdoor scene: a walled courtyard in the spirit of Wong, Or and Fu's
// 'forbid' (a Forbidden-City-like court). Paving at y = 0; the open court is x in [-20, 20],
// z in [-15, 15] (40 x 30 m), "north" is -z, "east" +x. Around it, inside a 6 m red compound
// wall (x = +-29, z = -29 and z = +16): the main hall to the north on a 1.5 m marble platform
// with steps and a balustrade (a front colonnade of 10 red-lacquered columns, lattice windows,
// a hipped roof with curved slopes, upturned corners and overhanging eaves), an east and a
// west side hall on 0.9 m platforms (colonnades of 9 columns, gabled roofs), and a gate block
// in the south wall (closed lacquered doors with bronze studs, a gabled gate roof). In the
// court: a raised central path, a bronze cauldron on legs, two bronze "lions" on plinths, two
// stone lanterns, and trees whose canopies are alpha-masked leaf cards (alphaMode MASK).
// Camera 'viewpoint' at (4, 1.6, 1), on the paving east of the path. The sky is open: the
// bake's directional lights from the upper hemisphere light the court directly.
//
// Roofs are glazed tiles modelled as geometry: each slope is a grid whose columns follow the
// tube-tile corrugation (period 0.3 m, 8 columns per period) and whose rows are spaced from
// the triangle budget N, so the total is at least N; every roof is a closed slab (tiled top,
// soffit below, fascia and gable strips at its edges) with ridges and hip ridges on top.
// Deterministic: tree jitter and leaf cards come from hash01(…, seed).
#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "courtyard_textures.hpp"
#include "gltf_writer.hpp"
#include "materials.hpp"
#include "panorelight/core/error.hpp"
#include "scenes.hpp"

namespace scenegen {

namespace {

constexpr double kPi = std::numbers::pi;
const dvec3 kUp{0, 1, 0};
const dvec3 kEye{4.0, 1.6, 1.0};  // camera 'viewpoint', in the court east of the path

struct Parts {
  Mesh paving, path, marble, lacquer, wall, wall_base, painted, dark, lattice;
  Mesh roof_yellow, roof_green, roof_grey, soffit, bronze, bark, leaves;
};

// A grid surface P(s, t), s, t in [0, 1], nu x nv cells (2 nu nv triangles), normals by
// central differences; the parametrisation is mirrored in s when needed so that front faces
// and normals point to the side of `want` at the patch's centre.
template <typename P, typename UV>
void patch(Mesh& m, int nu, int nv, dvec3 want, P pos, UV uv) {
  const double hs = 0.5 / nu, ht = 0.5 / nv;
  const dvec3 n0 =
      glm::cross(pos(0.5 + hs, 0.5) - pos(0.5 - hs, 0.5), pos(0.5, 0.5 + ht) - pos(0.5, 0.5 - ht));
  const bool flip = glm::dot(n0, want) < 0;
  auto S = [&](double s) { return flip ? 1.0 - s : s; };
  const uint32_t base = uint32_t(m.positions.size());
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      const double s = double(i) / nu, t = double(j) / nv;
      const dvec3 ds = pos(S(s + hs), t) - pos(S(s - hs), t);
      const dvec3 dt = pos(S(s), t + ht) - pos(S(s), t - ht);
      m.vertex(pos(S(s), t), glm::cross(ds, dt), uv(S(s), t));
    }
  auto at = [&](int i, int j) { return base + uint32_t(j * (nu + 1) + i); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      m.triangle(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      m.triangle(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
}

// A box from `a` to `b` (its axis), with half-sizes `hw` across (horizontal) and `hh` up.
void beam(Mesh& m, dvec3 a, dvec3 b, double hw, double hh, double uv_scale = 1.0) {
  const dvec3 ax = glm::normalize(b - a);
  dvec3 az = glm::cross(ax, kUp);
  az = glm::length(az) < 1e-9 ? dvec3(1, 0, 0) : glm::normalize(az);
  const dvec3 ay = glm::cross(az, ax);
  m.oriented_box((a + b) * 0.5, ax, ay, az, {glm::length(b - a) * 0.5, hh, hw}, uv_scale);
}

// --- roofs ------------------------------------------------------------------------------------

struct RoofSpec {
  double x0, x1, z0, z1;  // eave footprint (plan)
  double y_eave, rise;    // eave height, ridge above the eave
  bool hipped;            // four slopes, ridge along x (needs x1 - x0 > z1 - z0); else gabled
  bool ridge_along_x;     // gabled: the ridge direction
  double period = 0.3, amp = 0.06, thick = 0.25, lift = 0.0;  // tiles, slab, upturned corners
  int cells = 8;                                              // grid columns per tile period
  double ridge_hw = 0.25, ridge_hh = 0.5;                     // ridge half width, half height
  bool rafters = true;                                        // rafter ends under the eaves
  Mesh* tiles = nullptr;
};

// One slope: plan points a*c + o*(e - d) for c in [c0, c1] (along the eave) and d in
// [0, dmax(c)] (inward from the eave), dmax = H, or limited by the hips on a hipped roof.
struct Slope {
  const RoofSpec* r;
  dvec3 o, a;
  double e, c0, c1, H;
  bool hip;
  int nu;
  double length;  // arc length eave -> ridge at full depth
};

double profile(const RoofSpec& r, double H, double d) {
  const double u = d / H;  // concave slope: gentle at the eave, steep toward the ridge
  return r.rise * (0.35 * u + 0.65 * u * u);
}

double corner_lift(const RoofSpec& r, double H, dvec3 p) {
  if (r.lift <= 0) return 0.0;
  const double R = std::min(3.0, 0.6 * H);
  double best = 0;
  for (double x : {r.x0, r.x1})
    for (double z : {r.z0, r.z1}) {
      const double k = std::max(0.0, 1.0 - std::hypot(p.x - x, p.z - z) / R);
      best = std::max(best, k * k);
    }
  return r.lift * best;
}

std::vector<Slope> slopes_of(const RoofSpec& r) {
  std::vector<dvec3> outs;
  double H;
  if (r.hipped) {
    outs = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}};
    H = (r.z1 - r.z0) / 2;
  } else if (r.ridge_along_x) {
    outs = {{0, 0, 1}, {0, 0, -1}};
    H = (r.z1 - r.z0) / 2;
  } else {
    outs = {{1, 0, 0}, {-1, 0, 0}};
    H = (r.x1 - r.x0) / 2;
  }
  std::vector<Slope> out;
  for (dvec3 o : outs) {
    Slope s{&r, o, glm::cross(kUp, o), -1e30, 1e30, -1e30, H, r.hipped, 0, 0};
    for (double x : {r.x0, r.x1})
      for (double z : {r.z0, r.z1}) {
        const dvec3 p(x, 0, z);
        s.e = std::max(s.e, glm::dot(p, o));
        s.c0 = std::min(s.c0, glm::dot(p, s.a));
        s.c1 = std::max(s.c1, glm::dot(p, s.a));
      }
    s.nu = std::max(r.cells, int(std::ceil((s.c1 - s.c0) / r.period * r.cells)));
    for (int k = 0; k < 32; ++k) {
      const double d0 = H * k / 32, d1 = H * (k + 1) / 32;
      s.length += std::hypot(d1 - d0, profile(r, H, d1) - profile(r, H, d0));
    }
    out.push_back(s);
  }
  return out;
}

// Surface point of slope `sl` at (s, t); `tiles` adds the corrugation, else the soffit below.
dvec3 slope_point(const Slope& sl, double s, double t, bool tiles) {
  const RoofSpec& r = *sl.r;
  const double c = sl.c0 + s * (sl.c1 - sl.c0);
  double dmax = sl.hip ? std::min({sl.H, c - sl.c0, sl.c1 - c}) : sl.H;
  dmax = std::max(dmax, 1e-3);
  const double d = t * dmax;
  dvec3 p = sl.a * c + sl.o * (sl.e - d);
  p.y = r.y_eave + profile(r, sl.H, d) + corner_lift(r, sl.H, p);
  if (tiles)
    p.y += r.amp * (0.5 + 0.5 * std::cos(2 * kPi * c / r.period));
  else
    p.y -= r.thick;
  return p;
}

int slope_rows(const Slope& sl, double density) {
  return std::max(2, int(std::ceil(density * sl.length)));
}

// Triangles of the density-dependent parts (tiled tops and gable strips).
size_t roof_rows_triangles(const std::vector<Slope>& slopes, double density) {
  size_t n = 0;
  for (const Slope& sl : slopes) {
    const size_t nv = size_t(slope_rows(sl, density));
    n += 2 * size_t(sl.nu) * nv + (sl.hip ? 0 : 2 * 2 * nv);
  }
  return n;
}

void build_slope(const Slope& sl, int nv, Parts& p) {
  const RoofSpec& r = *sl.r;
  const double cr = r.period * 4, vr = 1.4;  // texture repeats: 4 tiles across, 4 courses
  auto top = [&](double s, double t) { return slope_point(sl, s, t, true); };
  auto bot = [&](double s, double t) { return slope_point(sl, s, t, false); };
  auto tuv = [&](double s, double t) {
    const double c = sl.c0 + s * (sl.c1 - sl.c0);
    const double dmax = sl.hip ? std::min({sl.H, c - sl.c0, sl.c1 - c}) : sl.H;
    return dvec2(c / cr, -t * std::max(dmax, 1e-3) / vr);
  };
  patch(*r.tiles, sl.nu, nv, kUp, top, tuv);
  const int soffit_nu = std::max(2, sl.nu / r.cells);
  patch(p.soffit, soffit_nu, 6, -kUp, bot, [&](double s, double t) { return tuv(s, t) * 0.5; });
  // Fascia: the eave edge from the soffit up to the tiles (matching the tiles' columns).
  patch(
      *r.tiles, sl.nu, 1, sl.o,
      [&](double s, double v) { return glm::mix(bot(s, 0), top(s, 0), std::clamp(v, 0., 1.)); },
      [&](double s, double v) { return dvec2(tuv(s, 0).x, v * 0.1); });
  if (!sl.hip)
    for (int end = 0; end < 2; ++end) {  // gable (barge) strips at both ends of the slope
      const double se = end;
      patch(
          *r.tiles, nv, 1, end ? sl.a : -sl.a,
          [&](double t, double v) {
            return glm::mix(bot(se, t), top(se, t), std::clamp(v, 0., 1.));
          },
          [&](double t, double v) { return dvec2(v * 0.1, tuv(se, t).y); });
    }
  if (r.rafters) {  // rafter ends under the eave, every 0.4 m
    const int n = int((sl.c1 - sl.c0 - 0.6) / 0.4);
    for (int i = 0; i <= n; ++i) {
      const double s = (0.3 + 0.4 * i) / (sl.c1 - sl.c0);
      const dvec3 q = bot(s, 0.0);
      const dvec3 a = q - sl.o * 0.02 - kUp * 0.07, b = q - sl.o * 0.5 - kUp * 0.07;
      beam(p.painted, a, b, 0.05, 0.06, 0.5);
    }
  }
}

void build_ridges(const RoofSpec& r, const std::vector<Slope>& slopes, Parts& p) {
  const Slope& f = slopes[0];  // the first slope's frame: ridge along f.a at d = H
  const double hh = std::max(r.ridge_hh, 1.65 * r.rise * r.ridge_hw / f.H + r.amp + 0.02);
  const double ca = r.hipped ? f.c0 + f.H : f.c0 - 0.05, cb = r.hipped ? f.c1 - f.H : f.c1 + 0.05;
  auto ridge_point = [&](double c) {
    dvec3 q = f.a * c + f.o * (f.e - f.H);
    q.y = r.y_eave + r.rise + r.amp + corner_lift(r, f.H, q);
    return q;
  };
  if (cb > ca) beam(*r.tiles, ridge_point(ca), ridge_point(cb), r.ridge_hw, hh, 0.5);
  if (!r.hipped) return;
  // Ridge-end ornaments and the four hip ridges (from the eave corners to the ridge ends).
  for (double c : {ca, cb}) {
    const dvec3 q = ridge_point(c);
    p.roof_yellow.box(q + dvec3(-0.35, hh * 0.5, -0.3), q + dvec3(0.35, hh + 1.1, 0.3), 0.5);
  }
  for (int k = 0; k < 2; ++k) {  // the slopes facing +z and -z, each with two hips
    const Slope& sl = slopes[k];
    for (int end = 0; end < 2; ++end) {
      const int segs = 12;
      auto hip = [&](double u) {
        const double c = end ? sl.c1 - u * sl.H : sl.c0 + u * sl.H;
        dvec3 q = sl.a * c + sl.o * (sl.e - u * sl.H);
        q.y = r.y_eave + profile(r, sl.H, u * sl.H) + corner_lift(r, sl.H, q) + r.amp;
        return q;
      };
      for (int i = 0; i < segs; ++i) {
        const dvec3 a = hip(double(i) / segs), b = hip(double(i + 1) / segs);
        const dvec3 ext = glm::normalize(b - a) * 0.03;
        beam(*r.tiles, a - ext, b + ext, 0.18, 0.18, 0.5);
      }
    }
  }
}

// Triangles of the roofs' parts that do not depend on the row density (soffits, fascias,
// rafter ends, ridges, hips, ornaments): built once into scratch meshes, less the rows' share.
size_t roof_fixed_triangles(std::vector<RoofSpec> roofs) {
  Parts scratch;
  std::vector<Slope> flat;
  for (RoofSpec& r : roofs) r.tiles = &scratch.roof_grey;
  for (const RoofSpec& r : roofs) {
    const std::vector<Slope> slopes = slopes_of(r);
    for (const Slope& sl : slopes) build_slope(sl, slope_rows(sl, 0.0), scratch);
    build_ridges(r, slopes, scratch);
    flat.insert(flat.end(), slopes.begin(), slopes.end());
  }
  size_t n = 0;
  for (const Mesh* m :
       {&scratch.roof_grey, &scratch.roof_yellow, &scratch.soffit, &scratch.painted})
    n += m->triangle_count();
  return n - roof_rows_triangles(flat, 0.0);
}

// All roofs at the row density that brings the scene to at least `need` triangles.
void build_roofs(const std::vector<RoofSpec>& roofs, size_t need, Parts& p) {
  std::vector<std::vector<Slope>> all;
  std::vector<Slope> flat;
  for (const RoofSpec& r : roofs) {
    all.push_back(slopes_of(r));
    flat.insert(flat.end(), all.back().begin(), all.back().end());
  }
  // The smallest density (bisection) whose rows reach `need`.
  double lo = 0.0, hi = 1.0;
  while (roof_rows_triangles(flat, hi) < need && hi < 1e6) hi *= 2;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (roof_rows_triangles(flat, mid) >= need ? hi : lo) = mid;
  }
  for (size_t k = 0; k < roofs.size(); ++k) {
    for (const Slope& sl : all[k]) build_slope(sl, slope_rows(sl, hi), p);
    build_ridges(roofs[k], all[k], p);
  }
}

// --- buildings ----------------------------------------------------------------------------

// A column: marble base drum, red-lacquered shaft, painted bracket set on top.
void column(Parts& p, dvec3 base, double height, double radius) {
  p.marble.cylinder(base, radius * 1.45, 0.25, 32, 1.0);
  p.lacquer.cylinder(base + dvec3(0, 0.25, 0), radius, height - 0.25, 32, 1.0);
  const dvec3 top = base + dvec3(0, height, 0);
  for (int k = 0; k < 3; ++k) {  // bracket tiers, crossing, growing upward
    const double w = radius * (1.1 + 0.45 * k), y = top.y + 0.18 * k;
    p.painted.box({top.x - w, y, top.z - radius}, {top.x + w, y + 0.18, top.z + radius}, 0.5);
    p.painted.box({top.x - radius, y, top.z - w}, {top.x + radius, y + 0.18, top.z + w}, 0.5);
  }
}

// Steps: `n` boxes of `rise` each, from the platform edge at `edge` (a coordinate along `dir`,
// +-x or +-z) outward along `dir`; the lowest step reaches farthest (`run` per step).
// Spans [lo, hi] across.
void steps(Mesh& m, double edge, dvec3 dir, double lo, double hi, int n, double rise, double run) {
  const double sign = dir.x + dir.z;
  for (int k = 0; k < n; ++k) {
    const double y = rise * (k + 1), a = edge, b = edge + sign * run * (n - k);
    const double u0 = std::min(a, b), u1 = std::max(a, b);
    if (dir.z != 0)
      m.box({lo, 0, u0}, {hi, y, u1}, 1.0, true);
    else
      m.box({u0, 0, lo}, {u1, y, hi}, 1.0, true);
  }
}

// Lattice window bay on a wall facing `n` (+z or -x or +x): lacquer dado, dark backing,
// alpha-masked lattice card in front. `c` is the bay centre on the wall face at floor level.
void window_bay(Parts& p, dvec3 c, dvec3 n, double width, double y0, double y1) {
  const dvec3 t = glm::cross(kUp, n);  // along the wall
  auto slab = [&](Mesh& m, double ya, double yb, double out) {
    m.oriented_box(c + n * (out * 0.5) + kUp * (0.5 * (ya + yb)), t, kUp, n,
                   {width * 0.5, 0.5 * (yb - ya), out * 0.5}, 0.5);
  };
  slab(p.lacquer, y0, y0 + 1.3, 0.08);
  slab(p.dark, y0 + 1.3, y1, 0.03);
  slab(p.lacquer, y1, y1 + 0.15, 0.1);
  const dvec3 q = c + n * 0.06;
  const double w = width * 0.5 - 0.05;
  p.lattice.quad_metric(q - t * w + kUp * (y0 + 1.3), q + t * w + kUp * (y0 + 1.3),
                        q + t * w + kUp * y1, q - t * w + kUp * y1, 0.6);
}

void build_main_hall(Parts& p, std::vector<RoofSpec>& roofs) {
  const double y0 = 1.5;  // platform top
  p.marble.box({-16, 0, -25}, {16, y0, -15}, 2.0);
  steps(p.marble, -15, {0, 0, 1}, -5, 5, 6, 0.25, 0.4);
  // Balustrade along the platform's front edge (not over the steps) and its sides.
  for (int side = 0; side < 2; ++side) {
    const double sx = side ? 1.0 : -1.0;
    for (int i = 0; i <= 7; ++i) {
      const double x = sx * (5.2 + 1.5 * i);
      p.marble.box({x - 0.11, y0, -15.3}, {x + 0.11, y0 + 1.0, -15.08}, 0.5);
    }
    p.marble.box({std::min(sx * 5.2, sx * 15.7), y0 + 0.75, -15.25},
                 {std::max(sx * 5.2, sx * 15.7), y0 + 0.85, -15.13}, 0.5);
    p.marble.box({std::min(sx * 5.2, sx * 15.7), y0 + 0.05, -15.25},
                 {std::max(sx * 5.2, sx * 15.7), y0 + 0.15, -15.13}, 0.5);
  }
  // Body (closed, reaching into the roof's underside), colonnade, frieze and veranda ceiling.
  p.wall.box({-14, y0, -24}, {14, 9.5, -18.5}, 2.0);
  for (int i = 0; i < 10; ++i) column(p, {-13.5 + 3.0 * i, y0, -16.5}, 6.0, 0.35);
  p.painted.box({-14.7, 7.3, -16.85}, {14.7, 9.3, -16.15}, 1.0);
  for (double x : {-14.7, 14.3}) p.painted.box({x, 7.3, -18.5}, {x + 0.4, 9.3, -16.15}, 1.0);
  p.painted.box({-14.7, 8.9, -18.5}, {14.7, 9.05, -16.15}, 1.0);
  for (int i = 0; i < 9; ++i) window_bay(p, {-12.0 + 3.0 * i, 0, -18.5}, {0, 0, 1}, 2.5, y0, 7.0);
  RoofSpec r{-17, 17, -27, -14.3, 8.3, 5.0, true, true};
  r.lift = 0.8;
  r.ridge_hh = 0.55;
  r.tiles = &p.roof_yellow;
  roofs.push_back(r);
}

// The east (sx = +1) or west (sx = -1) side hall; its colonnade faces the court.
void build_side_hall(Parts& p, std::vector<RoofSpec>& roofs, double sx) {
  const double y0 = 0.9;
  auto X = [&](double a, double b) {
    return std::array<double, 2>{std::min(sx * a, sx * b), std::max(sx * a, sx * b)};
  };
  auto plat = X(19, 28.4);
  p.marble.box({plat[0], 0, -12.5}, {plat[1], y0, 15.0}, 2.0);
  steps(p.marble, sx * 19, {-sx, 0, 0}, -2.5, 2.5, 3, 0.3, 0.4);
  auto body = X(21.4, 28.4);
  p.wall.box({body[0], y0, -11.5}, {body[1], 5.95, 14.0}, 2.0);
  for (int i = 0; i < 9; ++i) column(p, {sx * 20, y0, -10.5 + 3.0 * i}, 4.2, 0.3);
  auto fr = X(19.75, 20.25);
  p.painted.box({fr[0], 4.9, -11.7}, {fr[1], 6.3, 14.2}, 1.0);
  auto ceil = X(20.25, 21.4);
  p.painted.box({ceil[0], 5.75, -11.7}, {ceil[1], 5.9, 14.2}, 1.0);
  for (int i = 0; i < 8; ++i)
    window_bay(p, {sx * 21.4, 0, -9.0 + 3.0 * i}, {-sx, 0, 0}, 2.5, y0, 5.0);
  RoofSpec r{std::min(sx * 18.3, sx * 30.0),
             std::max(sx * 18.3, sx * 30.0),
             -13.0,
             15.3,
             5.8,
             3.6,
             false,
             false};
  r.lift = 0.5;
  r.ridge_hh = 0.45;
  r.ridge_hw = 0.2;
  r.tiles = &p.roof_green;
  roofs.push_back(r);
  // Gable ends: walls stepping up under the roof over the veranda and the body, in slabs
  // whose tops stay under the soffit (u = sx * x from the court-side eave to the back eave).
  const double H = (r.x1 - r.x0) / 2;
  for (int k = 0; k < 10; ++k) {
    const double ua = 19.8 + 0.86 * k, ub = ua + 0.86;
    const double d = std::clamp(std::min({ua - 18.3, 30.0 - ua, ub - 18.3, 30.0 - ub}), 0.0, H);
    const double top = r.y_eave - r.thick + profile(r, H, d) - 0.03;
    auto g = X(ua, ub);
    for (double z : {-11.7, 13.8}) p.wall.box({g[0], 5.6, z}, {g[1], top, z + 0.4}, 2.0);
  }
}

void build_walls_and_gate(Parts& p, std::vector<RoofSpec>& roofs) {
  // Compound wall segments (x0, x1, z0, z1): north, east, west, south-west, south-east.
  const double segs[][4] = {{-29.6, 29.6, -29.6, -28.4},
                            {28.4, 29.6, -29.6, 16.6},
                            {-29.6, -28.4, -29.6, 16.6},
                            {-29.6, -6.0, 15.4, 16.6},
                            {6.0, 29.6, 15.4, 16.6}};
  for (const auto& s : segs) {
    p.wall_base.box({s[0] - 0.05, 0, s[2] - 0.05}, {s[1] + 0.05, 0.6, s[3] + 0.05}, 1.0);
    p.wall.box({s[0], 0.6, s[2]}, {s[1], 6.1, s[3]}, 2.0);
    const bool along_x = s[1] - s[0] > s[3] - s[2];
    RoofSpec c{s[0] - 0.3, s[1] + 0.3, s[2] - 0.3, s[3] + 0.3, 6.0, 0.45, false, along_x};
    c.period = 0.25;
    c.amp = 0.03;
    c.thick = 0.08;
    c.cells = 4;
    c.ridge_hw = 0.06;
    c.ridge_hh = 0.08;
    c.rafters = false;
    c.tiles = &p.roof_grey;
    roofs.push_back(c);
  }
  // Gate block with its passage and closed doors; bronze studs on the doors' court side.
  panel_with_holes(p.wall, Frame{{0, 0, 14.8}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
                   {{-6, 0}, {6, 0}, {6, 7.3}, {-6, 7.3}}, {Rect{{-2.2, 0}, {2.2, 4.6}}}, 3.4, 2.0);
  p.wall_base.box({-6.1, 0, 14.7}, {6.1, 0.6, 18.3}, 1.0);
  for (int leaf = 0; leaf < 2; ++leaf) {
    const double xa = leaf ? 0.02 : -2.2, xb = leaf ? 2.2 : -0.02;
    p.lacquer.box({xa, 0, 16.5}, {xb, 4.6, 16.7}, 1.0);
    for (int row = 0; row < 9; ++row)
      for (int col = 0; col < 5; ++col)
        p.bronze.uv_sphere({xa + 0.3 + 0.4 * col, 0.6 + 0.45 * row, 16.5}, 0.07, 12);
  }
  for (double x : {-6.0, 5.6})
    for (int k = 0; k < 6; ++k) {  // gable walls of the gate roof, stepping up
      const double za = 14.8 + 0.567 * k, zb = za + 0.567;
      const double d = std::min({za - 13.6, 19.4 - zb, zb - 13.6, 19.4 - za});
      const double H = 2.9, u = std::min(d, H) / H;
      const double top = 7.0 - 0.25 + 2.4 * (0.35 * u + 0.65 * u * u) - 0.03;
      p.wall.box({x, 7.2, za}, {x + 0.4, std::max(7.3, top), zb}, 2.0);
    }
  RoofSpec g{-7.5, 7.5, 13.6, 19.4, 7.0, 2.4, false, true};
  g.lift = 0.5;
  g.ridge_hh = 0.4;
  g.ridge_hw = 0.2;
  g.tiles = &p.roof_yellow;
  roofs.push_back(g);
}

// --- court ----------------------------------------------------------------------------------

// A closed surface of revolution about +Y through `base`: profile points (r, y) from the
// bottom pole to the top pole (r > 0 everywhere; tiny at the poles).
void lathe(Mesh& m, dvec3 base, const std::vector<dvec2>& prof, int around, int per_segment) {
  const int n = int(prof.size());
  auto at = [&](double t) {
    const double f = std::clamp(t, 0.0, 1.0) * (n - 1);
    const int k = std::min(int(f), n - 2);
    return glm::mix(prof[k], prof[k + 1], f - k);
  };
  const dvec2 mid_t = prof[n / 2] - prof[n / 2 - 1];
  const dvec2 mid_n(mid_t.y, -mid_t.x);  // outward normal of the profile at its middle
  const double phi_mid = kPi;
  patch(
      m, around, (n - 1) * per_segment,
      dvec3(mid_n.x * std::cos(phi_mid), mid_n.y, -mid_n.x * std::sin(phi_mid)),
      [&](double s, double t) {
        const dvec2 q = at(t);
        const double phi = 2 * kPi * s;
        return base + dvec3(q.x * std::cos(phi), q.y, -q.x * std::sin(phi));
      },
      [&](double s, double t) { return dvec2(s * 2, t); });
}

void build_court(Parts& p) {
  p.paving.box({-29, -0.3, -29}, {29, 0, 18.5}, 4.0);
  p.path.box({-3, 0, -12.6}, {3, 0.04, 14.8}, 3.0, true);
  // The bronze cauldron (ding) on a marble base, three legs, two handles.
  const dvec3 cz{0, 0, -8.5};
  p.marble.box(cz + dvec3(-1.0, 0, -1.0), cz + dvec3(1.0, 0.3, 1.0), 1.0);
  for (int k = 0; k < 3; ++k) {
    const double a = 2 * kPi * k / 3 + 0.5;
    p.bronze.cylinder(cz + dvec3(0.35 * std::cos(a), 0.3, -0.35 * std::sin(a)), 0.07, 0.25, 16);
  }
  lathe(p.bronze, cz,
        {{0.001, 0.5},
         {0.3, 0.5},
         {0.55, 0.6},
         {0.68, 0.85},
         {0.72, 1.15},
         {0.8, 1.22},
         {0.8, 1.3},
         {0.62, 1.32},
         {0.56, 1.45},
         {0.42, 1.65},
         {0.16, 1.8},
         {0.12, 1.95},
         {0.2, 2.05},
         {0.001, 2.15}},
        64, 6);
  for (double sx : {-1.0, 1.0})
    p.bronze.box(cz + dvec3(sx * 0.62 - 0.05, 1.28, -0.25), cz + dvec3(sx * 0.62 + 0.05, 1.6, 0.25),
                 1.0);
  // Two bronze lions (displaced spheres) on marble plinths beside the main steps.
  for (int side = 0; side < 2; ++side) {
    const double x = side ? 6.5 : -6.5, z = -13.5;
    p.marble.box({x - 0.8, 0, z - 0.8}, {x + 0.8, 1.3, z + 0.8}, 1.0);
    const uint32_t sd = 300 + uint32_t(side);
    p.bronze.displaced_sphere({x, 1.95, z}, 0.75, 96, [&](dvec3 d) {
      return 1.0 + 0.2 * (value_noise(3 * d.x + 7, 3 * d.y + 3 * d.z, sd) - 0.5) +
             0.08 * (value_noise(9 * d.x, 9 * d.z + 5 * d.y, sd + 10) - 0.5) +
             0.2 * std::max(0.0, d.y) * std::max(0.0, d.z);  // the head, facing the court
    });
  }
  // Stone lanterns: base, four posts (an open lantern house), cap.
  for (double x : {-5.0, 5.0}) {
    const dvec3 b{x, 0, 5.0};
    p.marble.box(b + dvec3(-0.3, 0, -0.3), b + dvec3(0.3, 0.9, 0.3), 0.5);
    for (double dx : {-0.22, 0.18})
      for (double dz : {-0.22, 0.18})
        p.marble.box(b + dvec3(dx, 0.9, dz), b + dvec3(dx + 0.04, 1.6, dz + 0.04), 0.5);
    p.marble.box(b + dvec3(-0.4, 1.6, -0.4), b + dvec3(0.4, 1.75, 0.4), 0.5);
    p.marble.box(b + dvec3(-0.2, 1.75, -0.2), b + dvec3(0.2, 1.95, 0.2), 0.5);
  }
}

// A tube along `centre(t)` with radius `radius(t)`, t in [0, 1], outward normals.
template <typename C, typename R>
void tube(Mesh& m, int around, int rings, C centre, R radius) {
  auto pos = [&](double s, double t) {
    const double tc = std::clamp(t, 0.0, 1.0);
    const dvec3 c = centre(tc), ax = glm::normalize(centre(std::min(1.0, tc + 0.01)) -
                                                    centre(std::max(0.0, tc - 0.01)));
    dvec3 e1 = glm::cross(ax, dvec3(0, 0, 1));
    if (glm::length(e1) < 1e-6) e1 = glm::cross(ax, dvec3(1, 0, 0));
    e1 = glm::normalize(e1);
    const dvec3 e2 = glm::cross(ax, e1);
    const double phi = 2 * kPi * s;
    return c + radius(tc) * (std::cos(phi) * e1 + std::sin(phi) * e2);
  };
  const dvec3 want = pos(0.5, 0.5) - centre(0.5);
  patch(m, around, rings, want, pos, [&](double s, double t) { return dvec2(s, t * 3); });
}

void build_tree(Parts& p, dvec3 base, int leaves, uint32_t seed, int id) {
  auto h = [&](int i, int k) { return hash01(id * 100000 + i, k, seed); };
  const double height = 6.0 + 1.0 * h(0, 0), lean_a = 2 * kPi * h(0, 1), lean = 0.4 * h(0, 2);
  const dvec3 lean_v(lean * std::cos(lean_a), 0, lean * std::sin(lean_a));
  auto trunk_c = [&](double t) { return base + dvec3(0, height * t, 0) + lean_v * (t * t); };
  tube(p.bark, 16, 16, trunk_c, [&](double t) {
    return 0.3 - 0.26 * t + 0.18 * std::pow(1.0 - t, 8.0);  // root flare, tapering up
  });
  const dvec3 crown = trunk_c(0.92);
  for (int b = 0; b < 5; ++b) {  // branches from the upper trunk toward the crown's edge
    const double t0 = 0.5 + 0.3 * h(b + 1, 3), a = 2 * kPi * (b + h(b + 1, 4)) / 5;
    const dvec3 from = trunk_c(t0);
    const dvec3 to = from + dvec3(2.2 * std::cos(a), 1.0 + 0.8 * h(b + 1, 5), 2.2 * std::sin(a));
    tube(
        p.bark, 8, 6,
        [&](double t) { return glm::mix(from, to, t) + dvec3(0, 0.4 * t * (1 - t), 0); },
        [&](double t) { return 0.12 - 0.09 * t; });
  }
  // Leaf cards (0.8 m, random orientations) filling an ellipsoidal crown, denser outside.
  const dvec3 rad(3.0, 2.0, 3.0);
  for (int i = 0; i < leaves; ++i) {
    dvec3 d;
    int tries = 0;
    do {
      d = dvec3(2 * h(i, 10 + tries) - 1, 2 * h(i, 40 + tries) - 1, 2 * h(i, 70 + tries) - 1);
    } while (glm::dot(d, d) > 1.0 && ++tries < 30);
    if (glm::dot(d, d) > 1.0 || glm::length(d) < 1e-6) d = dvec3(0, 1, 0);
    const double r = 0.55 + 0.45 * std::cbrt(h(i, 100));
    const dvec3 c = crown + glm::normalize(d) * r * rad;
    const double th = std::acos(2 * h(i, 101) - 1), ph = 2 * kPi * h(i, 102);
    const dvec3 n(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
    dvec3 t1 = glm::cross(n, kUp);
    t1 = glm::length(t1) < 1e-3 ? dvec3(1, 0, 0) : glm::normalize(t1);
    const dvec3 t2 = glm::cross(n, t1);
    const double s = 0.4;
    p.leaves.quad(c - t1 * s - t2 * s, c + t1 * s - t2 * s, c + t1 * s + t2 * s,
                  c - t1 * s + t2 * s, {0, 1}, {1, 1}, {1, 0}, {0, 0});
  }
  // A marble curb around the trunk.
  p.marble.box(base + dvec3(-0.9, 0, -0.9), base + dvec3(0.9, 0.15, -0.75), 0.5);
  p.marble.box(base + dvec3(-0.9, 0, 0.75), base + dvec3(0.9, 0.15, 0.9), 0.5);
  p.marble.box(base + dvec3(-0.9, 0, -0.75), base + dvec3(-0.75, 0.15, 0.75), 0.5);
  p.marble.box(base + dvec3(0.75, 0, -0.75), base + dvec3(0.9, 0.15, 0.75), 0.5);
}

constexpr double kTreeSpots[][2] = {{-10, -5},    {10, -5},    {-10, 7},    {10, 7},
                                    {-14.5, -10}, {14.5, -10}, {-14.5, 11}, {14.5, 11}};

}  // namespace

size_t write_courtyard(const CourtyardOptions& o) {
  if (o.triangles < 50000 || o.triangles > 50000000)
    pano::throw_usage("--triangles must lie in [50000, 50000000] (got {})", o.triangles);
  if (o.trees < 0 || o.trees > 8) pano::throw_usage("--trees must lie in [0, 8] (got {})", o.trees);
  if (o.leaves < 1 || o.leaves > 100000)
    pano::throw_usage("--leaves must lie in [1, 100000] (got {})", o.leaves);
  GltfWriter w(o.out);
  Parts p;
  std::vector<RoofSpec> roofs;
  build_court(p);
  build_main_hall(p, roofs);
  build_side_hall(p, roofs, 1.0);
  build_side_hall(p, roofs, -1.0);
  build_walls_and_gate(p, roofs);
  for (int i = 0; i < o.trees; ++i) {
    const double jx = hash01(i, 1, o.seed) - 0.5, jz = hash01(i, 2, o.seed) - 0.5;
    build_tree(p, {kTreeSpots[i][0] + jx, 0.0, kTreeSpots[i][1] + jz}, o.leaves, o.seed, i);
  }
  // Everything but the roofs is built; the roofs' rows take what the rest leaves of the budget.
  size_t fixed = roof_fixed_triangles(roofs);
  for (Mesh* m : {&p.paving, &p.path, &p.marble, &p.lacquer, &p.wall, &p.wall_base, &p.painted,
                  &p.dark, &p.lattice, &p.bronze, &p.bark, &p.leaves})
    fixed += m->triangle_count();
  const size_t budget = size_t(o.triangles);
  build_roofs(roofs, budget > fixed ? budget - fixed : 0, p);

  // Textures and materials.
  const int t_paving = w.add_texture(paving_texture(256));
  const int t_marble = w.add_texture(marble_texture(256));
  const int t_lacquer = w.add_texture(lacquer_texture(128));
  const int t_tiles = w.add_texture(roof_tiles_texture(128));
  const int t_painted = w.add_texture(painted_texture(128));
  const int t_leaves = w.add_texture(leaf_cluster_texture(256));
  const int t_lattice = w.add_texture(lattice_texture(128));
  const int t_bark = w.add_texture(wood_texture(128));
  auto mat = [&](json m) { return w.add_material(std::move(m)); };
  auto masked = [](json m) {
    m["alphaMode"] = "MASK";
    m["alphaCutoff"] = 0.5;
    m["doubleSided"] = true;
    return m;
  };
  const glm::dvec3 white(1.0);
  const int m_paving = mat(pbr_material("paving", white, 0.85, 0.0, t_paving));
  const int m_path = mat(pbr_material("path_granite", {1.0, 0.97, 0.92}, 0.7, 0.0, t_paving));
  const int m_marble = mat(pbr_material("marble", white, 0.45, 0.0, t_marble));
  json lacquer = pbr_material("red_lacquer", white, 0.25, 0.0, t_lacquer);
  add_specular(lacquer, 1.0, {1.0, 0.95, 0.9});  // glossy lacquer coat
  const int m_lacquer = mat(lacquer);
  const int m_wall = mat(pbr_material("red_wall", {0.85, 0.55, 0.5}, 0.95, 0.0, t_lacquer));
  const int m_wall_base = mat(pbr_material("wall_base", {0.55, 0.53, 0.5}, 0.9, 0.0, t_marble));
  const int m_painted = mat(pbr_material("painted_beams", white, 0.7, 0.0, t_painted));
  const int m_dark = mat(pbr_material("window_paper", {0.12, 0.1, 0.08}, 0.9, 0.0));
  const int m_lattice = mat(masked(pbr_material("lattice", white, 0.6, 0.0, t_lattice)));
  json yellow = pbr_material("glazed_tiles_yellow", {0.95, 0.68, 0.18}, 0.35, 0.0, t_tiles);
  add_specular(yellow, 0.8, white);
  const int m_yellow = mat(yellow);
  json green = pbr_material("glazed_tiles_green", {0.25, 0.55, 0.35}, 0.35, 0.0, t_tiles);
  add_specular(green, 0.8, white);
  const int m_green = mat(green);
  const int m_grey = mat(pbr_material("grey_tiles", {0.45, 0.45, 0.47}, 0.8, 0.0, t_tiles));
  const int m_soffit = mat(pbr_material("eave_soffit", {0.6, 0.75, 0.7}, 0.8, 0.0, t_painted));
  const int m_bronze = mat(pbr_material("bronze", {0.62, 0.42, 0.24}, 0.35, 1.0));
  const int m_bark = mat(pbr_material("bark", {0.6, 0.55, 0.5}, 0.95, 0.0, t_bark));
  const int m_leaves = mat(masked(pbr_material("leaves", white, 0.6, 0.0, t_leaves)));

  auto node = [&](const std::string& name, std::vector<std::pair<const Mesh*, int>> prims) {
    w.add_node(json{{"name", name}, {"mesh", w.add_mesh(name, prims)}});
  };
  node("court", {{&p.paving, m_paving}, {&p.path, m_path}});
  node("buildings", {{&p.marble, m_marble},
                     {&p.lacquer, m_lacquer},
                     {&p.wall, m_wall},
                     {&p.wall_base, m_wall_base},
                     {&p.painted, m_painted},
                     {&p.dark, m_dark},
                     {&p.lattice, m_lattice}});
  node("roofs", {{&p.roof_yellow, m_yellow},
                 {&p.roof_green, m_green},
                 {&p.roof_grey, m_grey},
                 {&p.soffit, m_soffit}});
  node("bronzes", {{&p.bronze, m_bronze}});
  node("trees", {{&p.bark, m_bark}, {&p.leaves, m_leaves}});
  w.add_camera_node("viewpoint", kEye);
  w.set_extras(scene_extras(
      "courtyard",
      json{
          {"triangles", o.triangles}, {"trees", o.trees}, {"leaves", o.leaves}, {"seed", o.seed}}));
  w.write();
  return w.triangle_count();
}

}  // namespace scenegen
