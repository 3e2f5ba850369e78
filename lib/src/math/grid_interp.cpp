// Interpolation between the lights of a light grid (grid_interp.hpp).
#include "panorelight/math/grid_interp.hpp"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <utility>

#include "panorelight/core/error.hpp"

namespace pano {
namespace {

constexpr double kPi = std::numbers::pi;

double det3(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  return glm::dot(a, glm::cross(b, c));
}

// Triangulated convex hull of unit vectors (Qhull, reentrant API): facets as index triples.
std::vector<std::array<uint32_t, 3>> hull(const std::vector<glm::dvec3>& dirs,
                                          const std::string& spec) {
  if (dirs.size() < 4) throw_input("", "light grid {}: fewer than 4 lights, no hull", spec);
  std::vector<coordT> pts(dirs.size() * 3);
  for (size_t i = 0; i < dirs.size(); ++i) {
    pts[3 * i] = dirs[i].x;
    pts[3 * i + 1] = dirs[i].y;
    pts[3 * i + 2] = dirs[i].z;
  }
  qhT qh_qh;
  qhT* qh = &qh_qh;
  QHULL_LIB_CHECK
  qh_zero(qh, nullptr);
  char flags[] = "qhull Qt";
  FILE* devnull = std::fopen("/dev/null", "w");
  int err = qh_new_qhull(qh, 3, int(dirs.size()), pts.data(), False, flags, nullptr, devnull);
  std::vector<std::array<uint32_t, 3>> tris;
  if (!err) {
    facetT* facet;
    FORALLfacets {
      std::array<uint32_t, 3> t{};
      int n = 0;
      vertexT *vertex, **vertexp;
      FOREACHvertex_(facet->vertices) {
        if (n < 3) t[n] = uint32_t(qh_pointid(qh, vertex->point));
        ++n;
      }
      if (n != 3) {
        err = 1;
        break;
      }
      tris.push_back(t);
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong, totlong;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (devnull) std::fclose(devnull);
  if (err || tris.size() != 2 * dirs.size() - 4)
    throw_input("", "light grid {}: no triangulated convex hull of its directions ({} facets)",
                spec, tris.size());
  // Outward counter-clockwise order, then a canonical rotation (smallest index first) and
  // sorted order, so that the table does not depend on Qhull's facet order.
  for (auto& t : tris) {
    const glm::dvec3 &a = dirs[t[0]], &b = dirs[t[1]], &c = dirs[t[2]];
    if (det3(a, b, c) < 0) std::swap(t[1], t[2]);
    while (t[0] > t[1] || t[0] > t[2]) t = {t[1], t[2], t[0]};
  }
  std::sort(tris.begin(), tris.end());
  return tris;
}

// Cube-map cell of a direction: face 2·axis + (negative), then (a, b) in [−1, 1]².
void cube_coords(const glm::dvec3& d, int& face, double& a, double& b) {
  glm::dvec3 m = glm::abs(d);
  int axis = (m.x >= m.y && m.x >= m.z) ? 0 : (m.y >= m.z ? 1 : 2);
  double s = d[axis];
  face = 2 * axis + (s < 0 ? 1 : 0);
  a = d[(axis + 1) % 3] / std::abs(s);
  b = d[(axis + 2) % 3] / std::abs(s);
}

glm::dvec3 cube_dir(int face, double a, double b) {
  int axis = face / 2;
  glm::dvec3 d(0.0);
  d[axis] = (face & 1) ? -1.0 : 1.0;
  d[(axis + 1) % 3] = a;
  d[(axis + 2) % 3] = b;
  return glm::normalize(d);
}

}  // namespace

GridInterpolator::GridInterpolator(const LightGrid& grid)
    : kind_(grid.kind), n_theta_(grid.n_theta), n_phi_(grid.n_phi), dirs_(grid.dirs) {
  if (bilinear()) {
    if (size_t(n_theta_) * size_t(n_phi_) != dirs_.size() || n_theta_ < 1 || n_phi_ < 1)
      throw_input("", "light grid {}: {} directions, not {}x{}", grid.spec(), dirs_.size(),
                  n_theta_, n_phi_);
    return;
  }
  tris_ = hull(dirs_, grid.spec());
  // Neighbours across each edge (edge e is opposite vertex e: from t[e+1] to t[e+2]).
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> edge;
  for (uint32_t t = 0; t < tris_.size(); ++t)
    for (int e = 0; e < 3; ++e) edge[{tris_[t][(e + 1) % 3], tris_[t][(e + 2) % 3]}] = t;
  nbr_.resize(tris_.size());
  for (uint32_t t = 0; t < tris_.size(); ++t)
    for (int e = 0; e < 3; ++e) {
      auto it = edge.find({tris_[t][(e + 2) % 3], tris_[t][(e + 1) % 3]});
      if (it == edge.end())
        throw_input("", "light grid {}: hull is not a closed triangulation", grid.spec());
      nbr_[t][e] = it->second;
    }
  // Start table: about 4 cells per triangle, each holding the triangle of its centre.
  cells_ = std::clamp(int(std::ceil(std::sqrt(double(tris_.size()) / 6.0) * 2.0)), 4, 512);
  cell_tri_.resize(size_t(6) * cells_ * cells_);
  uint32_t t = 0;
  for (int f = 0; f < 6; ++f)
    for (int j = 0; j < cells_; ++j) {
      uint32_t row = t;
      for (int i = 0; i < cells_; ++i) {
        glm::dvec3 d = cube_dir(f, (i + 0.5) / cells_ * 2.0 - 1.0, (j + 0.5) / cells_ * 2.0 - 1.0);
        t = locate(d, t);
        cell_tri_[(size_t(f) * cells_ + j) * cells_ + i] = t;
        if (i == 0) row = t;
      }
      t = row;
    }
}

bool GridInterpolator::bilinear() const {
  return kind_ == GridKind::LatLong || kind_ == GridKind::HemiLatLong;
}

uint32_t GridInterpolator::cell_of(const glm::dvec3& d) const {
  int face;
  double a, b;
  cube_coords(d, face, a, b);
  int i = std::clamp(int((a + 1.0) * 0.5 * cells_), 0, cells_ - 1);
  int j = std::clamp(int((b + 1.0) * 0.5 * cells_), 0, cells_ - 1);
  return cell_tri_[(size_t(face) * cells_ + j) * cells_ + i];
}

// Visibility walk: step across the edge d is most outside of until d is inside all three.
// It terminates on a Delaunay triangulation; a bound and an exhaustive search guard against
// rounding cycles.
uint32_t GridInterpolator::locate(const glm::dvec3& d, uint32_t t) const {
  const size_t max_steps = 4 * size_t(cells_) + 64;
  for (size_t step = 0; step < max_steps; ++step) {
    const auto& v = tris_[t];
    const glm::dvec3 &a = dirs_[v[0]], &b = dirs_[v[1]], &c = dirs_[v[2]];
    double s[3] = {det3(d, b, c), det3(a, d, c), det3(a, b, d)};
    int e = 0;
    if (s[1] < s[e]) e = 1;
    if (s[2] < s[e]) e = 2;
    if (s[e] >= 0.0) return t;
    t = nbr_[t][e];
  }
  // Fallback: the triangle whose smallest normalised coordinate is largest.
  uint32_t best = 0;
  double best_min = -1e300;
  for (uint32_t u = 0; u < tris_.size(); ++u) {
    const auto& v = tris_[u];
    const glm::dvec3 &a = dirs_[v[0]], &b = dirs_[v[1]], &c = dirs_[v[2]];
    double s0 = det3(d, b, c), s1 = det3(a, d, c), s2 = det3(a, b, d), sum = s0 + s1 + s2;
    if (!(sum > 0)) continue;
    double m = std::min({s0, s1, s2}) / sum;
    if (m > best_min) {
      best_min = m;
      best = u;
    }
  }
  return best;
}

void GridInterpolator::ring_coords(const glm::dvec3& dir, double& u, double& v) const {
  double phi = std::atan2(dir.y, dir.x);
  if (phi < 0) phi += 2.0 * kPi;
  if (phi >= 2.0 * kPi) phi = 0.0;
  double t;
  if (kind_ == GridKind::HemiLatLong) {
    double z = dir.z / glm::length(dir);
    t = std::acos(std::clamp(2.0 * z - 1.0, -1.0, 1.0)) / kPi;
  } else {
    t = std::atan2(std::hypot(dir.x, dir.y), dir.z) / kPi;
  }
  u = phi / (2.0 * kPi) * n_phi_ - 0.5;
  v = t * n_theta_ - 0.5;
}

GridTaps GridInterpolator::ring_taps(const glm::dvec3& d) const {
  double u, v;
  ring_coords(d, u, v);
  v = std::clamp(v, 0.0, double(n_theta_ - 1));
  double fu0 = std::floor(u), fv0 = std::floor(v);
  double fu = u - fu0, fv = v - fv0;
  int i0 = int(fu0) % n_phi_;
  if (i0 < 0) i0 += n_phi_;
  int i1 = (i0 + 1) % n_phi_;
  int j0 = std::min(int(fv0), n_theta_ - 1), j1 = std::min(j0 + 1, n_theta_ - 1);
  uint32_t idx[4] = {uint32_t(j0 * n_phi_ + i0), uint32_t(j0 * n_phi_ + i1),
                     uint32_t(j1 * n_phi_ + i0), uint32_t(j1 * n_phi_ + i1)};
  double w[4] = {(1 - fu) * (1 - fv), fu * (1 - fv), (1 - fu) * fv, fu * fv};
  GridTaps g;
  for (int k = 0; k < 4; ++k) {
    if (float(w[k]) == 0.0f) continue;  // also what rounds to 0 in float: index 0
    int slot = k;
    for (int m = 0; m < k; ++m)
      if (g.weight[m] > 0 && g.index[m] == idx[k]) slot = m;
    g.index[slot] = idx[k];
    g.weight[slot] = float(double(g.weight[slot]) + w[k]);
  }
  return g;
}

GridTaps GridInterpolator::hull_taps(const glm::dvec3& d) const {
  uint32_t t = locate(d, cell_of(d));
  const auto& v = tris_[t];
  const glm::dvec3 &a = dirs_[v[0]], &b = dirs_[v[1]], &c = dirs_[v[2]];
  double s[3] = {std::max(0.0, det3(d, b, c)), std::max(0.0, det3(a, d, c)),
                 std::max(0.0, det3(a, b, d))};
  double sum = s[0] + s[1] + s[2];
  GridTaps g;
  if (!(sum > 0)) {  // unreachable for a unit d on a closed hull; keep the weights valid
    g.index[0] = v[0];
    g.weight[0] = 1.0f;
    return g;
  }
  for (int k = 0; k < 3; ++k) {
    double w = s[k] / sum;
    if (float(w) == 0.0f) continue;  // also what rounds to 0 in float: index 0
    g.index[k] = v[k];
    g.weight[k] = float(w);
  }
  return g;
}

GridTaps GridInterpolator::taps(const glm::dvec3& dir) const {
  double len = glm::length(dir);
  if (!(len > 0) || !std::isfinite(len)) {
    GridTaps g;
    g.weight[0] = 1.0f;
    return g;
  }
  glm::dvec3 d = dir / len;
  return bilinear() ? ring_taps(d) : hull_taps(d);
}

}  // namespace pano
