// The wrong side of a shadow (wrong_side.hpp states the rule).
#include "panorelight/report/wrong_side.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "panorelight/core/error.hpp"

namespace pano {

namespace {

double luma(double r, double g, double b) {
  return 0.2126 * r + 0.7152 * g + 0.0722 * b;
}

constexpr double kUpMin = 0.99, kHeightTol = 0.02;

// The value at fraction f of the sorted copy of v (nearest rank).
double percentile(std::vector<double> v, double f) {
  const size_t k = std::min(v.size() - 1, size_t(std::floor(f * double(v.size() - 1) + 0.5)));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return v[k];
}

}  // namespace

GroundPixels ground_pixels(const Image& points, const Image& normals, const Image& albedo,
                           const std::string& where) {
  const int W = points.width, H = points.height;
  // Channels by name: an EXR stores them sorted (A, P.X, P.Y, P.Z; B, G, R).
  const int px = points.channel_index("P.X"), py = points.channel_index("P.Y"),
            pz = points.channel_index("P.Z"), pa = points.channel_index("A");
  const int nx = normals.channel_index("N.X"), ny = normals.channel_index("N.Y"),
            nz = normals.channel_index("N.Z");
  const int ar = albedo.channel_index("R"), ag = albedo.channel_index("G"),
            ab = albedo.channel_index("B");
  if (normals.width != W || normals.height != H || albedo.width != W || albedo.height != H ||
      std::min({px, py, pz, pa, nx, ny, nz, ar, ag, ab}) < 0)
    throw_input(where,
                "points (P.X P.Y P.Z A), normals (N.X N.Y N.Z) and albedo (R G B) maps differ "
                "in size or lack channels");
  (void)px, (void)pz;
  GroundPixels g;
  g.width = W;
  g.height_px = H;
  std::vector<uint32_t> up;
  std::vector<double> heights;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const float* p = points.px(x, y);
      const float* n = normals.px(x, y);
      if (!(p[pa] > 0.5f) || !(n[ny] >= kUpMin)) continue;
      up.push_back(uint32_t(y) * uint32_t(W) + uint32_t(x));
      heights.push_back(p[py]);
    }
  if (up.empty()) return g;
  g.height = percentile(heights, 0.5);
  for (size_t k = 0; k < up.size(); ++k) {
    if (std::fabs(heights[k] - g.height) > kHeightTol) continue;
    const uint32_t i = up[k];
    const float* n = &normals.data[size_t(i) * normals.nch()];
    const float* a = &albedo.data[size_t(i) * albedo.nch()];
    g.index.push_back(i);
    g.normal.emplace_back(n[nx], n[ny], n[nz]);
    g.albedo.emplace_back(a[ar], a[ag], a[ab]);
  }
  return g;
}

WrongSide wrong_side(const Image& truth, const Image& relit, const GroundPixels& g,
                     const Light& l) {
  WrongSide w;
  w.fraction = std::numeric_limits<double>::quiet_NaN();
  if (truth.width != g.width || truth.height != g.height_px || relit.width != g.width ||
      relit.height != g.height_px || truth.nch() < 3 || relit.nch() < 3)
    throw_input("", "wrong_side: truth {}x{}, relit {}x{}, ground {}x{}", truth.width, truth.height,
                relit.width, relit.height, g.width, g.height_px);
  const int tr = truth.channel_index("R"), tg = truth.channel_index("G"),
            tb = truth.channel_index("B");
  const int rr = relit.channel_index("R"), rg = relit.channel_index("G"),
            rb = relit.channel_index("B");
  if (std::min({tr, tg, tb, rr, rg, rb}) < 0)
    throw_input("", "wrong_side: the truth and the relit frame need channels R G B");
  std::vector<double> qt, qr;
  const glm::dvec3 L = l.direction;
  for (size_t k = 0; k < g.index.size(); ++k) {
    const glm::dvec3 a = glm::dvec3(g.albedo[k]) * l.color;
    const double d =
        luma(a.x, a.y, a.z) * l.intensity * std::max(0.0, glm::dot(glm::dvec3(g.normal[k]), L));
    if (!(d > 0)) continue;
    const float* t = &truth.data[size_t(g.index[k]) * truth.nch()];
    const float* r = &relit.data[size_t(g.index[k]) * relit.nch()];
    qt.push_back(luma(t[tr], t[tg], t[tb]) / d);
    qr.push_back(luma(r[rr], r[rg], r[rb]) / d);
  }
  w.pixels = qt.size();
  if (qt.empty()) return w;
  // 1-D 2-means over the truth's levels.
  double lo = percentile(qt, 0.01), hi = percentile(qt, 0.99);
  for (int it = 0; it < 100 && hi > lo; ++it) {
    const double mid = 0.5 * (lo + hi);
    double s0 = 0, s1 = 0;
    size_t n0 = 0, n1 = 0;
    for (double q : qt) {
      if (q > mid) {
        s1 += q;
        ++n1;
      } else {
        s0 += q;
        ++n0;
      }
    }
    const double nlo = n0 ? s0 / double(n0) : lo, nhi = n1 ? s1 / double(n1) : hi;
    if (nlo == lo && nhi == hi) break;
    lo = nlo, hi = nhi;
  }
  w.shadowed_level = lo;
  w.lit_level = hi;
  if (hi - lo >= 0.5) {
    w.two_levels = true;
    w.threshold = 0.5 * (lo + hi);
  } else {
    const double m = percentile(qt, 0.5);
    w.threshold = m >= 0.5 ? m - 0.5 : m + 0.5;
    w.shadowed_level = w.lit_level = m;
  }
  for (size_t k = 0; k < qt.size(); ++k) {
    const bool a = qt[k] > w.threshold, b = qr[k] > w.threshold;
    w.truth_lit += a;
    w.relit_lit += b;
    w.wrong += a != b;
  }
  w.fraction = double(w.wrong) / double(w.pixels);
  return w;
}

}  // namespace pano
