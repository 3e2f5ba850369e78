// The near-field model's occluders from the panorama's own surface (nearfield_cube.hpp): quads
// of neighbouring hit pixels joined into patches, and the hidden cache samples.
#include <glm/geometric.hpp>

#include "nearfield_cube.hpp"
#include "panorelight/core/parallel.hpp"

namespace pano::nearfield {

// The quad (x, y), (x+1, y), (x, y+1), (x+1, y+1) of every hit pixel (columns wrap; the last
// row uses the row above). A neighbour on another surface contributes its eye ray at this
// pixel's distance instead (a miss: nothing), so that every surface reaches its silhouette and
// the shadow map has no gaps there. Then the quads of every 2x2 block of pixels (x, y even) that
// are all joined on all sides are one occluder: a patch of the 3x3 points, its id the middle
// pixel (so that each of its points is in the ±2-pixel neighbourhood of pixel_lit). Its box is
// the four quads' boxes' union and its distance their least: one footprint record instead of
// four, where a record's cost, not its texels', bounds the cube (about 25 ns each).
void build_quads(const PointLightMaps& m, float continuity, PointLightRelighter::Occluders& o) {
  const int W = m.width, H = m.height;
  const glm::vec3 e(m.eye);
  const size_t P = m.count();
  // Every hit pixel's quad: corners cs[4·p, 4·p + nc[p]), their pixels (kNoQuad: an eye ray).
  std::vector<glm::vec3> cs(P * 4, glm::vec3(0));
  std::vector<uint32_t> cpx(P * 4, kNoQuad);
  std::vector<uint8_t> nc(P, 0);
  parallel_blocks(P, 4096, [&](size_t b, size_t en) {
    for (size_t p = b; p < en; ++p) {
      if (!m.hit[p]) continue;
      const int x = int(p % size_t(W)), y = int(p / size_t(W));
      glm::vec3* c = &cs[p * 4];
      uint32_t* cp = &cpx[p * 4];
      int n = 1;
      c[0] = m.pos[p];
      cp[0] = uint32_t(p);
      const int xr = (x + 1) % W;
      const int yd = y + 1 < H ? y + 1 : y - 1;
      const float de = glm::length(m.pos[p] - e);
      const float fp = de * 6.2831853f / float(W);  // the pixel's footprint at its distance
      if (yd >= 0) {
        const size_t q[3] = {size_t(y) * size_t(W) + size_t(xr), size_t(yd) * size_t(W) + size_t(x),
                             size_t(yd) * size_t(W) + size_t(xr)};
        for (int k = 0; k < 3; ++k) {
          if (!m.hit[q[k]]) continue;
          const glm::vec3 r = m.pos[q[k]] - e;
          const float dq = glm::length(r);
          const glm::vec3 pq = m.pos[q[k]] - m.pos[p];
          const float tol = continuity * glm::length(pq) + 1.5f * fp;
          const bool joined =
              std::fabs(glm::dot(m.ng[p], pq)) <= tol && std::fabs(glm::dot(m.ng[q[k]], pq)) <= tol;
          cp[n] = joined ? uint32_t(q[k]) : kNoQuad;
          c[n++] = joined ? m.pos[q[k]] : e + r * (de / std::max(dq, 1e-20f));
        }
      }
      nc[p] = uint8_t(n);
    }
  });
  // A quad joined on all sides: its 4 corners are pixels' points (the last row's quads, which
  // use the row above, never are).
  auto full = [&](size_t p) {
    if (nc[p] != 4 || int(p / size_t(W)) + 1 >= H) return false;
    for (int k = 1; k < 4; ++k)
      if (cpx[p * 4 + size_t(k)] == kNoQuad) return false;
    return true;
  };
  // The occluders, each with its id: first found in the order of the 2x2 blocks, then stored in
  // the order of their ids (the record order whose first nearest wins a texel, which the GL
  // pass reproduces as the least id).
  struct Found {
    uint32_t id, first, count;
  };
  std::vector<Found> found;
  std::vector<glm::vec3> corner;
  std::vector<uint32_t> corner_px;
  auto add = [&](const uint32_t* px, const glm::vec3* c, int n, uint32_t id) {
    found.push_back({id, uint32_t(corner.size()), uint32_t(n)});
    for (int k = 0; k < n; ++k) corner.push_back(c[k]), corner_px.push_back(px[k]);
  };
  // The n x n block of quads at (bx, by) as one patch of (n + 1)² points, when they are all
  // joined on all sides; returns whether it was.
  auto patch = [&](int bx, int by, int n) {
    if (bx + n > W || by + n > H) return false;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        if (!full(size_t(by + j) * size_t(W) + size_t(bx + i))) return false;
    uint32_t px[kMaxPatch * kMaxPatch];
    glm::vec3 c[kMaxPatch * kMaxPatch];
    int k = 0;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i, ++k) {
        const size_t q = size_t(by + j) * size_t(W) + size_t((bx + i) % W);
        px[k] = uint32_t(q);
        c[k] = m.pos[q];
      }
    add(px, c, k, uint32_t(size_t(by + n / 2) * size_t(W) + size_t(bx + n / 2)));
    return true;
  };
  for (int by = 0; by < H; by += 2)
    for (int bx = 0; bx < W; bx += 2) {
      if (patch(bx, by, 2)) continue;
      for (int y = by; y < std::min(by + 2, H); ++y)
        for (int x = bx; x < std::min(bx + 2, W); ++x) {
          const size_t p = size_t(y) * size_t(W) + size_t(x);
          if (m.hit[p]) add(&cpx[p * 4], &cs[p * 4], nc[p], uint32_t(p));
        }
    }
  std::sort(found.begin(), found.end(), [](const Found& a, const Found& b) { return a.id < b.id; });
  o.first.assign(1, 0);
  for (const Found& f : found) {
    o.corner.insert(o.corner.end(), corner.begin() + f.first, corner.begin() + f.first + f.count);
    o.corner_px.insert(o.corner_px.end(), corner_px.begin() + f.first,
                       corner_px.begin() + f.first + f.count);
    o.first.push_back(uint32_t(o.corner.size()));
    o.pixel.push_back(f.id);
  }
  // Eye-ray corners: points of their own, projected with the pixels' (every corner a point).
  for (size_t i = 0; i < o.corner_px.size(); ++i)
    if (o.corner_px[i] == kNoQuad) {
      o.corner_px[i] = uint32_t(P + o.extra.size());
      o.extra.push_back(o.corner[i]);
    }
  if (!m.indirect || m.ls_hidden.empty()) return;
  // Hidden samples of the cells the panorama's surfaces see (the final gather's columns): an
  // occluder between a light and a surface the eye sees shows that surface its other side.
  // The outer side of an enclosing shell — seen by nothing inside — never stands between an
  // inside light and an inside surface. (Adding the cells those cells see, the transport's
  // columns: 69 254 hidden samples on the attic instead of 47 897, 0.37 ms more a frame, mean
  // sRGB PSNR over its 7 point lights 31.477 dB instead of 31.455.)
  const IndirectOperator& g = *m.indirect;
  std::vector<uint8_t> seen(g.org.size(), 0);
  for (uint32_t c : g.gather.idx) seen[c] = 1;
  for (size_t c = 0; c < g.org.size(); ++c) {
    if (!seen[c]) continue;
    for (uint32_t j = g.cell_first[c]; j < g.cell_first[c + 1]; ++j)
      if (m.ls_hidden[j]) {
        o.hidden.push_back(g.ls_org[j]);
        o.hidden_id.push_back(j);
      }
  }
}

}  // namespace pano::nearfield
