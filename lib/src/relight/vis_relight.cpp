// CPU relighting of a vis or traced model (direct_vis.hpp, model.hpp): the direct light from the
// pixel's BRDF and its visibility — the grid's bits interpolated (vis) or a shadow ray traced
// against the occluder proxy (traced: relight/proxy_shadows.hpp) — plus the indirect cpca model's
// relight. Every pixel's value depends on that pixel only and is summed in a fixed order: the same
// bytes at any thread count.
#include <fmt/format.h>

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "panorelight/bake/occluders.hpp"
#include "panorelight/bake/ray_origin.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/fit/direct_vis.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/env_peaks.hpp"
#include "panorelight/math/grid_interp.hpp"
#include "panorelight/math/lanes_x8.hpp"
#include "panorelight/relight/model.hpp"
#include "panorelight/relight/model_info.hpp"
#include "panorelight/relight/proxy_shadows.hpp"
#include "panorelight/relight/vis_model.hpp"
#include "panorelight/shade/brdf.hpp"
#include "panorelight/shade/light_at.hpp"
#include "panorelight/shade/visibility.hpp"
#include "point_taps_x8.hpp"

namespace pano {
namespace {

namespace fs = std::filesystem;

constexpr size_t kL = size_t(kLanes);
constexpr size_t kGrain = 4096;  // pixels per parallel work item

// Eight pixels of a row of the panorama, as the relighter holds them (structure of arrays): the
// BRDF lanes (BrdfLanes::l unused: the light comes apart), N_g, and which lanes are hit pixels.
struct VisBlock {
  BrdfLanes s;
  alignas(32) float ng[3][8];
  uint32_t hit = 0;  // bit `lane`
};

// The traced basis's eight pixels: their surface points P and the bake's shadow-ray origins.
struct TracedBlock {
  alignas(32) float p[3][8], o[3][8];
};

// The grid a traced model splats environments onto (its lights' visibility traced): the bake's
// default grid, whose floor the vis basis's environments are held to as well.
constexpr const char* kTracedEnvGrid = "latlong:16x32";

LightGrid model_grid(const DirectVisibility& d) {
  return d.traced ? make_grid(kTracedEnvGrid) : d.grid;
}

// 8x8 bit transpose: byte i, bit j of x → byte j, bit i.
uint64_t transpose8(uint64_t x) {
  uint64_t t = (x ^ (x >> 7)) & 0x00AA00AA00AA00AAull;
  x ^= t ^ (t << 7);
  t = (x ^ (x >> 14)) & 0x0000CCCC0000CCCCull;
  x ^= t ^ (t << 14);
  t = (x ^ (x >> 28)) & 0x00000000F0F0F0F0ull;
  x ^= t ^ (t << 28);
  return x;
}

class VisRelightModel : public RelightModel {
 public:
  // `indirect`: the cpca model of the bounces, or null (a bake without bounces). The pixels are
  // re-laid out once: surface as VisBlocks, the visibility bits light-major ("planes": light l's
  // byte b holds the bits of block b's 8 pixels), so a directional frame reads one byte per tap
  // and block, in order, instead of a 64-byte line of each pixel's ⌈N/8⌉-byte row (relight.vis:
  // 223 → see README fps). The pixel-major arrays are freed.
  // A traced model (d.traced) needs `proxy`, a vis model none.
  VisRelightModel(DirectVisibility d, std::unique_ptr<RelightModel> indirect,
                  std::unique_ptr<ProxyShadows> proxy = nullptr)
      : d_(std::move(d)),
        grid_(model_grid(d_)),
        interp_(grid_),
        ind_(std::move(indirect)),
        proxy_(std::move(proxy)) {
    if (d_.traced != bool(proxy_))
      throw std::invalid_argument("vis relight: a traced model needs its proxy, vis none");
    for (const glm::dvec3& l : grid_.dirs) {
      dirs_.push_back(glm::vec3(l));
      dx_.push_back(dirs_.back().x), dy_.push_back(dirs_.back().y), dz_.push_back(dirs_.back().z);
    }
    width = d_.width;
    height = d_.height;
    bake_hash = d_.bake_hash;
    pixels_ = d_.count();
    nblocks_ = (pixels_ + kL - 1) / kL;
    build_blocks();
    if (d_.traced)
      build_traced();
    else
      build_planes();
    d_.bits = {}, d_.hit = {}, d_.n = {}, d_.ng = {}, d_.v = {}, d_.brdf = {}, d_.depth = {};
  }
  Basis basis() const override { return d_.traced ? Basis::Traced : Basis::Vis; }
  const PanoramaSpec& direct_pano() const { return d_.pano; }
  size_t direct_count() const { return pixels_; }
  std::string describe() const override {
    const std::string ind = ind_ ? ind_->describe() : std::string("none (no bounces)");
    if (proxy_)
      return fmt::format(
          "traced: direct light traced against the occluder proxy ({} + {} masked triangles, "
          "{:.3g} mm) + indirect {}",
          proxy_->triangles(), proxy_->masked_triangles(), proxy_->error_m() * 1e3, ind);
    return fmt::format("vis: direct visibility on {} + indirect {}", d_.grid.spec(), ind);
  }
  uint64_t memory_bytes() const override {
    return planes_size_ + blocks_.size() * sizeof(VisBlock) + traced_.size() * sizeof(TracedBlock) +
           (proxy_ ? proxy_->memory_bytes() : 0) + (ind_ ? ind_->memory_bytes() : 0);
  }

  bool add_direct_traced(const Light& light, RelightAccum& acc) const override {
    if (!proxy_) return false;
    add_traced(light, acc);
    return true;
  }
  const ProxyShadows* proxy_shadows() const override { return proxy_.get(); }

  // 8 pixels at a time: the taps' bits from the planes (the same taps for every pixel), then
  // grid_visibility and brdf_cos over F8 lanes, the per-pixel code's operations in its order.
  void add_directional(const Light& light, RelightAccum& acc) const override {
    check_size(acc);
    if (proxy_) {
      add_traced(light, acc);
      if (ind_) ind_->add_directional(light, acc);
      return;
    }
    const GridTaps tp = interp_.taps(light.direction);
    const Vec3<F8> L(glm::vec3(light.direction)), col(glm::vec3(light.color * light.intensity));
    GridTap<F8> taps[4];
    const uint8_t* plane[4];
    for (int k = 0; k < 4; ++k) {
      taps[k].t = Vec3<F8>(dirs_[tp.index[k]]);
      taps[k].w = F8(tp.weight[k]);
      plane[k] = &planes_[size_t(tp.index[k]) * nb()];
    }
    parallel_blocks(nb(), kGrain / kL, [&](size_t b0, size_t b1) {
      GridTap<F8> tap[4] = {taps[0], taps[1], taps[2], taps[3]};
      for (size_t b = b0; b < b1; ++b) {
        const VisBlock& blk = blocks_[b];
        if (!blk.hit) continue;
        const Vec3<F8> n = load3(blk.s.n), ng = load3(blk.ng);
        const M8 front = mask_of_bits(blk.hit) & (dot(ng, L) > F8(0.0f));
        if (none(front)) continue;
        for (int k = 0; k < 4; ++k) tap[k].bit = mask_of_bits(plane[k][b]);
        const F8 vis = keep(front, grid_visibility(n, ng, tap));
        const M8 any = vis > F8(0.0f);
        if (none(any)) continue;
        const Vec3<F8> c = brdf_cos(blk.s, L);
        add_lanes(acc, b, any, {c.x * vis * col.x, c.y * vis * col.y, c.z * vis * col.z});
      }
    });
    if (ind_) ind_->add_directional(light, acc);
  }

  // Ring grids: 8 pixels at a time (point_taps_x8.hpp: the direction, scale and taps in float,
  // as the cpca relighter and the GL pass find them), the visibility and brdf_cos as for a
  // directional light. Point grids: per pixel, GridInterpolator's taps in double.
  void add_point(const PointMap& pts, const Light& light, RelightAccum& acc) const override {
    if (pts.width != width || pts.height != height)
      throw std::invalid_argument("vis relight: point map size differs from the model's");
    if (proxy_) {
      add_traced(light, acc);
      if (ind_) ind_->add_point(pts, light, acc);
      return;
    }
    if (!interp_.bilinear()) {
      add_point_taps(pts, light, acc);
      if (ind_) ind_->add_point(pts, light, acc);
      return;
    }
    check_size(acc);
    const Vec3<F8> col(glm::vec3(light.color));
    const __m256i vnb = _mm256_set1_epi32(int(nb()));
    parallel_blocks(nb(), kGrain / kL, [&](size_t b0, size_t b1) {
      PointTaps8 pt(d_.grid, light);
      for (size_t b = b0; b < b1; ++b) {
        const VisBlock& blk = blocks_[b];
        if (!blk.hit || !pt.at(&pts.data[b * 4 * kL])) continue;
        const Vec3<F8>& u = pt.a.l;
        const Vec3<F8> n = load3(blk.s.n), ng = load3(blk.ng);
        const M8 front = M8{pt.ok} & mask_of_bits(unsigned(blk.hit)) & (dot(ng, u) > F8(0.0f));
        if (none(front)) continue;
        const __m256i row = _mm256_set1_epi32(int(b));
        GridTap<F8> tap[4];
        for (int k = 0; k < 4; ++k) {
          tap[k].t = {_mm256_i32gather_ps(dx_.data(), pt.tap[k], 4),
                      _mm256_i32gather_ps(dy_.data(), pt.tap[k], 4),
                      _mm256_i32gather_ps(dz_.data(), pt.tap[k], 4)};
          tap[k].w = pt.w[k];
          // Light l's byte of this block (4 bytes read: planes_ is padded), bit `lane`.
          const __m256i at = _mm256_add_epi32(_mm256_mullo_epi32(pt.tap[k], vnb), row);
          const __m256i bits =
              _mm256_i32gather_epi32(reinterpret_cast<const int*>(planes_.get()), at, 1);
          tap[k].bit = M8{_mm256_castsi256_ps(lanes_of_bits(bits))};
        }
        const F8 vis = keep(front, grid_visibility(n, ng, tap));
        const M8 any = vis > F8(0.0f);
        if (none(any)) continue;
        const Vec3<F8> c = brdf_cos(blk.s, u);
        const F8 sc = pt.scale;
        add_lanes(acc, b, any,
                  {c.x * vis * col.x * sc, c.y * vis * col.y * sc, c.z * vis * col.z * sc});
      }
    });
    if (ind_) ind_->add_point(pts, light, acc);
  }

  nlohmann::ordered_json add_environment(const EnvImage& env, double intensity,
                                         RelightAccum& acc) const override {
    // Traced: the environment's compact bright sources (a sky's sun) as directional lights
    // whose shadows are traced; the rest splatted onto grid_'s lights, each traced too.
    const EnvPeaks peaks = proxy_ ? split_env_peaks(env) : EnvPeaks{};
    const std::vector<double> e = env_grid_splat(grid_, proxy_ ? peaks.rest : env);
    const size_t N = grid_.size();
    std::vector<glm::vec3> el(N);
    const double s = intensity / std::numbers::pi;
    double total[3] = {0, 0, 0};
    for (size_t l = 0; l < N; ++l) {
      el[l] = glm::vec3(float(e[l * 3] * s), float(e[l * 3 + 1] * s), float(e[l * 3 + 2] * s));
      for (int c = 0; c < 3; ++c) total[c] += e[l * 3 + size_t(c)];
    }
    check_size(acc);
    if (proxy_) {
      add_traced_environment(el, acc);
      nlohmann::ordered_json suns = nlohmann::ordered_json::array();
      for (Light l : peaks.lights) {
        for (int c = 0; c < 3; ++c) total[c] += l.intensity * std::numbers::pi * l.color[c];
        l.intensity *= intensity;
        add_traced(l, acc);
        suns.push_back({{"direction", {l.direction.x, l.direction.y, l.direction.z}},
                        {"color", {l.color.x, l.color.y, l.color.z}},
                        {"intensity", l.intensity}});
      }
      nlohmann::ordered_json j = ind_ ? ind_->add_environment(env, intensity, acc) : nullptr;
      return {{"direct",
               {{"projection",
                 fmt::format("texels over {} x the mean luminance as directional lights "
                             "(math/env_peaks.hpp), the rest splatted onto {}'s lights; each "
                             "traced against the occluder proxy",
                             kEnvPeakRatio, grid_.spec())},
                {"peak_lights", suns},
                {"peak_texels", peaks.texels},
                {"irradiance_integral", {total[0], total[1], total[2]}}}},
              {"indirect", j}};
    }
    // Per block, the lights in ascending order: each pixel's sum in the order of its lit lights.
    parallel_blocks(nb(), kGrain / kL, [&](size_t b0, size_t b1) {
      for (size_t b = b0; b < b1; ++b) {
        const VisBlock& blk = blocks_[b];
        glm::vec3 sum[kL] = {};
        for (size_t l = 0; blk.hit && l < N; ++l) {
          for (uint32_t m = planes_[l * nb() + b] & blk.hit; m; m &= m - 1) {
            const size_t lane = size_t(__builtin_ctz(m));
            sum[lane] +=
                brdf_cos(params(blk, lane), normal(blk, lane), view(blk, lane), dirs_[l]) * el[l];
          }
        }
        for (size_t lane = 0; lane < kL; ++lane)
          for (size_t c = 0; c < 3; ++c) acc.v[(b * 3 + c) * kL + lane] += sum[lane][int(c)];
      }
    });
    nlohmann::ordered_json j = ind_ ? ind_->add_environment(env, intensity, acc) : nullptr;
    return {{"direct",
             {{"projection", "radiance splatted onto the visibility grid's lights"},
              {"irradiance_integral", {total[0], total[1], total[2]}}}},
            {"indirect", j}};
  }

 private:
  size_t nb() const { return nblocks_; }
  static glm::vec3 lane3(const float (&a)[3][8], size_t lane) {
    return glm::vec3(a[0][lane], a[1][lane], a[2][lane]);
  }
  static glm::vec3 normal(const VisBlock& b, size_t lane) { return lane3(b.s.n, lane); }
  static glm::vec3 view(const VisBlock& b, size_t lane) { return lane3(b.s.v, lane); }
  static BrdfParams params(const VisBlock& b, size_t lane) {
    BrdfParams p;
    p.base_color = lane3(b.s.base, lane);
    p.f0 = lane3(b.s.f0, lane);
    p.specular = b.s.specular[lane], p.metallic = b.s.metallic[lane];
    p.alpha2 = b.s.alpha2[lane];
    return p;
  }
  bool lit(size_t p, size_t l) const { return (planes_[l * nb() + p / kL] >> (p % kL)) & 1u; }

  // Direct light traced against the proxy, 8 pixels at a time, for every light type alike:
  // light_at<F8> at the pixels' P, the bake's facing tests, one shadow packet from the bake's
  // origins (a point light's ray ends 1e-4·|S − P| short of it, as the bake's), brdf_cos.
  void add_traced(const Light& light, RelightAccum& acc) const {
    check_size(acc);
    const LightFrame frame(light);
    const Vec3<F8> col(glm::vec3(light.color));
    const F8 inf(std::numeric_limits<float>::infinity()), shorten(1.0f - 1e-4f);
    parallel_blocks(nb(), kGrain / kL, [&](size_t b0, size_t b1) {
      for (size_t b = b0; b < b1; ++b) {
        const VisBlock& blk = blocks_[b];
        if (!blk.hit) continue;
        const TracedBlock& tb = traced_[b];
        const LightAt<F8> a = light_at(frame, load3(tb.p), 1e-6f);
        const M8 on = mask_of_bits(blk.hit) & facing(a, load3(blk.s.n), load3(blk.ng));
        if (none(on)) continue;
        const F8 tfar = frame.directional ? inf : a.dist * shorten;
        const M8 lit = proxy_->lit(on, load3(tb.o), a.l, tfar);
        if (none(lit)) continue;
        const Vec3<F8> c = brdf_cos(blk.s, a.l);
        const F8 sc = a.scale;
        add_lanes(acc, b, lit, {c.x * sc * col.x, c.y * sc * col.y, c.z * sc * col.z});
      }
    });
  }

  // An environment splatted onto grid_'s lights (el: radiance · weight / π), each light's
  // visibility traced: per block, the lights in ascending order.
  void add_traced_environment(const std::vector<glm::vec3>& el, RelightAccum& acc) const {
    const F8 inf(std::numeric_limits<float>::infinity()), zero(0.0f);
    parallel_blocks(nb(), kGrain / kL, [&](size_t b0, size_t b1) {
      for (size_t b = b0; b < b1; ++b) {
        const VisBlock& blk = blocks_[b];
        if (!blk.hit) continue;
        const Vec3<F8> n = load3(blk.s.n), ng = load3(blk.ng), o = load3(traced_[b].o);
        const M8 hit = mask_of_bits(blk.hit);
        Vec3<F8> sum(zero);
        for (size_t l = 0; l < el.size(); ++l) {
          if (el[l] == glm::vec3(0.0f)) continue;
          const Vec3<F8> t(dirs_[l]);
          const M8 on = hit & (dot(n, t) > zero) & (dot(ng, t) > zero);
          if (none(on)) continue;
          const M8 lit = proxy_->lit(on, o, t, inf);
          if (none(lit)) continue;
          const Vec3<F8> c = brdf_cos(blk.s, t);
          sum = {select(lit, sum.x + c.x * F8(el[l].x), sum.x),
                 select(lit, sum.y + c.y * F8(el[l].y), sum.y),
                 select(lit, sum.z + c.z * F8(el[l].z), sum.z)};
        }
        add_lanes(acc, b, hit, sum);
      }
    });
  }

  void build_blocks() {
    blocks_.assign(nb(), VisBlock{});
    const BrdfParams none{};
    for (size_t p = 0; p < pixels_; ++p) {
      VisBlock& b = blocks_[p / kL];
      const int lane = int(p % kL);
      b.s.set(lane, d_.brdf[p], d_.n[p], d_.v[p], glm::vec3(0.0f));
      for (int c = 0; c < 3; ++c) b.ng[c][lane] = d_.ng[p][c];
      if (d_.hit[p]) b.hit |= 1u << lane;
    }
    // Lanes past the last pixel: finite values, never used.
    for (size_t p = pixels_; p < nb() * kL; ++p)
      blocks_[p / kL].s.set(int(p % kL), none, glm::vec3(0, 0, 1), glm::vec3(0, 0, 1),
                            glm::vec3(0.0f));
  }

  // The traced basis's P and origins (ray_origin.hpp: the bake's own, from depth, eye, N_g).
  void build_traced() {
    traced_.assign(nb(), TracedBlock{});
    parallel_blocks(pixels_, kGrain, [&](size_t p0, size_t p1) {
      for (size_t p = p0; p < p1; ++p) {
        if (!d_.hit[p]) continue;
        const int x = int(p % size_t(d_.width)), y = int(p / size_t(d_.width));
        const RayStart rs =
            ray_start(d_.eye, d_.pano.pixel_direction(x, y), d_.depth[p], d_.ng[p], d_.diagonal);
        TracedBlock& t = traced_[p / kL];
        for (int c = 0; c < 3; ++c) t.p[c][p % kL] = rs.p[c], t.o[c][p % kL] = rs.o[c];
      }
    });
  }

  // planes_[l·blocks + b] bit lane = light l of pixel 8b + lane, from the rows 8 pixels and 8
  // lights at a time, in tiles of 64 blocks: each tile fills one cache line of every plane while
  // its 512 rows stay in cache.
  void build_planes() {
    const size_t B = d_.bytes_per_pixel, N = d_.grid.size(), tile = 64;
    // Every byte is written below: no zero fill (268 MB at latlong:64x128), and the pages are
    // first touched by the worker threads.
    planes_size_ = N * nb();
    planes_.reset(new uint8_t[planes_size_ + 4]);  // + 4: the point lights' 4-byte gathers
    std::fill_n(&planes_[planes_size_], 4, uint8_t(0));
    parallel_blocks((nb() + tile - 1) / tile, 1, [&](size_t t0, size_t t1) {
      for (size_t t = t0; t < t1; ++t) {
        const size_t b0 = t * tile, b1 = std::min(nb(), b0 + tile);
        for (size_t k = 0; k < B; ++k)
          for (size_t b = b0; b < b1; ++b) {
            uint64_t x = 0;
            for (size_t lane = 0; lane < kL && b * kL + lane < pixels_; ++lane)
              x |= uint64_t(d_.bits[(b * kL + lane) * B + k]) << (8 * lane);
            x = transpose8(x);
            for (size_t j = 0; j < 8 && k * 8 + j < N; ++j)
              planes_[(k * 8 + j) * nb() + b] = uint8_t(x >> (8 * j));
          }
      }
    });
  }

  // Point lights on a point grid: per pixel, GridInterpolator's taps of L = S − P in double.
  void add_point_taps(const PointMap& pts, const Light& light, RelightAccum& acc) const {
    const glm::vec3 col(light.color);
    for_pixels(acc, [&](size_t p, float out[3]) {
      out[0] = out[1] = out[2] = 0.0f;
      glm::dvec3 to;
      double r, scale;
      if (!point_toward(&pts.data[p / kL * 4 * kL], p % kL, light, to, r, scale)) return;
      const glm::dvec3 u = to / r;
      const glm::vec3 c = direct(p, glm::vec3(u), interp_.taps(u)) * col * float(scale);
      out[0] = c.x, out[1] = c.y, out[2] = c.z;
    });
  }

  // brdf_cos(p, L) · V(p, L) for a unit white light from L (the bake's facing tests at L).
  glm::vec3 direct(size_t p, const glm::vec3& L, const GridTaps& tp) const {
    const float vis = visibility(p, L, tp);
    if (!(vis > 0.0f)) return glm::vec3(0.0f);
    const VisBlock& b = blocks_[p / kL];
    const size_t lane = p % kL;
    return brdf_cos(params(b, lane), normal(b, lane), view(b, lane), L) * vis;
  }

  // V(p, L) (0 for a miss pixel or N_g·L ≤ 0).
  float visibility(size_t p, const glm::vec3& L, const GridTaps& tp) const {
    const VisBlock& b = blocks_[p / kL];
    const size_t lane = p % kL;
    if (!((b.hit >> lane) & 1u)) return 0.0f;
    const glm::vec3 ng = lane3(b.ng, lane);
    if (!(ng.x * L.x + ng.y * L.y + ng.z * L.z > 0.0f)) return 0.0f;
    GridTap<float> tap[4];
    for (int k = 0; k < 4; ++k) tap[k] = {dirs_[tp.index[k]], tp.weight[k], lit(p, tp.index[k])};
    return grid_visibility(normal(b, lane), ng, tap);
  }

  void check_size(const RelightAccum& acc) const {
    if (acc.width != width || acc.height != height)
      throw std::invalid_argument("vis relight: accumulator size differs from the model's");
  }

  // acc's block b += v in the lanes of `on`.
  static void add_lanes(RelightAccum& acc, size_t b, M8 on, const Vec3<F8>& v) {
    for (int c = 0; c < 3; ++c) {
      float* a = &acc.v[(b * 3 + size_t(c)) * kL];
      const F8 old = F8::load(a);
      select(on, old + v[c], old).store(a);
    }
  }

  template <class Fn>
  void for_pixels(RelightAccum& acc, const Fn& fn) const {
    check_size(acc);
    const size_t P = pixels_;
    parallel_blocks(P, kGrain, [&](size_t b, size_t e) {
      float out[3];
      for (size_t p = b; p < e; ++p) {
        fn(p, out);
        for (size_t c = 0; c < 3; ++c) acc.v[(p / kL * 3 + c) * kL + p % kL] += out[c];
      }
    });
  }

  DirectVisibility d_;  // the grid and metadata (its pixel arrays freed: blocks_ and planes_)
  LightGrid grid_;      // the visibility grid (vis) or kTracedEnvGrid (traced)
  GridInterpolator interp_;
  std::vector<glm::vec3> dirs_;      // grid_'s lights, float
  std::vector<float> dx_, dy_, dz_;  // the same as arrays (the point lights' gathers)
  std::unique_ptr<RelightModel> ind_;
  std::unique_ptr<ProxyShadows> proxy_;  // traced: the occluder proxy's shadow rays
  std::vector<TracedBlock> traced_;      // traced: P and origins per block
  size_t pixels_ = 0, nblocks_ = 0;
  std::vector<VisBlock> blocks_;
  std::unique_ptr<uint8_t[]> planes_;
  size_t planes_size_ = 0;
};

}  // namespace

std::unique_ptr<RelightModel> make_model(DirectVisibility direct,
                                         std::unique_ptr<RelightModel> indirect,
                                         const OccluderProxy* proxy) {
  if (indirect && (indirect->width != direct.width || indirect->height != direct.height))
    throw std::invalid_argument("vis model: the indirect model's size differs");
  auto m =
      std::make_unique<VisRelightModel>(std::move(direct), std::move(indirect),
                                        proxy ? std::make_unique<ProxyShadows>(*proxy) : nullptr);
  m->pano = m->direct_pano();
  m->emissive.assign(m->direct_count() * 3, 0.0f);
  m->source = "memory";
  return m;
}

VisModel load_vis(const std::string& dir) {
  const ModelInfo info = read_model_info(dir);
  const std::string side = path_join(dir, info.is_pack() ? "pack.json" : "fit.json");
  if (!surface_basis(info.basis())) throw_input(side, "not a vis or traced model");
  // Every file the sidecar lists is there (and, in a pack, has its recorded hash); indirect/'s
  // are checked by its own loader against its own pack.json, so not hashed twice here.
  if (info.is_pack()) {
    for (const PackFile& f : info.pack->files) {
      if (f.name.rfind(std::string(kVisIndirectDir) + "/", 0) == 0) continue;
      const std::string path = path_join(dir, f.name);
      if (!fs::exists(path)) throw_input(side, "lists {}, which is missing", path);
      if (hash_file(path) != f.hash) throw_input(path, "content differs from the hash in {}", side);
    }
  } else {
    for (const auto& [role, name] : info.fit->files)
      if (!fs::exists(path_join(dir, name)))
        throw_input(side, "lists {}, which is missing", path_join(dir, name));
  }
  VisModel m;
  const std::string dp = path_join(dir, kDirectVisFile);
  m.direct = read_direct_visibility(dp);
  const std::string bake = info.is_pack() ? info.pack->bake_hash : info.fit->bake_hash;
  const int w = info.is_pack() ? info.pack->width : info.fit->width;
  const int h = info.is_pack() ? info.pack->height : info.fit->height;
  if (m.direct.bake_hash != bake)
    throw_input(dp, "from bake {}, the model ({}) is from bake {}", m.direct.bake_hash, side, bake);
  if (m.direct.width != w || m.direct.height != h)
    throw_input(dp, "size {}x{}, the model ({}) is {}x{}", m.direct.width, m.direct.height, side, w,
                h);
  const bool traced = info.basis() == Basis::Traced;
  if (m.direct.traced != traced)
    throw_input(dp, "{} (the model, {}, is {})",
                m.direct.traced ? "traced (no grid)" : "has a grid", side,
                basis_name(info.basis()));
  if (traced) m.proxy = read_occluders(path_join(dir, kOccludersFile), bake);
  if (info.clusters() > 0) {
    const std::string ind_dir = path_join(dir, kVisIndirectDir);
    m.indirect = load_cpca_model(ind_dir);
    const CpcaModel& ind = *m.indirect;
    if (ind.bake_hash != bake || ind.width != w || ind.height != h)
      throw_input(ind_dir, "its model (bake {}, {}x{}) is not {}'s (bake {}, {}x{})", ind.bake_hash,
                  ind.width, ind.height, side, bake, w, h);
  }
  m.pano = m.direct.pano;
  m.pano.mapping = info.is_pack() ? info.pack->mapping : info.fit->mapping;
  m.pano.width = w;
  m.pano.height = h;
  m.emissive = read_emissive(path_join(dir, "emissive.exr"), w, h);
  m.source = info.is_pack() ? "pack:" + pack_format_name(info.pack->format) : "fit";
  return m;
}

std::unique_ptr<RelightModel> make_model(VisModel v) {
  std::unique_ptr<RelightModel> ind;
  if (v.indirect) ind = make_model(std::move(*v.indirect));
  auto m = std::make_unique<VisRelightModel>(
      std::move(v.direct), std::move(ind),
      v.proxy ? std::make_unique<ProxyShadows>(*v.proxy) : nullptr);
  m->pano = v.pano;
  m->emissive = std::move(v.emissive);
  m->source = v.source;
  return m;
}

std::unique_ptr<RelightModel> load_vis_model(const std::string& dir) {
  return make_model(load_vis(dir));
}

}  // namespace pano
