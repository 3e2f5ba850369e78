// The primary pass and per-light rendering of the bake (bake.hpp, class Baker).
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "panorelight/bake/bake.hpp"
#include "panorelight/bake/ray_origin.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/shade/light_at.hpp"

namespace pano {

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr size_t kBlock = 1024;  // pixels per parallel block (a multiple of 16)
}  // namespace

Baker::Baker(const Scene& scene, const PanoramaSpec& pano, const glm::dvec3& eye) : tracer_(scene) {
  PrimaryData& d = prim_;
  d.pano = pano;
  d.eye = eye;
  d.count = size_t(pano.width) * size_t(pano.height);
  const size_t n = d.count;
  d.hit.assign(n, 0);
  d.depth.assign(n, kInf);
  for (auto* v : {&d.ox, &d.oy, &d.oz, &d.px, &d.py, &d.pz, &d.nx, &d.ny, &d.nz, &d.gx, &d.gy,
                  &d.gz, &d.vx, &d.vy, &d.vz})
    v->assign(n, 0.0f);
  d.brdf.assign(n, BrdfParams{});
  d.albedo.assign(n, glm::vec3(0.0f));
  d.emissive.assign(n, glm::vec3(0.0f));
  const float diag = float(tracer_.diagonal());
  const glm::vec3 e(eye);
  parallel_blocks(n, kBlock, [&](size_t b, size_t end) {
    for (size_t i = b; i < end; ++i) {
      int x = int(i % pano.width), y = int(i / pano.width);
      glm::dvec3 dir = pano.pixel_direction(x, y);
      Hit h = tracer_.intersect(e, glm::vec3(dir));
      if (!h.valid() || !std::isfinite(h.t)) continue;
      glm::vec3 view = -glm::vec3(dir);
      SurfacePoint sp = eval_surface(scene, h, view);
      const RayStart rs = ray_start(eye, dir, h.t, sp.ng, diag);
      d.hit[i] = 1;
      d.depth[i] = h.t;
      d.px[i] = rs.p.x;
      d.py[i] = rs.p.y;
      d.pz[i] = rs.p.z;
      d.ox[i] = rs.o.x;
      d.oy[i] = rs.o.y;
      d.oz[i] = rs.o.z;
      d.nx[i] = sp.n.x;
      d.ny[i] = sp.n.y;
      d.nz[i] = sp.n.z;
      d.gx[i] = sp.ng.x;
      d.gy[i] = sp.ng.y;
      d.gz[i] = sp.ng.z;
      d.vx[i] = view.x;
      d.vy[i] = view.y;
      d.vz[i] = view.z;
      d.brdf[i] = brdf_params(sp);
      d.albedo[i] = sp.base_color;
      d.emissive[i] = sp.emissive;
    }
  });
}

int Baker::make_packet(const Light& light, size_t p0, int n, RayPacket16& pk, float* lx, float* ly,
                       float* lz, float* scale) const {
  const PrimaryData& d = prim_;
  const bool point = light.type == LightType::Point;
  const glm::vec3 ldir(light.direction);
  if (!point && n == 16) {
    // Full packet under a directional light: branch-free over the 16 lanes (vectorised).
    const float lxv = ldir.x, lyv = ldir.y, lzv = ldir.z, s = float(light.intensity);
    int active = 0;
    for (int k = 0; k < 16; ++k) {
      size_t i = p0 + size_t(k);
      float nl = d.nx[i] * lxv + d.ny[i] * lyv + d.nz[i] * lzv;
      float gl = d.gx[i] * lxv + d.gy[i] * lyv + d.gz[i] * lzv;
      bool on = d.hit[i] && nl > 0.0f && gl > 0.0f && s > 0.0f;
      pk.valid[k] = on ? -1 : 0;
      pk.org_x[k] = d.ox[i];
      pk.org_y[k] = d.oy[i];
      pk.org_z[k] = d.oz[i];
      pk.dir_x[k] = lxv;
      pk.dir_y[k] = lyv;
      pk.dir_z[k] = lzv;
      pk.tnear[k] = 0.0f;
      pk.tfar[k] = on ? kInf : 0.0f;
      pk.time[k] = 0.0f;
      pk.mask[k] = 0xFFFFFFFFu;
      pk.id[k] = unsigned(k);
      pk.flags[k] = 0;
      lx[k] = lxv;
      ly[k] = lyv;
      lz[k] = lzv;
      scale[k] = on ? s : 0.0f;
      active += on ? 1 : 0;
    }
    return active;
  }
  int active = 0;
  for (int k = 0; k < 16; ++k) {
    pk.valid[k] = 0;
    pk.org_x[k] = pk.org_y[k] = pk.org_z[k] = 0.0f;
    pk.dir_x[k] = 0.0f;
    pk.dir_y[k] = 1.0f;
    pk.dir_z[k] = 0.0f;
    pk.tnear[k] = 0.0f;
    pk.tfar[k] = 0.0f;
    pk.time[k] = 0.0f;
    pk.mask[k] = 0xFFFFFFFFu;
    pk.id[k] = unsigned(k);
    pk.flags[k] = 0;
    scale[k] = 0.0f;
    lx[k] = ly[k] = lz[k] = 0.0f;
    if (k >= n) continue;
    size_t i = p0 + size_t(k);
    if (!d.hit[i]) continue;
    ExactLight a;
    if (!light_at_exact(light, glm::dvec3(d.px[i], d.py[i], d.pz[i]), a)) continue;
    const glm::vec3 l = a.l;
    const float tfar = point ? float(a.dist * (1.0 - 1e-4)) : kInf, s = a.scale;
    float nl = d.nx[i] * l.x + d.ny[i] * l.y + d.nz[i] * l.z;
    float gl = d.gx[i] * l.x + d.gy[i] * l.y + d.gz[i] * l.z;
    if (!(nl > 0.0f) || !(gl > 0.0f) || !(s > 0.0f)) continue;
    pk.valid[k] = -1;
    pk.org_x[k] = d.ox[i];
    pk.org_y[k] = d.oy[i];
    pk.org_z[k] = d.oz[i];
    pk.dir_x[k] = l.x;
    pk.dir_y[k] = l.y;
    pk.dir_z[k] = l.z;
    pk.tfar[k] = tfar;
    lx[k] = l.x;
    ly[k] = l.y;
    lz[k] = l.z;
    scale[k] = s;
    ++active;
  }
  return active;
}

void Baker::enable_indirect(const Scene& scene, const GiOptions& opt) {
  gi_.reset();
  if (opt.bounces > 0) gi_ = std::make_unique<IndirectLight>(scene, tracer_, prim_, opt);
}

uint64_t Baker::render_range(const Light& light, size_t begin, size_t end, float* rgb,
                             const RgbVector* gathered) const {
  const PrimaryData& d = prim_;
  const glm::vec3 col(light.color);
  uint64_t rays = 0;
  RayPacket16 pk;
  alignas(64) float lx[16], ly[16], lz[16], scale[16];
  if (part_ == RenderPart::Indirect) std::fill(rgb, rgb + 3 * (end - begin), 0.0f);
  for (size_t p0 = begin; p0 < end && part_ != RenderPart::Indirect; p0 += 16) {
    int n = int(std::min<size_t>(16, end - p0));
    int active = make_packet(light, p0, n, pk, lx, ly, lz, scale);
    if (active > 0) {
      tracer_.occluded16(pk);
      rays += uint64_t(active);
    }
    for (int k = 0; k < n; ++k) {
      size_t i = p0 + size_t(k);
      glm::vec3 c(0.0f);
      if (pk.valid[k] && pk.tfar[k] != -kInf) {
        glm::vec3 nn(d.nx[i], d.ny[i], d.nz[i]), v(d.vx[i], d.vy[i], d.vz[i]),
            l(lx[k], ly[k], lz[k]);
        c = brdf_cos(d.brdf[i], nn, v, l) * col * scale[k];
      }
      float* o = rgb + 3 * (i - begin);
      o[0] = c.x;
      o[1] = c.y;
      o[2] = c.z;
    }
  }
  if (gi_ && part_ != RenderPart::Direct) {
    if (!gathered) throw std::logic_error("Baker::render_range: indirect light needs gather()");
    gi_->add_range(*gathered, begin, end, rgb);
  }
  return rays;
}

uint64_t Baker::render(const Light& light, float* rgb) const {
  const size_t n = prim_.count;
  const size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<uint64_t> rays(blocks, 0);
  uint64_t total = 0;
  RgbVector gathered;
  const bool indirect = gi_ && part_ != RenderPart::Direct;
  if (indirect) gathered = gi_->gather(light, &total);
  parallel_blocks(n, kBlock, [&](size_t b, size_t e) {
    rays[b / kBlock] = render_range(light, b, e, rgb + 3 * b, indirect ? &gathered : nullptr);
  });
  for (uint64_t r : rays) total += r;
  return total;
}

void Baker::lit_range(const Light& light, size_t begin, size_t end, uint8_t* lit) const {
  RayPacket16 pk;
  alignas(64) float lx[16], ly[16], lz[16], scale[16];
  for (size_t p0 = begin; p0 < end; p0 += 16) {
    const int n = int(std::min<size_t>(16, end - p0));
    if (make_packet(light, p0, n, pk, lx, ly, lz, scale) > 0) tracer_.occluded16(pk);
    for (int k = 0; k < n; ++k)
      lit[p0 - begin + size_t(k)] = pk.valid[k] && pk.tfar[k] != -kInf ? 1 : 0;
  }
}

std::vector<RayPacket16> Baker::shadow_packets(const Light& light) const {
  std::vector<RayPacket16> out;
  alignas(64) float lx[16], ly[16], lz[16], scale[16];
  for (size_t p0 = 0; p0 < prim_.count; p0 += 16) {
    RayPacket16 pk;
    int n = int(std::min<size_t>(16, prim_.count - p0));
    if (make_packet(light, p0, n, pk, lx, ly, lz, scale) > 0) out.push_back(pk);
  }
  return out;
}

}  // namespace pano
