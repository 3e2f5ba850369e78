// Global illumination of the bake: surface cache, transport, final gather, interpolation
// (gi.hpp states the method and its conventions).
#include "panorelight/bake/gi.hpp"
#include "../math/hemisphere_sampling.hpp"
#include "panorelight/bake/indirect_operator.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include "panorelight/bake/bake.hpp"
#include "panorelight/bake/shading.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/shade/light_at.hpp"

namespace pano {

nlohmann::ordered_json GiOptions::to_json() const {
  return {{"bounces", bounces},
          {"method",
           "surface cache (voxel cell x normal side) + cache transport + final gather at "
           "sample pixels, edge-aware interpolation (gi.hpp)"},
          {"cache_points", cache_points},
          {"cache_rays", cache_rays},
          {"gather_rays", gather_rays},
          {"stride", stride},
          {"filter", filter},
          {"denoise_levels", denoise_levels},
          {"cell_samples", cell_samples},
          {"seed", seed}};
}

namespace {

constexpr float kPi = 3.14159265358979323846f;
constexpr uint32_t kNone = UINT32_MAX;

using sampling::Frame;
using sampling::mix64;
constexpr auto unit = sampling::unit01;

// Stratified ray k of `count` from a point: R2 sequence rotated by the point's hash.
glm::dvec2 r2(uint64_t point_hash, int k) {
  const double a1 = 0.7548776662466927, a2 = 0.5698402909980532;
  double r1 = unit(mix64(point_hash)), rr2 = unit(mix64(point_hash ^ 0x5bd1e995ull));
  double u = std::fmod(r1 + a1 * (k + 1), 1.0), v = std::fmod(rr2 + a2 * (k + 1), 1.0);
  return {u, v};
}

// Cell key → cache point: open addressing, linear probing, built once, read-only after.
class CellIndex {
 public:
  void build(const std::vector<uint64_t>& keys) {
    size_t cap = 16;
    while (cap < 2 * keys.size()) cap *= 2;
    mask_ = cap - 1;
    keys_.assign(cap, kEmpty);
    vals_.assign(cap, 0);
    for (size_t i = 0; i < keys.size(); ++i) {
      size_t h = slot(keys[i]);
      while (keys_[h] != kEmpty) h = (h + 1) & mask_;
      keys_[h] = keys[i];
      vals_[h] = uint32_t(i);
    }
  }
  uint32_t find(uint64_t k) const {
    for (size_t h = slot(k);; h = (h + 1) & mask_) {
      if (keys_[h] == k) return vals_[h];
      if (keys_[h] == kEmpty) return UINT32_MAX;
    }
  }

 private:
  static constexpr uint64_t kEmpty = ~uint64_t(0);  // keys use 63 bits
  size_t slot(uint64_t k) const { return size_t(mix64(k)) & mask_; }
  size_t mask_ = 0;
  std::vector<uint64_t> keys_;
  std::vector<uint32_t> vals_;
};

int side_bin(const glm::vec3& ng) {  // dominant signed axis: 0..5
  glm::vec3 a = glm::abs(ng);
  int axis = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
  return 2 * axis + (ng[axis] < 0.0f ? 1 : 0);
}

// The diffuse albedo a surface passes light on with (gi.hpp).
glm::vec3 reflect_albedo(const SurfacePoint& sp) {
  return sp.base_color * (1.0f - sp.metallic);
}

}  // namespace

struct IndirectLight::Impl : IndirectOperator {
  GiOptions opt;
  const RayTracer* tracer = nullptr;
  glm::dvec3 lo{0};
  CellIndex index;  // cell key → cache point
  // The sample grid (sw x sh samples, every opt.stride pixels).
  int sw = 0, sh = 0;
  std::vector<float> harmonic;  // sample s → harmonic mean distance of its gather hits
  uint64_t build_rays = 0, lookups = 0, missing = 0;
  double seconds = 0;

  uint64_t key(const glm::dvec3& p, int bin) const {
    auto c = [&](double v, double o) {
      return uint64_t(std::clamp(std::floor((v - o) / cell), 0.0, double((1 << 20) - 1)));
    };
    return c(p.x, lo.x) | c(p.y, lo.y) << 20 | c(p.z, lo.z) << 40 | uint64_t(bin) << 60;
  }

  // The cache point that holds the light leaving hit `h` of a ray along `dir`.
  uint32_t lookup(const glm::vec3& o, const glm::vec3& dir, const Hit& h, uint64_t* miss) const {
    glm::vec3 g = glm::normalize(h.ng);
    if (glm::dot(g, dir) > 0.0f) g = -g;  // the side the ray arrives on
    const glm::dvec3 p = glm::dvec3(o) + double(h.t) * glm::dvec3(dir);
    const int bin = side_bin(g);
    if (uint32_t c = index.find(key(p, bin)); c != kNone) return c;
    // Nearest occupied neighbour cell of the same side, in a fixed order.
    uint32_t best = kNone;
    double bd = 1e300;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          glm::dvec3 q = p + cell * glm::dvec3(dx, dy, dz);
          uint32_t c = index.find(key(q, bin));
          if (c == kNone) continue;
          double d = glm::length(glm::dvec3(org[c]) - p);
          if (d < bd) bd = d, best = c;
        }
    if (best == kNone) ++*miss;
    return best;
  }

  void build_cache(const Scene& scene);
  // Gathers `rays` cosine rays from each origin; CSR rows of (cache point, share).
  void build_rows(size_t count, int rays,
                  const std::function<bool(size_t, glm::vec3&, glm::vec3&, glm::vec3&)>& point,
                  const std::function<float(size_t)>& scale, std::vector<uint32_t>& start,
                  std::vector<uint32_t>& idx, std::vector<float>& w, uint64_t salt,
                  std::vector<float>* harmonic_out = nullptr);
  void build_interpolation(const PrimaryData& d);
  void build_levels(const PrimaryData& d);
  // Ward's validity radius: a sample's gathered light holds about a·H around it, H the
  // harmonic mean distance of its gather hits (short near corners and contacts, where
  // indirect light changes fast): exp(−(|P_p − P_q| / (a·H))²), a = 0.5.
  static float reach(const PrimaryData& d, uint32_t p, uint32_t q, float h) {
    const glm::vec3 pp(d.px[p], d.py[p], d.pz[p]), pq(d.px[q], d.py[q], d.pz[q]);
    const float r = glm::length(pq - pp) / std::max(1e-6f, 0.5f * h);
    return std::exp(-r * r);
  }
  // Edge-stopping weight between pixels p and q: (n_p·n_q)⁸ · exp(−(plane distance / σ)²),
  // σ = the sample spacing at p's depth.
  static float similarity(const PrimaryData& d, uint32_t p, uint32_t q, int stride) {
    const glm::vec3 np(d.nx[p], d.ny[p], d.nz[p]), nq(d.nx[q], d.ny[q], d.nz[q]);
    const glm::vec3 pp(d.px[p], d.py[p], d.pz[p]), pq(d.px[q], d.py[q], d.pz[q]);
    const float sigma =
        std::max(1e-6f, d.depth[p] * float(stride) * 2.0f * kPi / float(d.pano.width));
    float c = std::max(0.0f, glm::dot(np, nq));
    c *= c;
    c *= c;
    c *= c;
    const float dist = std::fabs(glm::dot(np, pq - pp)) / sigma;
    return c * std::exp(-dist * dist);
  }
};

void IndirectLight::Impl::build_levels(const PrimaryData& d) {
  static const float h[5] = {1.0f / 16, 1.0f / 4, 3.0f / 8, 1.0f / 4, 1.0f / 16};
  const size_t S = sample_pixel.size();
  levels.resize(size_t(std::max(0, opt.denoise_levels)));
  for (size_t lv = 0; lv < levels.size(); ++lv) {
    const int step = 1 << lv;
    CsrOperator& L = levels[lv];
    std::vector<std::vector<std::pair<uint32_t, float>>> rows(S);
    parallel_blocks(S, 1024, [&](size_t b, size_t e) {
      for (size_t si = b; si < e; ++si) {
        const uint32_t p = sample_pixel[si];
        if (p == kNone) continue;
        const int ix = int(si % size_t(sw)), iy = int(si / size_t(sw));
        float total = 0;
        for (int dy = -2; dy <= 2; ++dy) {
          const int jy = iy + dy * step;
          if (jy < 0 || jy >= sh) continue;
          for (int dx = -2; dx <= 2; ++dx) {
            const int jx = (((ix + dx * step) % sw) + sw) % sw;  // columns wrap around
            const uint32_t t = uint32_t(size_t(jy) * size_t(sw) + size_t(jx));
            const uint32_t q = sample_pixel[t];
            if (q == kNone) continue;
            const float wgt =
                h[dx + 2] * h[dy + 2] *
                (t == si ? 1.0f : similarity(d, p, q, opt.stride) * reach(d, p, q, harmonic[si]));
            if (!(wgt > 1e-7f)) continue;
            rows[si].push_back({t, wgt});
            total += wgt;
          }
        }
        for (auto& [t, wgt] : rows[si]) wgt /= total;
      }
    });
    L.start.assign(S + 1, 0);
    for (size_t i = 0; i < S; ++i) L.start[i + 1] = L.start[i] + uint32_t(rows[i].size());
    L.idx.resize(L.start[S]);
    L.w.resize(L.start[S]);
    for (size_t i = 0; i < S; ++i)
      for (size_t k = 0; k < rows[i].size(); ++k) {
        L.idx[L.start[i] + k] = rows[i][k].first;
        L.w[L.start[i] + k] = rows[i][k].second;
      }
  }
}

void IndirectLight::Impl::build_cache(const Scene& s) {
  // Total area → sample spacing (≈ 4 samples per cell face) and cell size.
  const size_t nt = s.triangles.size();
  std::vector<double> area(nt);
  double total = 0;
  for (size_t t = 0; t < nt; ++t) {
    const glm::uvec3& i = s.triangles[t];
    glm::dvec3 a(s.positions[i.x]), b(s.positions[i.y]), c(s.positions[i.z]);
    area[t] = 0.5 * glm::length(glm::cross(b - a, c - a));
    if (!std::isfinite(area[t])) area[t] = 0;
    const Material& m = s.materials[s.triangle_material[t]];
    total += area[t] * (m.double_sided ? 2 : 1);
  }
  const double per_sample =
      std::max(total / (4.0 * double(std::max<size_t>(opt.cache_points, 1))), 1e-30);
  cell = std::sqrt(4.0 * per_sample);
  lo = s.bounds_min - glm::dvec3(cell);
  const double eps = 5e-6 * tracer->diagonal();

  struct Sample {
    uint64_t key;
    uint32_t order;
    glm::vec3 org, n, ng, rho;
  };
  // Per triangle: floor(λ) samples plus one with probability frac(λ) (hashed), each side.
  std::vector<size_t> first(nt + 1, 0);
  std::vector<uint32_t> counts(nt * 2, 0);
  for (size_t t = 0; t < nt; ++t) {
    const bool two = s.materials[s.triangle_material[t]].double_sided;
    double lambda = area[t] / per_sample;
    for (int side = 0; side < (two ? 2 : 1); ++side) {
      double fl = std::floor(lambda);
      uint32_t c = uint32_t(std::min(fl, 1e6));
      if (unit(mix64(opt.seed * 0x100000001b3ull ^ (t * 2 + size_t(side)))) < lambda - fl) ++c;
      counts[t * 2 + size_t(side)] = c;
    }
    first[t + 1] = first[t] + counts[t * 2] + counts[t * 2 + 1];
  }
  std::vector<Sample> samples(first[nt]);
  std::vector<uint8_t> keep(samples.size(), 0);
  parallel_blocks(nt, 4096, [&](size_t t0, size_t t1) {
    for (size_t t = t0; t < t1; ++t) {
      const glm::uvec3& i = s.triangles[t];
      const glm::vec3 a = s.positions[i.x], b = s.positions[i.y], c = s.positions[i.z];
      const glm::vec3 ngf = glm::cross(b - a, c - a);
      if (!(glm::length(ngf) > 0.0f)) continue;
      const Material& m = s.materials[s.triangle_material[t]];
      size_t at = first[t];
      for (int side = 0; side < 2; ++side) {
        for (uint32_t k = 0; k < counts[t * 2 + size_t(side)]; ++k, ++at) {
          glm::dvec2 uv =
              r2(mix64(opt.seed ^ (t * 2 + size_t(side)) * 0x9E3779B97F4A7C15ull), int(k));
          if (uv.x + uv.y > 1.0) uv = {1.0 - uv.x, 1.0 - uv.y};
          Hit h;
          h.t = 1;
          h.triangle = uint32_t(t);
          h.u = float(uv.x);
          h.v = float(uv.y);
          h.ng = ngf;
          glm::vec3 view = side == 0 ? ngf : -ngf;
          SurfacePoint sp = eval_surface(s, h, glm::normalize(view));
          if (m.alpha_mode == AlphaMode::Mask && sp.alpha < m.alpha_cutoff) continue;
          glm::dvec3 p =
              (1.0 - uv.x - uv.y) * glm::dvec3(a) + uv.x * glm::dvec3(b) + uv.y * glm::dvec3(c);
          Sample& smp = samples[at];
          smp.key = key(p, side_bin(sp.ng));
          smp.order = uint32_t(at);
          smp.org = glm::vec3(p + eps * glm::dvec3(sp.ng));
          smp.n = sp.n;
          smp.ng = sp.ng;
          smp.rho = reflect_albedo(sp);
          keep[at] = 1;
        }
      }
    }
  });
  std::vector<Sample> kept;
  kept.reserve(samples.size());
  for (size_t i = 0; i < samples.size(); ++i)
    if (keep[i]) kept.push_back(samples[i]);
  std::sort(kept.begin(), kept.end(), [](const Sample& x, const Sample& y) {
    return x.key != y.key ? x.key < y.key : x.order < y.order;
  });
  std::vector<uint64_t> keys;
  for (size_t i = 0; i < kept.size();) {
    size_t j = i;
    glm::dvec3 sum(0);
    while (j < kept.size() && kept[j].key == kept[i].key) sum += glm::dvec3(kept[j++].rho);
    keys.push_back(kept[i].key);
    org.push_back(kept[i].org);
    n.push_back(kept[i].n);
    ng.push_back(kept[i].ng);
    cell_first.push_back(uint32_t(ls_org.size()));
    for (size_t k = i; k < j && k < i + size_t(std::max(1, opt.cell_samples)); ++k) {
      ls_org.push_back(kept[k].org);
      ls_n.push_back(kept[k].n);
      ls_ng.push_back(kept[k].ng);
    }
    rho.push_back(glm::vec3(sum / double(j - i)));
    i = j;
  }
  cell_first.push_back(uint32_t(ls_org.size()));
  index.build(keys);
}

void IndirectLight::Impl::build_rows(
    size_t count, int rays,
    const std::function<bool(size_t, glm::vec3&, glm::vec3&, glm::vec3&)>& point,
    const std::function<float(size_t)>& scale, std::vector<uint32_t>& start,
    std::vector<uint32_t>& idx, std::vector<float>& w, uint64_t salt,
    std::vector<float>* harmonic_out) {
  std::vector<std::vector<uint32_t>> rows(count);
  if (harmonic_out) harmonic_out->assign(count, std::numeric_limits<float>::infinity());
  std::vector<uint64_t> misses((count + 255) / 256, 0);
  parallel_blocks(count, 256, [&](size_t b, size_t e) {
    uint64_t miss = 0;
    for (size_t i = b; i < e; ++i) {
      glm::vec3 o, nn, g;
      if (!point(i, o, nn, g)) continue;
      std::vector<uint32_t>& row = rows[i];
      const uint64_t ph = mix64(opt.seed ^ salt ^ (uint64_t(i) * 0xD6E8FEB86659FD93ull));
      const Frame frame(nn);
      double inv_sum = 0;  // Σ 1/t over the rays that hit (harmonic mean distance)
      int hits = 0;
      for (int k = 0; k < rays; ++k) {
        const glm::dvec2 uv = r2(ph, k);
        glm::vec3 dir = frame.cosine_dir(uv.x, uv.y);
        if (!(glm::dot(dir, g) > 0.0f)) continue;  // below the geometric surface: no light
        Hit h = tracer->intersect(o, dir);
        if (!h.valid() || !std::isfinite(h.t)) continue;  // escapes: no environment here
        inv_sum += 1.0 / std::max(double(h.t), 1e-9);
        ++hits;
        uint32_t c = lookup(o, dir, h, &miss);
        if (c != kNone) row.push_back(c);
      }
      if (harmonic_out && hits > 0) (*harmonic_out)[i] = float(double(hits) / inv_sum);
      std::sort(row.begin(), row.end());
    }
    misses[b / 256] = miss;
  });
  for (uint64_t m : misses) missing += m;
  lookups += uint64_t(count) * uint64_t(rays);
  build_rays += uint64_t(count) * uint64_t(rays);
  start.assign(count + 1, 0);
  for (size_t i = 0; i < count; ++i) {
    const auto& row = rows[i];
    size_t distinct = 0;
    for (size_t k = 0; k < row.size(); ++k) distinct += k == 0 || row[k] != row[k - 1];
    start[i + 1] = start[i] + uint32_t(distinct);
  }
  idx.resize(start[count]);
  w.resize(start[count]);
  parallel_blocks(count, 1024, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const auto& row = rows[i];
      uint32_t at = start[i];
      const float s = scale(i) / float(rays);
      for (size_t k = 0; k < row.size();) {
        size_t j = k;
        while (j < row.size() && row[j] == row[k]) ++j;
        idx[at] = row[k];
        w[at] = s * float(j - k);
        ++at;
        k = j;
      }
    }
  });
}

void IndirectLight::Impl::build_interpolation(const PrimaryData& d) {
  const int W = d.pano.width, st = opt.stride;
  const int R = int(std::ceil(opt.filter)) + 1;
  (void)W;
  interp.start.assign(d.count + 1, 0);
  std::vector<std::vector<std::pair<uint32_t, float>>> rows(d.count);
  parallel_blocks(d.count, 1024, [&](size_t b, size_t e) {
    for (size_t p = b; p < e; ++p) {
      if (!d.hit[p]) continue;
      const int x = int(p % size_t(W)), y = int(p / size_t(W));
      // Continuous sample coordinates: sample (i, j) sits at pixel centre (i·st + st/2).
      const double fx = (x - st / 2) / double(st), fy = (y - st / 2) / double(st);
      const int ix = int(std::floor(fx)), iy = int(std::floor(fy));
      auto similarity = [&](uint32_t q) { return Impl::similarity(d, uint32_t(p), q, st); };
      auto& row = rows[p];
      float total = 0;
      for (int jy = iy - R + 1; jy <= iy + R; ++jy) {
        if (jy < 0 || jy >= sh) continue;
        for (int jx = ix - R + 1; jx <= ix + R; ++jx) {
          const int wx = ((jx % sw) + sw) % sw;
          const uint32_t sp = sample_pixel[size_t(jy) * size_t(sw) + size_t(wx)];
          if (sp == kNone) continue;
          const double tx = 1.0 - std::fabs(fx - jx) / opt.filter,
                       ty = 1.0 - std::fabs(fy - jy) / opt.filter;
          if (tx <= 0 || ty <= 0) continue;
          const size_t si = size_t(jy) * size_t(sw) + size_t(wx);
          const float wgt =
              float(tx * ty) * similarity(sp) * Impl::reach(d, uint32_t(p), sp, harmonic[si]);
          if (!(wgt > 1e-6f)) continue;
          row.push_back({uint32_t(size_t(jy) * size_t(sw) + size_t(wx)), wgt});
          total += wgt;
        }
      }
      if (row.empty()) {  // no similar sample nearby: the most similar within ±2 spacings
        float best = 0;
        uint32_t bi = kNone;
        for (int jy = iy - 2; jy <= iy + 3; ++jy) {
          if (jy < 0 || jy >= sh) continue;
          for (int jx = ix - 2; jx <= ix + 3; ++jx) {
            const int wx = ((jx % sw) + sw) % sw;
            const uint32_t si = uint32_t(size_t(jy) * size_t(sw) + size_t(wx));
            const uint32_t sp = sample_pixel[si];
            if (sp == kNone) continue;
            float sim = similarity(sp) + 1e-12f;
            if (sim > best) best = sim, bi = si;
          }
        }
        if (bi != kNone) row.push_back({bi, 1.0f}), total = 1.0f;
      }
      for (auto& [s, wgt] : row) wgt /= total;
    }
  });
  for (size_t p = 0; p < d.count; ++p)
    interp.start[p + 1] = interp.start[p] + uint32_t(rows[p].size());
  interp.idx.resize(interp.start[d.count]);
  interp.w.resize(interp.start[d.count]);
  for (size_t p = 0; p < d.count; ++p)
    for (size_t k = 0; k < rows[p].size(); ++k) {
      interp.idx[interp.start[p] + k] = rows[p][k].first;
      interp.w[interp.start[p] + k] = rows[p][k].second;
    }
}

IndirectLight::IndirectLight(const Scene& scene, const RayTracer& tracer, const PrimaryData& d,
                             const GiOptions& opt)
    : impl_(std::make_unique<Impl>()) {
  auto t0 = std::chrono::steady_clock::now();
  Impl& m = *impl_;
  m.opt = opt;
  // Auto stride: a sample grid about 256 samples wide (every 4th pixel at 1024x256).
  m.opt.stride = opt.stride > 0 ? opt.stride : std::max(1, (d.pano.width + 128) / 256);
  m.opt.filter = std::max(0.5, opt.filter);
  m.bounces = opt.bounces;
  m.width = d.pano.width;
  m.height = d.pano.height;
  m.tracer = &tracer;
  m.build_cache(scene);
  const size_t C = m.org.size();
  if (opt.bounces >= 2)
    m.build_rows(
        C, std::max(1, opt.cache_rays),
        [&](size_t i, glm::vec3& o, glm::vec3& nn, glm::vec3& g) {
          o = m.org[i], nn = m.n[i], g = m.ng[i];
          return true;
        },
        [&](size_t) { return 1.0f; }, m.transport.start, m.transport.idx, m.transport.w,
        0x7472616e73ull);

  // Sample pixels.
  const int W = d.pano.width, H = d.pano.height, st = m.opt.stride;
  m.sw = (W + st - 1) / st;
  m.sh = (H + st - 1) / st;
  m.sample_pixel.assign(size_t(m.sw) * size_t(m.sh), kNone);
  for (int j = 0; j < m.sh; ++j)
    for (int i = 0; i < m.sw; ++i) {
      int x = std::min(W - 1, i * st + st / 2), y = std::min(H - 1, j * st + st / 2);
      size_t p = size_t(y) * size_t(W) + size_t(x);
      if (d.hit[p]) m.sample_pixel[size_t(j) * size_t(m.sw) + size_t(i)] = uint32_t(p);
    }
  m.build_rows(
      m.sample_pixel.size(), std::max(1, opt.gather_rays),
      [&](size_t s, glm::vec3& o, glm::vec3& nn, glm::vec3& g) {
        uint32_t p = m.sample_pixel[s];
        if (p == kNone) return false;
        o = {d.ox[p], d.oy[p], d.oz[p]};
        nn = {d.nx[p], d.ny[p], d.nz[p]};
        g = {d.gx[p], d.gy[p], d.gz[p]};
        return true;
      },
      [&](size_t) { return 1.0f; }, m.gather.start, m.gather.idx, m.gather.w, 0x676174686572ull,
      &m.harmonic);
  m.build_levels(d);
  m.build_interpolation(d);
  m.pixel_rho.resize(d.count);
  for (size_t p = 0; p < d.count; ++p) {
    const BrdfParams& b = d.brdf[p];
    const float f0 = std::max({b.f0.x, b.f0.y, b.f0.z});
    m.pixel_rho[p] = b.base_color * (1.0f - b.metallic) * (1.0f - b.specular * f0);
  }
  m.plan();
  m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

IndirectLight::~IndirectLight() = default;

size_t IndirectLight::cache_size() const {
  return impl_->org.size();
}
size_t IndirectLight::sample_count() const {
  return impl_->sample_pixel.size();
}

RgbVector IndirectLight::gather(const Light& light, uint64_t* rays) const {
  const Impl& m = *impl_;
  const size_t S = m.ls_org.size();
  // The light's value (white surface) at every cell sample whose value reaches a pixel
  // (IndirectOperator::plan; the others stay 0), shadow rays in packets of 16.
  std::vector<float> val(S, 0.0f);
  const size_t n = m.planned ? m.b0_samples.size() : S;
  auto sample = [&](size_t j) { return m.planned ? size_t(m.b0_samples[j]) : j; };
  std::vector<uint64_t> traced((n + 1023) / 1024, 0);
  const bool point = light.type == LightType::Point;
  parallel_blocks(n, 1024, [&](size_t b, size_t e) {
    RayPacket16 pk;
    float scale[16];
    uint64_t r = 0;
    for (size_t i0 = b; i0 < e; i0 += 16) {
      const int cnt = int(std::min<size_t>(16, e - i0));
      int active = 0;
      for (int k = 0; k < 16; ++k) {
        pk.valid[k] = 0;
        pk.tnear[k] = 0;
        pk.tfar[k] = 0;
        pk.time[k] = 0;
        pk.mask[k] = 0xFFFFFFFFu;
        pk.id[k] = unsigned(k);
        pk.flags[k] = 0;
        pk.org_x[k] = pk.org_y[k] = pk.org_z[k] = 0;
        pk.dir_x[k] = 0, pk.dir_y[k] = 1, pk.dir_z[k] = 0;
        scale[k] = 0;
        if (k >= cnt) continue;
        const size_t i = sample(i0 + size_t(k));
        ExactLight a;
        if (!light_at_exact(light, glm::dvec3(m.ls_org[i]), a)) continue;
        const glm::vec3 dir = a.l;
        const float tfar = point ? float(a.dist * (1.0 - 1e-4))
                                 : std::numeric_limits<float>::infinity(),
                    sc = a.scale;
        const float nl = glm::dot(m.ls_n[i], dir), gl = glm::dot(m.ls_ng[i], dir);
        if (!(nl > 0.0f) || !(gl > 0.0f) || !(sc > 0.0f)) continue;
        pk.valid[k] = -1;
        pk.org_x[k] = m.ls_org[i].x, pk.org_y[k] = m.ls_org[i].y, pk.org_z[k] = m.ls_org[i].z;
        pk.dir_x[k] = dir.x, pk.dir_y[k] = dir.y, pk.dir_z[k] = dir.z;
        pk.tfar[k] = tfar;
        scale[k] = sc * nl;
        ++active;
      }
      if (active == 0) continue;
      m.tracer->occluded16(pk);
      r += uint64_t(active);
      for (int k = 0; k < cnt; ++k)
        if (pk.valid[k] && pk.tfar[k] != -std::numeric_limits<float>::infinity())
          val[sample(i0 + size_t(k))] = scale[k];
    }
    traced[b / 1024] = r;
  });
  if (rays)
    for (uint64_t r : traced) *rays += r;
  std::vector<float> b0;
  m.cache_b0(val, glm::vec3(light.color), b0);
  return gather_cache(b0);
}

IndirectLight::CachePoint IndirectLight::cache_point(size_t i) const {
  const Impl& m = *impl_;
  return {m.org.at(i), m.n[i], m.ng[i], m.rho[i]};
}

RgbVector IndirectLight::gather_cache(const std::vector<float>& b0) const {
  return impl_->gather_cache(b0);
}

void IndirectLight::add_range(const RgbVector& g, size_t begin, size_t end, float* rgb) const {
  impl_->add_range(g, begin, end, rgb);
}

const IndirectOperator& IndirectLight::op() const {
  return *impl_;
}

GiStats IndirectLight::stats() const {
  const Impl& m = *impl_;
  return {m.cell,
          m.opt.stride,
          m.org.size(),
          m.ls_org.size(),
          m.sample_pixel.size(),
          m.transport.idx.size(),
          m.gather.idx.size(),
          m.build_rays,
          m.lookups ? double(m.missing) / double(m.lookups) : 0.0,
          m.seconds};
}

nlohmann::ordered_json GiStats::to_json() const {
  return {{"cell_size", cell_size},
          {"stride", stride},
          {"cache_points", cache_points},
          {"cell_light_samples", cell_light_samples},
          {"samples", samples},
          {"transport_entries", transport_entries},
          {"gather_entries", gather_entries},
          {"build_rays", build_rays},
          {"missing_cell_share", missing_cell_share},
          {"seconds", seconds}};
}

}  // namespace pano
