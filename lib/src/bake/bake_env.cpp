// Environment truths in the bake (bake_env.hpp).
#include "panorelight/bake/bake_env.hpp"
#include "../math/hemisphere_sampling.hpp"

#include <glm/geometric.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/math/sky.hpp"

namespace fs = std::filesystem;

namespace pano {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr size_t kBlock = 256;  // pixels (or cache points) per parallel block

using sampling::Frame;
using sampling::mix64;
constexpr auto unit = sampling::unit01;

// One point's hemisphere estimate: Σ over `count` (= s²) stratified cosine samples of
// weight(ω)·V(ω) / count, for ω with n·ω > 0 and ng·ω > 0. `stream` separates pixels from
// cache points. Returns the shadow rays traced.
template <typename Weight>
uint64_t hemisphere(const RayTracer& tracer, const glm::vec3& org, const glm::vec3& n,
                    const glm::vec3& ng, int s, uint64_t seed, uint64_t stream, uint64_t point,
                    const Weight& weight, glm::vec3& out) {
  const Frame frame(n);
  const int count = s * s;
  const uint64_t base = mix64(mix64(seed ^ (stream << 56)) ^ point);
  RayPacket16 pk;
  glm::vec3 dirs[16];
  glm::dvec3 acc(0.0);
  uint64_t rays = 0;
  for (int k0 = 0; k0 < count; k0 += 16) {
    int active = 0;
    for (int j = 0; j < 16; ++j) {
      const int k = k0 + j;
      const uint64_t h = mix64(base ^ uint64_t(k) * 0xD1B54A32D192ED03ull);
      const double u = (double(k % s) + unit(h)) / s, v = (double(k / s) + unit(mix64(h))) / s;
      const glm::vec3 w = frame.cosine_dir(u, v);
      dirs[j] = w;
      const bool on = glm::dot(n, w) > 0.0f && glm::dot(ng, w) > 0.0f;
      pk.valid[j] = on ? -1 : 0;
      pk.org_x[j] = org.x, pk.org_y[j] = org.y, pk.org_z[j] = org.z;
      pk.dir_x[j] = w.x, pk.dir_y[j] = w.y, pk.dir_z[j] = w.z;
      pk.tnear[j] = 0.0f;
      pk.tfar[j] = on ? kInf : 0.0f;
      pk.time[j] = 0.0f;
      pk.mask[j] = 0xFFFFFFFFu;
      pk.id[j] = unsigned(j);
      pk.flags[j] = 0;
      active += on ? 1 : 0;
    }
    if (active == 0) continue;
    tracer.occluded16(pk);
    rays += uint64_t(active);
    for (int j = 0; j < 16; ++j)  // fixed order: the same sum at any thread count
      if (pk.valid[j] && pk.tfar[j] != -kInf) acc += glm::dvec3(weight(dirs[j]));
  }
  out = glm::vec3(acc / double(count));
  return rays;
}

int side_of(int n) {
  int s = 4;
  while (s * s < n) s += 4;
  return s;
}

}  // namespace

int stratified_count(int n) {
  const int s = side_of(n);
  return s * s;
}

EnvRenderStats render_env(const Baker& baker, const EnvLight& env, float* rgb) {
  const auto t0 = std::chrono::steady_clock::now();
  const PrimaryData& d = baker.primary();
  const RayTracer& tracer = baker.tracer();
  const EnvRadiance E(env);
  EnvRenderStats st;
  const int s = side_of(env.samples);
  st.samples = s * s;

  // The sun disc (skies): the bake's directional light, with its bounces.
  Light sun;
  const bool has_sun = E.sun(sun) && sun.intensity > 0;
  if (has_sun) {
    st.rays += baker.render(sun, rgb);
  } else {
    std::fill(rgb, rgb + 3 * d.count, 0.0f);
  }

  // Direct sky per pixel.
  const size_t nb = (d.count + kBlock - 1) / kBlock;
  std::vector<uint64_t> rays(nb, 0);
  parallel_blocks(d.count, kBlock, [&](size_t b, size_t e) {
    uint64_t r = 0;
    for (size_t i = b; i < e; ++i) {
      if (!d.hit[i]) continue;
      const glm::vec3 n(d.nx[i], d.ny[i], d.nz[i]), ng(d.gx[i], d.gy[i], d.gz[i]),
          v(d.vx[i], d.vy[i], d.vz[i]), o(d.ox[i], d.oy[i], d.oz[i]);
      const BrdfParams& p = d.brdf[i];
      glm::vec3 c;
      r += hemisphere(
          tracer, o, n, ng, s, env.seed, 0, i,
          [&](const glm::vec3& w) {
            const float cn = glm::dot(n, w);
            return E(w) * (brdf_cos(p, n, v, w) / cn);
          },
          c);
      rgb[3 * i] += c.x, rgb[3 * i + 1] += c.y, rgb[3 * i + 2] += c.z;
    }
    rays[b / kBlock] = r;
  });
  for (uint64_t r : rays) st.rays += r;

  // Bounces of the sky (the sun's came with Baker::render).
  if (const IndirectLight* gi = baker.indirect()) {
    const size_t C = gi->cache_size();
    const int cs = side_of(std::max(16, env.samples / 4));
    st.cache_samples = cs * cs;
    std::vector<float> b0(C * 3, 0.0f);
    std::vector<uint64_t> crays((C + kBlock - 1) / kBlock, 0);
    parallel_blocks(C, kBlock, [&](size_t b, size_t e) {
      uint64_t r = 0;
      for (size_t i = b; i < e; ++i) {
        const IndirectLight::CachePoint cp = gi->cache_point(i);
        glm::vec3 c;
        r += hemisphere(
            tracer, cp.origin, cp.n, cp.ng, cs, env.seed, 1, i,
            [&](const glm::vec3& w) { return E(w); }, c);
        const glm::vec3 v = cp.rho * c;
        b0[3 * i] = v.x, b0[3 * i + 1] = v.y, b0[3 * i + 2] = v.z;
      }
      crays[b / kBlock] = r;
    });
    for (uint64_t r : crays) st.rays += r;
    const RgbVector g = gi->gather_cache(b0);
    parallel_blocks(d.count, 1024,
                    [&](size_t b, size_t e) { gi->add_range(g, b, e, rgb + 3 * b); });
  }
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return st;
}

std::string heldout_env_name(size_t i) {
  return fmt::format("heldout/env-{:04d}.exr", i);
}

std::string heldout_sky_name(size_t i) {
  return fmt::format("heldout/env-{:04d}.sky.exr", i);
}

json bake_environments(const Baker& baker, const std::vector<EnvLight>& envs,
                       const std::string& out_dir, const json& base_meta,
                       const std::string& compression, uint64_t* rays) {
  json out = json::array();
  const PrimaryData& d = baker.primary();
  auto path = [&](const std::string& rel) { return path_join(out_dir, rel); };
  WriteOptions wo;
  wo.type = PixelType::Float;
  wo.compression = compression;
  wo.attributes = {{"DateTime", ""}};  // same inputs, same bytes
  for (size_t i = 0; i < envs.size(); ++i) {
    const EnvLight& e = envs[i];
    Image img(d.pano.width, d.pano.height, {"R", "G", "B"});
    const EnvRenderStats st = render_env(baker, e, img.data.data());
    if (rays) *rays += st.rays;
    const json lj = env_light_to_json(e);
    img.meta = base_meta;
    img.meta["content"] = "ground truth under held-out environment (emissive excluded)";
    img.meta["light"] = lj;
    img.meta["light"]["heldout_env_index"] = i;
    img.meta["env_render"] = {{"samples", st.samples},
                              {"cache_samples", st.cache_samples},
                              {"method",
                               "stratified cosine-weighted hemisphere + sun as a "
                               "directional light (bake_env.hpp)"}};
    write_image(path(heldout_env_name(i)), img, wo);
    json j = {{"index", i}, {"light", lj}, {"file", heldout_env_name(i)}};
    if (e.kind == EnvKind::Sky) {
      const PreethamSky sky(e.sun, e.turbidity, e.intensity);
      Image si = sky_equirect(sky, kHeldoutSkyWidth, true);
      si.meta["provenance"] = base_meta.value("provenance", json());
      si.meta["conventions"] = base_meta.value("conventions", json());
      si.meta["bake_hash"] = base_meta.value("bake_hash", json());
      write_image(path(heldout_sky_name(i)), si, wo);
      j["env"] = heldout_sky_name(i);
      j["env_intensity"] = 1.0;
      j["env_hash"] = hash_file(path(heldout_sky_name(i)));
    } else {
      j["env"] = fs::absolute(e.path).string();
      j["env_intensity"] = e.intensity;
      j["env_hash"] = e.hash;
    }
    j["samples"] = st.samples;
    j["cache_samples"] = st.cache_samples;
    j["rays"] = st.rays;
    out.push_back(j);
  }
  return out;
}

}  // namespace pano
