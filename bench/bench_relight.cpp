// pano-bench group "relight": the CPU relight fast path against the memory read bandwidth
// measured in the same run (relight.hpp). Workload: the seed's 1024x256 panorama, k = 16;
// the directional figures stream distinct copies of the maps (>= 512 MiB) so they come from
// memory, not from cache.
//   relight.directional     float maps: bytes of SH maps read per second vs memory.read
//   relight.directional.u8  8-bit maps (scale/bias decode in the kernel): same unit
//   relight.point           frames per second vs the 100 fps goal
#include <fmt/format.h>

#include <glm/geometric.hpp>

#include <random>

#include "bench.hpp"
#include "panorelight/relight/relight.hpp"

namespace pano::bench {
namespace {

ShMaps random_maps(int w, int h, int k) {
  ShMaps m;
  m.width = w, m.height = h, m.k = k;
  m.pano = {Mapping::Cylindrical, w, h};
  m.coeffs.resize(size_t(w) * h * k * 3);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-0.5f, 1.0f);
  for (float& v : m.coeffs) v = u(rng);
  return m;
}

const bool reg = add("relight", [](const Context& c) {
  const int W = 1024, H = 256, k = 16;
  const int reps = c.quick ? 5 : 30;
  ShMaps maps = random_maps(W, H, k);
  BlockedShMaps blocked = block_shmaps(maps);
  BlockedShMapsU8 q8 = quantise_u8(maps);
  // Intersection map: points on a 3 m cylinder around the eye, every pixel a hit.
  PointMap pts;
  {
    Image img(W, H, {"P.X", "P.Y", "P.Z", "A"});
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        glm::dvec3 d = maps.pano.pixel_direction(x, y) * 3.0;
        float* p = img.px(x, y);
        p[0] = float(d.x), p[1] = float(d.y), p[2] = float(d.z), p[3] = 1;
      }
    pts = block_points(img, "bench");
  }
  maps.coeffs.clear();
  Light dir;
  dir.direction = glm::normalize(glm::dvec3(0.3, 0.8, -0.5));
  Light pl;
  pl.type = LightType::Point;
  pl.position = {0.5, 1.0, 0.2};
  std::vector<float> w = directional_weights(dir, k);
  RelightAccum acc(W, H);

  double bw = memory_read_bandwidth(c.threads);
  // Cold: cycle through distinct copies of the maps totalling >= 512 MiB, so every frame
  // streams its maps from memory (a 50 MB panorama alone can sit in a large L3). Hot: one
  // copy relit repeatedly (the interactive case), reported in the note.
  const size_t cold_bytes = c.quick ? (size_t(64) << 20) : (size_t(512) << 20);
  std::vector<BlockedShMaps> fcopies(std::max<size_t>(2, cold_bytes / blocked.bytes() + 1),
                                     blocked);
  std::vector<BlockedShMapsU8> qcopies(std::max<size_t>(2, cold_bytes / q8.bytes() + 1), q8);
  auto per_frame = [&](auto& copies) {
    for (auto& m : copies) relight_weights(m, w.data(), acc);  // warm-up (page faults)
    return time_best(reps / 5 + 1,
                     [&] {
                       for (auto& m : copies) relight_weights(m, w.data(), acc);
                     }) /
           double(copies.size());
  };
  double t_f = per_frame(fcopies), t_8 = per_frame(qcopies);
  double t_f_hot = time_best(reps, [&] { relight_weights(blocked, w.data(), acc); });
  double t_8_hot = time_best(reps, [&] { relight_weights(q8, w.data(), acc); });
  fcopies.clear();
  qcopies.clear();
  relight_point(blocked, pts, pl, acc);
  double t_p = time_best(reps, [&] { relight_point(blocked, pts, pl, acc); });

  const double mb = 1e-6;
  const std::string cold = c.quick ? "from 64 MiB of copies (--quick: may be cached)"
                                   : "from memory (512 MiB of copies)";
  const double bw_fps = bw / double(blocked.bytes());
  std::vector<Figure> figs;
  figs.push_back({"relight.directional", double(blocked.bytes()) / t_f, bw, "bytes/s",
                  fmt::format("1024x256 k=16 float maps {:.1f} MB/frame {}: {:.0f} fps "
                              "(bandwidth-bound {:.0f} fps; hot in cache {:.0f} fps); goal "
                              "ratio >= 0.5",
                              blocked.bytes() * mb, cold, 1.0 / t_f, bw_fps, 1.0 / t_f_hot)});
  figs.push_back({"relight.directional.u8", double(q8.bytes()) / t_8, bw, "bytes/s",
                  fmt::format("1024x256 k=16 u8 maps {:.1f} MB/frame {}: {:.0f} fps "
                              "(hot in cache {:.0f} fps)",
                              q8.bytes() * mb, cold, 1.0 / t_8, 1.0 / t_8_hot)});
  figs.push_back({"relight.point", 1.0 / t_p, 100.0, "frames/s",
                  fmt::format("1024x256 k=16 float maps, inverse-square, hot; limit = the "
                              "100 fps goal (the float directional bandwidth-bound rate is "
                              "{:.0f} fps)",
                              bw_fps)});
  return figs;
});

}  // namespace
}  // namespace pano::bench
