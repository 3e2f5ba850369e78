// Synthetic bakes for the rebin / fit tests: a manifest written with write_manifest and
// ref/NNNN.exr half RGB images whose values a function gives, plus emissive.exr and points.exr.
#pragma once
#include <filesystem>
#include <functional>
#include <string>

#include "panorelight/bake/manifest.hpp"
#include "panorelight/io/image.hpp"

namespace pano::test {

// value(x, y, light j, channel c)
using BakeFn = std::function<float(int, int, size_t, int)>;

inline BakeManifest write_synthetic_bake(const std::string& dir, int w, int h,
                                         const std::string& grid, const BakeFn& value,
                                         const std::string& tag = "synthetic") {
  std::filesystem::create_directories(std::filesystem::path(dir) / "ref");
  BakeManifest m;
  m.scene_file = "synthetic.gltf";
  m.scene_hash = "0123456789abcdef";
  m.eye = glm::dvec3(0.0, 1.0, 0.0);
  m.camera = "";
  m.pano.mapping = Mapping::Cylindrical;
  m.pano.width = w;
  m.pano.height = h;
  m.grid = make_grid(grid);
  m.params = {{"synthetic", tag}};
  m.bake_hash = compute_bake_hash(m);
  for (size_t j = 0; j < m.grid.size(); ++j) {
    Image img(w, h, {"R", "G", "B"});
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 3; ++c) img.px(x, y)[c] = value(x, y, j, c);
    img.meta["bake_hash"] = m.bake_hash;
    write_image((std::filesystem::path(dir) / ref_name(j)).string(), img);
  }
  Image em(w, h, {"R", "G", "B"});
  for (size_t i = 0; i < em.data.size(); ++i) em.data[i] = float(i % 7) * 0.125f;
  em.meta["bake_hash"] = m.bake_hash;
  write_image((std::filesystem::path(dir) / "emissive.exr").string(), em);
  Image pts(w, h, {"P.X", "P.Y", "P.Z", "A"});
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = pts.px(x, y);
      p[0] = float(x);
      p[1] = float(y);
      p[2] = 1.0f;
      p[3] = 1.0f;
    }
  pts.meta["bake_hash"] = m.bake_hash;
  write_image((std::filesystem::path(dir) / "points.exr").string(), pts,
              WriteOptions{PixelType::Float});
  write_manifest(dir, m, "test");
  return m;
}

// Values exactly representable in half: multiples of 1/16 below 4.
inline float exact_half_value(int x, int y, size_t j, int c) {
  return float((x * 7 + y * 3 + int(j) * 5 + c * 11) % 64) / 16.0f;
}

}  // namespace pano::test
