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
#include "panorelight/relight/model.hpp"
#include "panorelight/relight/model_info.hpp"
#include "panorelight/relight/vis_model.hpp"

namespace pano {
namespace {

namespace fs = std::filesystem;

constexpr size_t kL = size_t(kLanes);
constexpr size_t kGrain = 4096;  // pixels per parallel work item
constexpr size_t kAhead = 32;    // pixels the visibility rows are prefetched ahead

class VisRelightModel : public RelightModel {
 public:
  // `indirect`: the cpca model of the bounces, or null (a bake without bounces).
  VisRelightModel(DirectVisibility d, std::unique_ptr<RelightModel> indirect)
      : d_(std::move(d)), interp_(d_.grid), ind_(std::move(indirect)) {
    for (const glm::dvec3& l : d_.grid.dirs) dirs_.push_back(glm::vec3(l));
    width = d_.width;
    height = d_.height;
    bake_hash = d_.bake_hash;
  }
  std::string basis() const override { return "vis"; }
  const PanoramaSpec& direct_pano() const { return d_.pano; }
  size_t direct_count() const { return d_.count(); }
  std::string describe() const override {
    return fmt::format("vis: direct visibility on {} + indirect {}", d_.grid.spec(),
                       ind_ ? ind_->describe() : std::string("none (no bounces)"));
  }
  uint64_t memory_bytes() const override {
    return d_.bits.size() + d_.count() * (1 + 9 * 4 + sizeof(BrdfParams)) +
           (ind_ ? ind_->memory_bytes() : 0);
  }

  // 8 pixels at a time: each lane's visibility, then brdf_cos_x8 (shading_x8.hpp: brdf_cos bit
  // for bit) for the blocks with a lit lane; the same bytes as direct() one pixel at a time.
  void add_directional(const Light& light, RelightAccum& acc) const override {
    const GridTaps tp = interp_.taps(light.direction);
    const glm::vec3 L(light.direction), col(light.color * light.intensity);
    if (acc.width != width || acc.height != height)
      throw std::invalid_argument("vis relight: accumulator size differs from the model's");
    const size_t P = d_.count(), blocks = (P + kL - 1) / kL;
    const BrdfParams dummy{};
    // Each pixel's taps lie in its own ⌈N/8⌉-byte row, the same bytes of every row: a stride the
    // hardware prefetchers lose at each page, so the rows kAhead pixels on are fetched ahead
    // (relight.vis: 157 → 196 fps; then the branch-free taps 210 fps).
    size_t first = SIZE_MAX;
    for (int k = 0; k < 4; ++k)
      if (tp.weight[k] != 0.0f) first = std::min<size_t>(first, tp.index[k] / 8);
    if (first == SIZE_MAX) first = 0;
    const size_t B = d_.bytes_per_pixel;
    parallel_blocks(blocks, kGrain / kL, [&](size_t b0, size_t b1) {
      BrdfLanes in;
      alignas(32) float out[3][8];
      float vis[kL];
      for (size_t b = b0; b < b1; ++b) {
        bool any = false;
        for (size_t lane = 0; lane < kL; ++lane) {
          const size_t p = b * kL + lane;
          if (p + kAhead < P)
            _mm_prefetch(reinterpret_cast<const char*>(&d_.bits[(p + kAhead) * B + first]),
                         _MM_HINT_T0);
          vis[lane] = p < P ? visibility(p, L, tp) : 0.0f;
          if (vis[lane] > 0.0f) {
            in.set(int(lane), d_.brdf[p], d_.n[p], d_.v[p], L);
            any = true;
          } else {
            in.set(int(lane), dummy, L, L, L);  // finite values, not used
          }
        }
        if (!any) continue;
        brdf_cos_x8(in, out);
        for (size_t lane = 0; lane < kL; ++lane) {
          if (!(vis[lane] > 0.0f)) continue;
          for (size_t c = 0; c < 3; ++c)
            acc.v[(b * 3 + c) * kL + lane] += (out[c][lane] * vis[lane]) * col[int(c)];
        }
      }
    });
    if (ind_) ind_->add_directional(light, acc);
  }

  void add_point(const PointMap& pts, const Light& light, RelightAccum& acc) const override {
    if (pts.width != width || pts.height != height)
      throw std::invalid_argument("vis relight: point map size differs from the model's");
    const glm::vec3 col(light.color);
    for_pixels(acc, [&](size_t p, float out[3]) {
      out[0] = out[1] = out[2] = 0.0f;
      const size_t b = p / kL, lane = p % kL;
      const float* x = &pts.data[b * 4 * kL];
      if (!(x[3 * kL + lane] > 0.5f)) return;
      const glm::dvec3 to(light.position.x - double(x[lane]),
                          light.position.y - double(x[kL + lane]),
                          light.position.z - double(x[2 * kL + lane]));
      const double r = glm::length(to);
      if (!(r > 1e-6)) return;
      const double scale = light.scale_toward(to, r);
      if (scale == 0.0) return;
      const glm::dvec3 u = to / r;
      const glm::vec3 c = direct(p, glm::vec3(u), interp_.taps(u)) * col * float(scale);
      out[0] = c.x, out[1] = c.y, out[2] = c.z;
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
    for_pixels(acc, [&](size_t p, float out[3]) {
      glm::vec3 sum(0.0f);
      if (d_.hit[p]) {
        const uint8_t* bits = &d_.bits[p * d_.bytes_per_pixel];
        for (size_t by = 0; by < d_.bytes_per_pixel; ++by) {
          for (uint32_t m = bits[by]; m; m &= m - 1) {
            const size_t l = by * 8 + size_t(__builtin_ctz(m));
            sum += brdf_cos(d_.brdf[p], d_.n[p], d_.v[p], dirs_[l]) * el[l];
          }
        }
      }
      out[0] = sum.x, out[1] = sum.y, out[2] = sum.z;
    });
    nlohmann::ordered_json j = ind_ ? ind_->add_environment(env, intensity, acc) : nullptr;
    return {{"direct",
             {{"projection", "radiance splatted onto the visibility grid's lights"},
              {"irradiance_integral", {total[0], total[1], total[2]}}}},
            {"indirect", j}};
  }

 private:
  // brdf_cos(p, L) · V(p, L) for a unit white light from L (the bake's facing tests at L).
  glm::vec3 direct(size_t p, const glm::vec3& L, const GridTaps& tp) const {
    const float vis = visibility(p, L, tp);
    if (!(vis > 0.0f)) return glm::vec3(0.0f);
    return brdf_cos(d_.brdf[p], d_.n[p], d_.v[p], L) * vis;
  }

  // V(p, L) (0 for a miss pixel or N_g·L ≤ 0).
  float visibility(size_t p, const glm::vec3& L, const GridTaps& tp) const {
    if (!d_.hit[p]) return 0.0f;
    const glm::vec3& ng = d_.ng[p];
    if (!(ng.x * L.x + ng.y * L.y + ng.z * L.z > 0.0f)) return 0.0f;
    // Taps the surface faces away from (N·L_k ≤ 0 or N_g·L_k ≤ 0) were never lit in the bake
    // whatever the occluders: they say nothing of the visibility, and near the horizon they
    // would darken an unshadowed pixel. V is the facing taps' weighted mean.
    const glm::vec3& n = d_.n[p];
    // Branch-free (the tests are unpredictable at shadow edges and on rough normals): a tap
    // left out adds 0, which leaves the sums' bits as skipping it would.
    float lit = 0.0f, facing = 0.0f;
    const uint8_t* row = &d_.bits[p * d_.bytes_per_pixel];
    for (int k = 0; k < 4; ++k) {
      const uint32_t l = tp.index[k];
      const glm::vec3& t = dirs_[l];
      const bool f = (tp.weight[k] != 0.0f) & (n.x * t.x + n.y * t.y + n.z * t.z > 0.0f) &
                     (ng.x * t.x + ng.y * t.y + ng.z * t.z > 0.0f);
      const bool on = f & bool((row[l / 8] >> (l % 8)) & 1u);
      facing += f ? tp.weight[k] : 0.0f;
      lit += on ? tp.weight[k] : 0.0f;
    }
    if (lit == 0.0f) return 0.0f;
    return lit / facing;
  }

  template <class Fn>
  void for_pixels(RelightAccum& acc, const Fn& fn) const {
    if (acc.width != width || acc.height != height)
      throw std::invalid_argument("vis relight: accumulator size differs from the model's");
    const size_t P = d_.count();
    parallel_blocks(P, kGrain, [&](size_t b, size_t e) {
      float out[3];
      for (size_t p = b; p < e; ++p) {
        fn(p, out);
        for (size_t c = 0; c < 3; ++c) acc.v[(p / kL * 3 + c) * kL + p % kL] += out[c];
      }
    });
  }

  DirectVisibility d_;
  GridInterpolator interp_;
  std::vector<glm::vec3> dirs_;  // the visibility grid's lights, float
  std::unique_ptr<RelightModel> ind_;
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
