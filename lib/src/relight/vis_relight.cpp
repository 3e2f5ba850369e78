// CPU relighting of a vis model (direct_vis.hpp, model.hpp): the direct light from the pixel's
// BRDF and its interpolated visibility, plus the indirect cpca model's relight. Every pixel's
// value depends on that pixel only and is summed in a fixed order: the same bytes at any thread
// count.
#include <fmt/format.h>

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "panorelight/bake/shading_x8.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/fit/direct_vis.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/grid_interp.hpp"
#include "panorelight/math/lanes_x8.hpp"
#include "panorelight/relight/model.hpp"
#include "panorelight/relight/model_info.hpp"
#include "panorelight/relight/vis_model.hpp"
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
  VisRelightModel(DirectVisibility d, std::unique_ptr<RelightModel> indirect)
      : d_(std::move(d)), interp_(d_.grid), ind_(std::move(indirect)) {
    for (const glm::dvec3& l : d_.grid.dirs) {
      dirs_.push_back(glm::vec3(l));
      dx_.push_back(dirs_.back().x), dy_.push_back(dirs_.back().y), dz_.push_back(dirs_.back().z);
    }
    width = d_.width;
    height = d_.height;
    bake_hash = d_.bake_hash;
    pixels_ = d_.count();
    nblocks_ = (pixels_ + kL - 1) / kL;
    build_blocks();
    build_planes();
    d_.bits = {}, d_.hit = {}, d_.n = {}, d_.ng = {}, d_.v = {}, d_.brdf = {};
  }
  std::string basis() const override { return "vis"; }
  const PanoramaSpec& direct_pano() const { return d_.pano; }
  size_t direct_count() const { return pixels_; }
  std::string describe() const override {
    return fmt::format("vis: direct visibility on {} + indirect {}", d_.grid.spec(),
                       ind_ ? ind_->describe() : std::string("none (no bounces)"));
  }
  uint64_t memory_bytes() const override {
    return planes_size_ + blocks_.size() * sizeof(VisBlock) + (ind_ ? ind_->memory_bytes() : 0);
  }

  // 8 pixels at a time: the visibility of the 4 taps from the planes (the same taps for every
  // pixel), then brdf_cos_x8 (shading_x8.hpp: brdf_cos bit for bit) for the blocks with a lit
  // lane; the operations of visibility() below in its order, so the same bytes as one pixel at
  // a time.
  void add_directional(const Light& light, RelightAccum& acc) const override {
    const GridTaps tp = interp_.taps(light.direction);
    const glm::vec3 L(light.direction), col(light.color * light.intensity);
    if (acc.width != width || acc.height != height)
      throw std::invalid_argument("vis relight: accumulator size differs from the model's");
    using V = __m256;
    const V zero = _mm256_setzero_ps();
    alignas(32) float lb[3][8];
    for (int c = 0; c < 3; ++c)
      for (size_t lane = 0; lane < kL; ++lane) lb[c][lane] = L[c];
    V t[4][3], w[4];
    const uint8_t* plane[4];
    for (int k = 0; k < 4; ++k) {
      for (int c = 0; c < 3; ++c) t[k][c] = _mm256_set1_ps(dirs_[tp.index[k]][c]);
      w[k] = _mm256_set1_ps(tp.weight[k]);
      plane[k] = &planes_[size_t(tp.index[k]) * nb()];
    }
    // A lane mask from a byte of bits (bit `lane`).
    auto lanes_of = [](uint32_t byte) { return _mm256_castsi256_ps(lanes_of_bits(byte)); };
    const V Lv[3] = {_mm256_set1_ps(L.x), _mm256_set1_ps(L.y), _mm256_set1_ps(L.z)};
    const V cv[3] = {_mm256_set1_ps(col.x), _mm256_set1_ps(col.y), _mm256_set1_ps(col.z)};
    const V wnz[4] = {
        _mm256_cmp_ps(w[0], zero, _CMP_NEQ_UQ), _mm256_cmp_ps(w[1], zero, _CMP_NEQ_UQ),
        _mm256_cmp_ps(w[2], zero, _CMP_NEQ_UQ), _mm256_cmp_ps(w[3], zero, _CMP_NEQ_UQ)};
    parallel_blocks(nb(), kGrain / kL, [&](size_t b0, size_t b1) {
      alignas(32) float out[3][8];
      for (size_t b = b0; b < b1; ++b) {
        const VisBlock& blk = blocks_[b];
        if (!blk.hit) continue;
        V n[3], ng[3];
        for (int c = 0; c < 3; ++c)
          n[c] = _mm256_load_ps(blk.s.n[c]), ng[c] = _mm256_load_ps(blk.ng[c]);
        const V front =
            _mm256_and_ps(lanes_of(blk.hit), _mm256_cmp_ps(dot_x8(ng, Lv), zero, _CMP_GT_OQ));
        if (_mm256_testz_ps(front, front)) continue;
        V lit = zero, facing = zero;
        for (int k = 0; k < 4; ++k) {
          const V f = _mm256_and_ps(
              wnz[k], _mm256_and_ps(_mm256_cmp_ps(dot_x8(n, t[k]), zero, _CMP_GT_OQ),
                                    _mm256_cmp_ps(dot_x8(ng, t[k]), zero, _CMP_GT_OQ)));
          const V on = _mm256_and_ps(f, lanes_of(plane[k][b]));
          facing = _mm256_add_ps(facing, _mm256_and_ps(f, w[k]));
          lit = _mm256_add_ps(lit, _mm256_and_ps(on, w[k]));
        }
        // vis = lit / facing where lit ≠ 0 (and the pixel faces L), else 0.
        const V shown = _mm256_and_ps(front, _mm256_cmp_ps(lit, zero, _CMP_NEQ_UQ));
        if (_mm256_testz_ps(shown, shown)) continue;
        const V vis = _mm256_and_ps(shown, _mm256_div_ps(lit, facing));
        const V any = _mm256_cmp_ps(vis, zero, _CMP_GT_OQ);
        brdf_cos_x8(blk.s, lb, out);
        for (size_t c = 0; c < 3; ++c) {
          float* a = &acc.v[(b * 3 + c) * kL];
          const V add = _mm256_mul_ps(_mm256_mul_ps(_mm256_loadu_ps(out[c]), vis), cv[c]);
          const V old = _mm256_loadu_ps(a);
          _mm256_storeu_ps(a, _mm256_blendv_ps(old, _mm256_add_ps(old, add), any));
        }
      }
    });
    if (ind_) ind_->add_directional(light, acc);
  }

  // Ring grids: 8 pixels at a time (point_taps_x8.hpp: the direction, scale and taps in float,
  // as the cpca relighter and the GL pass find them), the visibility and brdf_cos_x8 as for a
  // directional light. Point grids: per pixel, GridInterpolator's taps in double.
  void add_point(const PointMap& pts, const Light& light, RelightAccum& acc) const override {
    if (pts.width != width || pts.height != height)
      throw std::invalid_argument("vis relight: point map size differs from the model's");
    if (!interp_.bilinear()) {
      add_point_taps(pts, light, acc);
      if (ind_) ind_->add_point(pts, light, acc);
      return;
    }
    if (acc.width != width || acc.height != height)
      throw std::invalid_argument("vis relight: accumulator size differs from the model's");
    using V = __m256;
    const V zero = _mm256_setzero_ps();
    const glm::vec3 col(light.color);
    const V cv[3] = {_mm256_set1_ps(col.x), _mm256_set1_ps(col.y), _mm256_set1_ps(col.z)};
    const __m256i vnb = _mm256_set1_epi32(int(nb()));
    parallel_blocks(nb(), kGrain / kL, [&](size_t b0, size_t b1) {
      PointTaps8 pt(d_.grid, light);
      alignas(32) float lb[3][8], out[3][8];
      for (size_t b = b0; b < b1; ++b) {
        const VisBlock& blk = blocks_[b];
        if (!blk.hit || !pt.at(&pts.data[b * 4 * kL])) continue;
        const __m256i hit = lanes_of_bits(unsigned(blk.hit));
        const V r = _mm256_sqrt_ps(pt.r2);
        const V u[3] = {_mm256_div_ps(pt.x, r), _mm256_div_ps(pt.y, r), _mm256_div_ps(pt.z, r)};
        V n[3], ng[3];
        for (int c = 0; c < 3; ++c)
          n[c] = _mm256_load_ps(blk.s.n[c]), ng[c] = _mm256_load_ps(blk.ng[c]);
        const V front = _mm256_and_ps(_mm256_and_ps(pt.ok, _mm256_castsi256_ps(hit)),
                                      _mm256_cmp_ps(dot_x8(ng, u), zero, _CMP_GT_OQ));
        if (_mm256_testz_ps(front, front)) continue;
        const __m256i row = _mm256_set1_epi32(int(b));
        V lit = zero, facing = zero;
        for (int k = 0; k < 4; ++k) {
          const V t[3] = {_mm256_i32gather_ps(dx_.data(), pt.tap[k], 4),
                          _mm256_i32gather_ps(dy_.data(), pt.tap[k], 4),
                          _mm256_i32gather_ps(dz_.data(), pt.tap[k], 4)};
          const V f = _mm256_and_ps(_mm256_cmp_ps(pt.w[k], zero, _CMP_NEQ_UQ),
                                    _mm256_and_ps(_mm256_cmp_ps(dot_x8(n, t), zero, _CMP_GT_OQ),
                                                  _mm256_cmp_ps(dot_x8(ng, t), zero, _CMP_GT_OQ)));
          // Light l's byte of this block (4 bytes read: planes_ is padded), bit `lane`.
          const __m256i at = _mm256_add_epi32(_mm256_mullo_epi32(pt.tap[k], vnb), row);
          const __m256i bits =
              _mm256_i32gather_epi32(reinterpret_cast<const int*>(planes_.get()), at, 1);
          const V on = _mm256_and_ps(f, _mm256_castsi256_ps(lanes_of_bits(bits)));
          facing = _mm256_add_ps(facing, _mm256_and_ps(f, pt.w[k]));
          lit = _mm256_add_ps(lit, _mm256_and_ps(on, pt.w[k]));
        }
        const V shown = _mm256_and_ps(front, _mm256_cmp_ps(lit, zero, _CMP_NEQ_UQ));
        if (_mm256_testz_ps(shown, shown)) continue;
        const V vis = _mm256_and_ps(shown, _mm256_div_ps(lit, facing));
        const V any = _mm256_cmp_ps(vis, zero, _CMP_GT_OQ);
        for (int c = 0; c < 3; ++c) _mm256_store_ps(lb[c], u[c]);
        brdf_cos_x8(blk.s, lb, out);
        for (size_t c = 0; c < 3; ++c) {
          float* a = &acc.v[(b * 3 + c) * kL];
          const V add = _mm256_mul_ps(
              _mm256_mul_ps(_mm256_mul_ps(_mm256_loadu_ps(out[c]), vis), cv[c]), pt.scale);
          const V old = _mm256_loadu_ps(a);
          _mm256_storeu_ps(a, _mm256_blendv_ps(old, _mm256_add_ps(old, add), any));
        }
      }
    });
    if (ind_) ind_->add_point(pts, light, acc);
  }

  nlohmann::ordered_json add_environment(const EnvImage& env, double intensity,
                                         RelightAccum& acc) const override {
    const std::vector<double> e = env_grid_splat(d_.grid, env);
    const size_t N = d_.grid.size();
    std::vector<glm::vec3> el(N);
    const double s = intensity / std::numbers::pi;
    double total[3] = {0, 0, 0};
    for (size_t l = 0; l < N; ++l) {
      el[l] = glm::vec3(float(e[l * 3] * s), float(e[l * 3 + 1] * s), float(e[l * 3 + 2] * s));
      for (int c = 0; c < 3; ++c) total[c] += e[l * 3 + size_t(c)];
    }
    if (acc.width != width || acc.height != height)
      throw std::invalid_argument("vis relight: accumulator size differs from the model's");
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
    // Taps the surface faces away from (N·L_k ≤ 0 or N_g·L_k ≤ 0) were never lit in the bake
    // whatever the occluders: they say nothing of the visibility, and near the horizon they
    // would darken an unshadowed pixel. V is the facing taps' weighted mean.
    const glm::vec3 n = normal(b, lane);
    // Branch-free (the tests are unpredictable at shadow edges and on rough normals): a tap
    // left out adds 0, which leaves the sums' bits as skipping it would.
    float lit_w = 0.0f, facing = 0.0f;
    for (int k = 0; k < 4; ++k) {
      const uint32_t l = tp.index[k];
      const glm::vec3& t = dirs_[l];
      const bool f = (tp.weight[k] != 0.0f) & (n.x * t.x + n.y * t.y + n.z * t.z > 0.0f) &
                     (ng.x * t.x + ng.y * t.y + ng.z * t.z > 0.0f);
      const bool on = f & lit(p, l);
      facing += f ? tp.weight[k] : 0.0f;
      lit_w += on ? tp.weight[k] : 0.0f;
    }
    if (lit_w == 0.0f) return 0.0f;
    return lit_w / facing;
  }

  template <class Fn>
  void for_pixels(RelightAccum& acc, const Fn& fn) const {
    if (acc.width != width || acc.height != height)
      throw std::invalid_argument("vis relight: accumulator size differs from the model's");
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
  GridInterpolator interp_;
  std::vector<glm::vec3> dirs_;      // the visibility grid's lights, float
  std::vector<float> dx_, dy_, dz_;  // the same as arrays (the point lights' gathers)
  std::unique_ptr<RelightModel> ind_;
  size_t pixels_ = 0, nblocks_ = 0;
  std::vector<VisBlock> blocks_;
  std::unique_ptr<uint8_t[]> planes_;
  size_t planes_size_ = 0;
};

}  // namespace

std::unique_ptr<RelightModel> make_model(DirectVisibility direct,
                                         std::unique_ptr<RelightModel> indirect) {
  if (indirect && (indirect->width != direct.width || indirect->height != direct.height))
    throw std::invalid_argument("vis model: the indirect model's size differs");
  auto m = std::make_unique<VisRelightModel>(std::move(direct), std::move(indirect));
  m->pano = m->direct_pano();
  m->emissive.assign(m->direct_count() * 3, 0.0f);
  m->source = "memory";
  return m;
}

VisModel load_vis(const std::string& dir) {
  const ModelInfo info = read_model_info(dir);
  const std::string side = path_join(dir, info.is_pack() ? "pack.json" : "fit.json");
  if (info.basis() != "vis") throw_input(side, "not a vis model");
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
  m.source = info.is_pack() ? "pack:" + info.pack->format : "fit";
  return m;
}

std::unique_ptr<RelightModel> make_model(VisModel v) {
  std::unique_ptr<RelightModel> ind;
  if (v.indirect) ind = make_model(std::move(*v.indirect));
  auto m = std::make_unique<VisRelightModel>(std::move(v.direct), std::move(ind));
  m->pano = v.pano;
  m->emissive = std::move(v.emissive);
  m->source = v.source;
  return m;
}

std::unique_ptr<RelightModel> load_vis_model(const std::string& dir) {
  return make_model(load_vis(dir));
}

}  // namespace pano
