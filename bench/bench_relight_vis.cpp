// pano-bench group "relight.vis": the CPU relight of a vis model (direct_vis.hpp,
// vis_relight.cpp) against the memory read bandwidth measured in the same run. Workload: the
// seed's 1024x256 panorama, the dense grid's model (visibility on latlong:64x128, 8192 bits a
// pixel, half of them set; glossy dielectric pixels), its indirect part a cpca 256x2 model on
// latlong:16x32, random values; hot (one model relit repeatedly).
//   relight.vis.directional  bytes per second moved by a frame vs memory.read: per pixel its
//                            surface as the relighter holds it (vis_relight.cpp VisBlock: 10 of
//                            the 11 cache lines of 8 pixels, 640 bytes, the 11th holding only the
//                            unused BrdfLanes::l), the visibility of the 4 taps from the
//                            light-major planes (4 bytes per 8 pixels), the indirect model's
//                            per-pixel arrays and the accumulator read and written by each part
//   relight.vis.directional.direct  the same without the indirect model
//   relight.vis.point        frames per second of the basis's own point light (the seed's point
//                            model: V and the BRDF at L = S − P per pixel; points on a sphere of
//                            radius 3 around the eye) vs the 100 fps goal
#include <fmt/format.h>

#include <glm/geometric.hpp>

#include <random>

#include "bench.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/fit/direct_vis.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/relight/model.hpp"

namespace pano::bench {
namespace {

DirectVisibility random_vis(int w, int h, const std::string& grid) {
  DirectVisibility d;
  d.width = w, d.height = h;
  d.pano = {Mapping::Cylindrical, w, h};
  d.grid = make_grid(grid);
  const size_t P = d.count();
  d.bytes_per_pixel = (d.grid.size() + 7) / 8;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  d.hit.assign(P, 1);
  d.n.resize(P), d.ng.resize(P), d.v.resize(P), d.brdf.resize(P);
  for (size_t p = 0; p < P; ++p) {
    const glm::vec3 n = glm::normalize(glm::vec3(u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f));
    d.n[p] = d.ng[p] = n;
    d.v[p] = glm::normalize(n + glm::vec3(0.3f * u(rng), 0.3f * u(rng), 0.3f));
    d.brdf[p] = {glm::vec3(u(rng), u(rng), u(rng)), glm::vec3(0.04f), 1.0f, 0.0f,
                 0.05f + 0.5f * u(rng)};
  }
  d.bits.resize(P * d.bytes_per_pixel);
  for (uint8_t& b : d.bits) b = uint8_t(rng());
  return d;
}

const bool reg = add("relight.vis", [](const Context& c) {
  const int W = 1024, H = 256, C = 256, t = 2;
  const int reps = c.quick ? 5 : 30;
  auto model = make_model(random_vis(W, H, "latlong:64x128"), make_model(random_cpca(W, H, C, t)));
  auto direct = make_model(random_vis(W, H, "latlong:64x128"), nullptr);
  Light dir;
  dir.direction = glm::normalize(glm::dvec3(0.3, 0.8, -0.5));
  RelightAccum acc(W, H);
  const double bw = memory_read_bandwidth(c.threads);
  model->add_directional(dir, acc);
  const double t_d = time_best(reps, [&] { model->add_directional(dir, acc); });
  const double t_direct = time_best(reps, [&] { direct->add_directional(dir, acc); });
  PointMap pts;
  {
    Image img(W, H, {"P.X", "P.Y", "P.Z", "A"});
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const glm::dvec3 d = model->pano.pixel_direction(x, y) * 3.0;
        float* p = img.px(x, y);
        p[0] = float(d.x), p[1] = float(d.y), p[2] = float(d.z), p[3] = 1;
      }
    pts = block_points(img, "bench");
  }
  Light pl;
  pl.type = LightType::Point;
  pl.position = {0.5, 1.0, 0.2};
  model->add_point(pts, pl, acc);
  const double t_p = time_best(reps, [&] { model->add_point(pts, pl, acc); });
  const double px = double(W) * H;
  const double direct_bytes = px * (640.0 / 8 + 4.0 / 8), indirect_bytes = px * (4 + 12 + 4.0 * t),
               acc_bytes = px * 12 * 2 * 2;  // both parts read and write the accumulator
  const double frame_bytes = direct_bytes + indirect_bytes + acc_bytes;
  return std::vector<Figure>{
      {"relight.vis.directional", frame_bytes / t_d, bw, "bytes/s",
       fmt::format("1024x256 vis latlong:64x128 (half the bits set) + cpca {}x{} indirect, "
                   "float: direct {:.1f} MB + indirect {:.1f} MB + accumulator {:.1f} MB per "
                   "frame, hot: {:.0f} fps (bandwidth-bound {:.0f} fps); goal ratio >= 0.5",
                   C, t, direct_bytes * 1e-6, indirect_bytes * 1e-6, acc_bytes * 1e-6, 1.0 / t_d,
                   bw / frame_bytes)},
      {"relight.vis.directional.direct", (direct_bytes + acc_bytes / 2) / t_direct, bw, "bytes/s",
       fmt::format("the direct part alone (no indirect model): {:.0f} fps", 1.0 / t_direct)},
      {"relight.vis.point", 1.0 / t_p, 100.0, "frames/s",
       "1024x256 vis latlong:64x128 + cpca indirect, the basis's point light (L = S - P per "
       "pixel), inverse-square, hot; limit = the 100 fps goal"}};
});

}  // namespace
}  // namespace pano::bench
