// A CPCA model's functions as OpenEXR cube-maps (pack/cpca_cube.hpp).
#include "panorelight/pack/cpca_cube.hpp"

#include <fmt/format.h>

#include <glm/geometric.hpp>

#include <filesystem>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/math/cubemap.hpp"
#include "panorelight/math/grid_interp.hpp"

namespace pano {
namespace {

using json = nlohmann::ordered_json;

// The interpolation taps of every texel of an s x 6s cube-map, shared by all clusters.
std::vector<GridTaps> texel_taps(const LightGrid& grid, int s) {
  const GridInterpolator gi(grid);
  std::vector<GridTaps> taps(size_t(s) * 6 * size_t(s));
  parallel_blocks(size_t(6 * s), 1, [&](size_t y0, size_t y1) {
    for (size_t y = y0; y < y1; ++y)
      for (int x = 0; x < s; ++x)
        taps[y * size_t(s) + size_t(x)] =
            gi.taps(glm::normalize(exr_cube_pixel_direction(s, x, int(y))));
  });
  return taps;
}

Image cube_of(const CpcaModel& m, uint32_t c, int s, const std::vector<GridTaps>& taps) {
  const int F = m.functions();
  std::vector<std::string> ch;
  for (int j = 0; j < F; ++j) ch.push_back(fmt::format("B{}", j));
  Image img(s, 6 * s, ch);
  for (size_t p = 0; p < taps.size(); ++p) {
    float* out = &img.data[p * size_t(F)];
    for (int j = 0; j < F; ++j) out[j] = 0.0f;
    for (int k = 0; k < 4; ++k) {
      if (taps[p].weight[k] == 0.0f) continue;
      const float* f = m.function_row(c, taps[p].index[k]);
      for (int j = 0; j < F; ++j) out[j] += taps[p].weight[k] * f[j];
    }
  }
  return img;
}

json cube_meta(const CpcaModel& m, int s, const std::string& model_dir, const std::string& tool) {
  return json{{"provenance", provenance_json(tool)},
              {"conventions", conventions_json()},
              {"basis", basis_name(Basis::Cpca)},
              {"model", model_dir},
              {"clusters", m.clusters},
              {"terms", m.terms},
              {"size", s},
              {"grid", m.grid.spec()},
              {"layout",
               "OpenEXR envmap cube: s x 6s, faces +X,-X,+Y,-Y,+Z,-Z top to bottom; texel i at "
               "2i/(s-1)-1 (ImfEnvmap CubeMap::direction); one file per cluster, cNNNN.exr"},
              {"texel",
               "B_j(normalize(CubeMap::direction(face, (a, b)))), interpolated between grid "
               "lights by grid_interp.hpp (bilinear on lat-long grids, planar barycentric on "
               "Fibonacci and Gauss grids)"},
              {"relight",
               "pixel value under a unit white directional light from L = a'(p) (sum_{j<t} "
               "w_j(p) B_j(L) + B_t(L)) with the model's own a', w (cpca.hpp)"}};
}

}  // namespace

Image make_cpca_cube(const CpcaModel& m, uint32_t c, int s) {
  if (s < 2) throw_usage("cube face size must be >= 2");
  if (c >= uint32_t(m.clusters)) throw_usage("cluster {} out of range", c);
  return cube_of(m, c, s, texel_taps(m.grid, s));
}

CpcaCubeInfo write_cpca_cubes(const std::string& model_dir, const std::string& out_dir, int size,
                              const std::string& tool) {
  if (size < 2 || size > 1024) throw_usage("--size {}: must be 2..1024", size);
  const CpcaModel m = load_cpca_model(model_dir);
  const std::string sidecar =
      path_join(model_dir, std::filesystem::exists(path_join(model_dir, "pack.json")) ? "pack.json"
                                                                                      : "fit.json");
  make_dirs(out_dir);
  check_writable_dir(out_dir);
  CpcaCubeInfo info;
  info.size = size;
  info.clusters = m.clusters;
  info.terms = m.terms;
  info.grid = m.grid.spec();
  info.model_dir = model_dir;
  info.model_sidecar_hash = hash_file(sidecar);
  const std::vector<GridTaps> taps = texel_taps(m.grid, size);
  const json meta = cube_meta(m, size, model_dir, tool);
  info.files.resize(size_t(m.clusters));
  parallel_blocks(size_t(m.clusters), 1, [&](size_t c0, size_t c1) {
    for (size_t c = c0; c < c1; ++c) {
      Image img = cube_of(m, uint32_t(c), size, taps);
      img.meta = meta;
      img.meta["cluster"] = c;
      const std::string name = fmt::format("c{:04d}.exr", c);
      const std::string path = path_join(out_dir, name);
      // An empty DateTime keeps OIIO from stamping the wall-clock time (same inputs, same bytes).
      write_image(
          path, img,
          {PixelType::Half, "zip", {{"textureformat", "CubeFace Environment"}, {"DateTime", ""}}});
      info.files[c] = {name, std::filesystem::file_size(path), hash_file(path)};
    }
  });
  json files = json::array();
  for (const auto& f : info.files) {
    info.size_on_disk += f.bytes;
    files.push_back({{"name", f.name}, {"bytes", f.bytes}, {"hash", f.hash}});
  }
  json j = meta;
  j["model_sidecar_hash"] = info.model_sidecar_hash;
  j["files"] = files;
  j["size_on_disk"] = info.size_on_disk;
  write_json_file(path_join(out_dir, "cpca_cubes.json"), j);
  return info;
}

}  // namespace pano
