// pano-bench group "relight.cpca": the CPU relight of a clustered-PCA model (cpca.hpp,
// cpca_relight.cpp) against the memory read bandwidth measured in the same run. Workload: the
// seed's 1024x256 panorama, the Makefile's default model (768 clusters x 2 terms on
// latlong:16x32), random values; hot (one model relit repeatedly, the interactive case).
//   relight.cpca.directional  bytes per second moved by a frame (the model's per-pixel
//                             arrays read + the accumulator read and written) vs memory.read
//   relight.cpca.point        frames per second vs the 100 fps goal
#include <fmt/format.h>

#include <glm/geometric.hpp>

#include <random>

#include "bench.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/relight/model.hpp"

namespace pano::bench {

CpcaModel random_cpca(int w, int h, int clusters, int terms) {
  CpcaModel m;
  m.width = w, m.height = h, m.clusters = clusters, m.terms = terms;
  m.grid = make_grid("latlong:16x32");
  m.pano = {Mapping::Cylindrical, w, h};
  const size_t P = m.npixels();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  m.cluster.resize(P);
  for (size_t p = 0; p < P; ++p) m.cluster[p] = uint32_t(rng() % uint32_t(clusters));
  m.colour.resize(P * 3);
  for (float& v : m.colour) v = u(rng);
  m.coeffs.resize(P * size_t(terms));
  for (float& v : m.coeffs) v = u(rng);
  m.basis.resize(size_t(clusters) * m.grid.size() * size_t(terms + 1));
  for (float& v : m.basis) v = u(rng) - 0.3f;
  m.emissive.assign(P * 3, 0.0f);
  m.source = "fit";
  return m;
}

namespace {

const bool reg = add("relight.cpca", [](const Context& c) {
  const int W = 1024, H = 256, C = 768, t = 2;
  const int reps = c.quick ? 5 : 30;
  auto model = make_model(random_cpca(W, H, C, t));
  PointMap pts;
  {
    Image img(W, H, {"P.X", "P.Y", "P.Z", "A"});
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        glm::dvec3 d = model->pano.pixel_direction(x, y) * 3.0;
        float* p = img.px(x, y);
        p[0] = float(d.x), p[1] = float(d.y), p[2] = float(d.z), p[3] = 1;
      }
    pts = block_points(img, "bench");
  }
  Light dir;
  dir.direction = glm::normalize(glm::dvec3(0.3, 0.8, -0.5));
  Light pl;
  pl.type = LightType::Point;
  pl.position = {0.5, 1.0, 0.2};
  RelightAccum acc(W, H);
  double bw = memory_read_bandwidth(c.threads);
  model->add_directional(dir, acc);
  const double t_d = time_best(reps, [&] { model->add_directional(dir, acc); });
  model->add_point(pts, pl, acc);
  const double t_p = time_best(reps, [&] { model->add_point(pts, pl, acc); });
  const double px = double(W) * H;
  const double model_bytes = px * (4 + 12 + 4.0 * t), acc_bytes = px * 12 * 2;
  const double frame_bytes = model_bytes + acc_bytes;
  std::vector<Figure> figs;
  figs.push_back(
      {"relight.cpca.directional", frame_bytes / t_d, bw, "bytes/s",
       fmt::format("1024x256 cpca {}x{} float model {:.1f} MB + accumulator r/w "
                   "{:.1f} MB per frame, hot: {:.0f} fps (bandwidth-bound {:.0f} "
                   "fps); goal ratio >= 0.5",
                   C, t, model_bytes * 1e-6, acc_bytes * 1e-6, 1.0 / t_d, bw / frame_bytes)});
  figs.push_back({"relight.cpca.point", 1.0 / t_p, 100.0, "frames/s",
                  fmt::format("1024x256 cpca {}x{} float model, inverse-square, hot; limit = the "
                              "100 fps goal",
                              C, t)});
  return figs;
});

}  // namespace
}  // namespace pano::bench
