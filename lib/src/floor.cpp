// The floor of a bake: held-out directional lights relit from the grid samples (floor.hpp).
#include "panorelight/floor.hpp"

#include <fmt/format.h>
#include <immintrin.h>

#include <cmath>
#include <filesystem>

#include "panorelight/error.hpp"
#include "panorelight/fsutil.hpp"
#include "panorelight/manifest.hpp"
#include "panorelight/metadata.hpp"
#include "panorelight/parallel.hpp"

namespace fs = std::filesystem;

namespace pano {

namespace {

nlohmann::ordered_json num_json(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

}  // namespace

std::vector<Image> relight_floor(const TileStoreReader& tiles, const std::vector<Light>& lights,
                                 const std::vector<float>& emissive) {
  const TileLayout& L = tiles.layout();
  const LightGrid& grid = tiles.bake().grid;
  if (grid.size() != L.lights)
    throw_input(tiles.dir(), "tile store: {} lights, its grid {} has {}", L.lights, grid.spec(),
                grid.size());
  const size_t np = size_t(L.width) * size_t(L.height);
  if (!emissive.empty() && emissive.size() != np * 3)
    throw_input(tiles.dir(), "emissive: {} values, the tiles are {}x{}", emissive.size(), L.width,
                L.height);
  const GridInterpolator gi(grid);
  // Per light: its taps, each weight times colour·intensity per channel.
  struct Tap {
    uint32_t index;
    float w[3];
  };
  std::vector<std::vector<Tap>> taps(lights.size());
  for (size_t i = 0; i < lights.size(); ++i) {
    if (lights[i].type != LightType::Directional)
      throw_usage("the floor relights directional lights only (light {})", i);
    const GridTaps t = gi.taps(lights[i].direction);
    for (int k = 0; k < 4; ++k) {
      if (t.weight[k] == 0.0f) continue;
      Tap tp{t.index[k], {}};
      for (int c = 0; c < 3; ++c)
        tp.w[c] = float(double(t.weight[k]) * lights[i].color[c] * lights[i].intensity);
      taps[i].push_back(tp);
    }
  }
  std::vector<Image> out;
  for (size_t i = 0; i < lights.size(); ++i)
    out.emplace_back(L.width, L.height, std::vector<std::string>{"R", "G", "B"});
  const size_t nl = L.lights;
  parallel_blocks(L.tile_count(), 1, [&](size_t b, size_t e) {
    std::vector<uint16_t> raw;
    for (size_t t = b; t < e; ++t) {
      tiles.read_tile_raw(t, raw);
      int x0, y0, w, h;
      L.tile_rect(t, x0, y0, w, h);
      for (int yy = 0; yy < h; ++yy)
        for (int xx = 0; xx < w; ++xx) {
          const uint16_t* px = &raw[(size_t(yy) * w + xx) * nl * 3];
          const size_t p = size_t(y0 + yy) * L.width + (x0 + xx);
          for (size_t i = 0; i < lights.size(); ++i) {
            float acc[3] = {0, 0, 0};
            for (const Tap& tp : taps[i])
              for (int c = 0; c < 3; ++c) acc[c] += tp.w[c] * _cvtsh_ss(px[tp.index * 3 + c]);
            float* o = &out[i].data[p * 3];
            for (int c = 0; c < 3; ++c)
              o[c] = acc[c] + (emissive.empty() ? 0.0f : emissive[p * 3 + c]);
          }
        }
    }
  });
  return out;
}

FloorEval evaluate_floor(const std::string& tiles_dir, const std::string& bake_dir_in,
                         bool keep_images) {
  const TileStoreReader tiles(tiles_dir);
  FloorEval f;
  f.tiles_dir = tiles_dir;
  f.bake_dir = bake_dir_in.empty() ? tiles.bake_dir() : bake_dir_in;
  f.spec = tiles.bake().grid.spec();
  f.grid_lights = tiles.bake().grid.size();
  if (f.bake_dir.empty())
    throw_input(path_join(tiles_dir, "tiles.json"),
                "no bake folder recorded: give the bake folder");
  const BakeManifest m = read_manifest(f.bake_dir);
  if (m.bake_hash != tiles.bake().bake_hash)
    throw_input(path_join(tiles_dir, "tiles.json"), "tiles of bake {}, but {} is bake {}",
                tiles.bake().bake_hash, f.bake_dir, m.bake_hash);
  const std::string hj_path = path_join(f.bake_dir, "heldout/heldout.json");
  if (!fs::exists(hj_path)) return f;
  const nlohmann::ordered_json hj = read_json_file(hj_path);
  std::vector<Light> all;
  if (!(hj.contains("lights") && hj["lights"].is_array() && hj["lights"].empty()))
    all = parse_lights(hj, hj_path);
  std::vector<Light> dir;
  for (size_t i = 0; i < all.size(); ++i)
    if (all[i].type == LightType::Directional) {
      f.heldout.push_back(i);
      dir.push_back(all[i]);
    }
  if (dir.empty()) return f;

  const TileLayout& L = tiles.layout();
  const std::string pts_path = path_join(f.bake_dir, "points.exr");
  const Image points = read_image(pts_path);
  if (points.width != L.width || points.height != L.height)
    throw_input(pts_path, "size {}x{}, the tiles are {}x{}", points.width, points.height, L.width,
                L.height);
  const PixelMask mask = hit_mask(points, pts_path);
  std::vector<float> emissive;
  const std::string em_path = path_join(f.bake_dir, "emissive.exr");
  if (fs::exists(em_path)) {
    const Image e = read_image(em_path);
    if (e.width != L.width || e.height != L.height)
      throw_input(em_path, "size {}x{}, the tiles are {}x{}", e.width, e.height, L.width, L.height);
    const int ci[3] = {e.channel_index("R"), e.channel_index("G"), e.channel_index("B")};
    if (ci[0] < 0 || ci[1] < 0 || ci[2] < 0) throw_input(em_path, "needs channels R G B");
    emissive.resize(e.npixels() * 3);
    for (size_t p = 0; p < e.npixels(); ++p)
      for (int c = 0; c < 3; ++c) emissive[p * 3 + c] = e.data[p * e.nch() + ci[c]];
  }
  std::vector<Image> imgs = relight_floor(tiles, dir, emissive);

  double s_srgb = 0, s_psnr = 0, s_rel = 0, s_rmse = 0, s_ssim = 0;
  int n = 0;
  for (size_t k = 0; k < dir.size(); ++k) {
    const std::string tp = path_join(f.bake_dir, heldout_name(f.heldout[k]));
    const Image truth = read_image(tp);
    if (truth.width != L.width || truth.height != L.height || truth.nch() < 3)
      throw_input(tp, "size {}x{} ({} channels), the tiles are {}x{}", truth.width, truth.height,
                  truth.nch(), L.width, L.height);
    CompareStats s = compare_images(imgs[k], truth, mask, tp);
    f.stats.push_back(s);
    if (!(s.peak > 0)) {
      ++f.black_lights;
      continue;
    }
    ++n;
    s_srgb += s.srgb_psnr;
    s_psnr += s.psnr;
    s_rel += s.rel_rmse;
    s_rmse += s.rmse;
    s_ssim += s.ssim;
  }
  if (n) {
    f.srgb_psnr = s_srgb / n;
    f.psnr = s_psnr / n;
    f.rel_rmse = s_rel / n;
    f.rmse = s_rmse / n;
    f.ssim = s_ssim / n;
  }
  if (keep_images) f.images = std::move(imgs);
  return f;
}

nlohmann::ordered_json floor_to_json(const FloorEval& f) {
  nlohmann::ordered_json j;
  j["spec"] = f.spec;
  j["grid_lights"] = f.grid_lights;
  j["tiles"] = f.tiles_dir;
  j["bake"] = f.bake_dir;
  j["rule"] =
      "held-out directional lights relit from the tile store's grid samples, interpolated "
      "between neighbouring grid lights (grid_interp.hpp: bilinear in theta, phi on lat-long "
      "grids, planar barycentric on the convex hull of Fibonacci/Gauss grids), + emissive; "
      "compared with the held-out truth over hit pixels (metrics.hpp); means over the "
      "directional lights with a non-black truth";
  j["directional_lights"] = f.heldout.size();
  j["black_lights"] = f.black_lights;
  j["mean"] = {{"srgb_psnr", num_json(f.srgb_psnr)},
               {"psnr", num_json(f.psnr)},
               {"rel_rmse", num_json(f.rel_rmse)},
               {"rmse", num_json(f.rmse)},
               {"ssim", num_json(f.ssim)}};
  nlohmann::ordered_json ls = nlohmann::ordered_json::array();
  for (size_t k = 0; k < f.stats.size(); ++k) {
    const CompareStats& s = f.stats[k];
    ls.push_back({{"heldout", f.heldout[k]},
                  {"srgb_psnr", num_json(s.srgb_psnr)},
                  {"psnr", num_json(s.psnr)},
                  {"rel_rmse", num_json(s.rel_rmse)},
                  {"rmse", num_json(s.rmse)},
                  {"ssim", num_json(s.ssim)},
                  {"peak", s.peak}});
  }
  j["lights"] = ls;
  return j;
}

}  // namespace pano
