// The floor of a bake: held-out directional lights relit from the grid samples of its tile
// store or of a replay of the bake (floor.hpp).
#include "panorelight/report/floor.hpp"

#include <fmt/format.h>
#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "panorelight/bake/bake_replay.hpp"
#include "panorelight/bake/heldout_info.hpp"
#include "panorelight/bake/manifest.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/core/parallel.hpp"

namespace fs = std::filesystem;

namespace pano {

namespace {

nlohmann::ordered_json num_json(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

}  // namespace

std::vector<Image> relight_floor(const LightGrid& grid, int width, int height,
                                 const GridLightImages& source, const std::vector<Light>& lights,
                                 const std::vector<float>& emissive, const std::string& what) {
  const size_t np = size_t(width) * size_t(height);
  if (!emissive.empty() && emissive.size() != np * 3)
    throw_input(what, "emissive: {} values, the grid samples are {}x{}", emissive.size(), width,
                height);
  const GridInterpolator gi(grid);
  // Per light: its taps, each weight times colour·intensity per channel; `slot` is the tap's
  // grid light among the images the source gives (distinct indices, ascending).
  struct Tap {
    uint32_t index, slot;
    float w[3];
  };
  std::vector<std::vector<Tap>> taps(lights.size());
  std::vector<uint32_t> needed;
  for (size_t i = 0; i < lights.size(); ++i) {
    if (lights[i].type != LightType::Directional)
      throw_usage("the floor relights directional lights only (light {})", i);
    const GridTaps t = gi.taps(lights[i].direction);
    for (int k = 0; k < 4; ++k) {
      if (t.weight[k] == 0.0f) continue;
      Tap tp{t.index[k], 0, {}};
      for (int c = 0; c < 3; ++c)
        tp.w[c] = float(double(t.weight[k]) * lights[i].color[c] * lights[i].intensity);
      taps[i].push_back(tp);
      needed.push_back(t.index[k]);
    }
  }
  std::sort(needed.begin(), needed.end());
  needed.erase(std::unique(needed.begin(), needed.end()), needed.end());
  for (auto& ts : taps)
    for (Tap& tp : ts)
      tp.slot = uint32_t(std::lower_bound(needed.begin(), needed.end(), tp.index) - needed.begin());
  std::vector<Image> out;
  for (size_t i = 0; i < lights.size(); ++i)
    out.emplace_back(width, height, std::vector<std::string>{"R", "G", "B"});
  if (lights.empty()) return out;
  const std::vector<std::vector<uint16_t>> img = source(needed);
  if (img.size() != needed.size())
    throw_input(what, "{} grid light images for {} grid lights", img.size(), needed.size());
  for (const auto& im : img)
    if (im.size() != np * 3)
      throw_input(what, "a grid light image of {} values, the grid samples are {}x{}", im.size(),
                  width, height);
  parallel_blocks(np, 4096, [&](size_t b, size_t e) {
    for (size_t p = b; p < e; ++p)
      for (size_t i = 0; i < lights.size(); ++i) {
        float acc[3] = {0, 0, 0};
        for (const Tap& tp : taps[i])
          for (int c = 0; c < 3; ++c) acc[c] += tp.w[c] * _cvtsh_ss(img[tp.slot][p * 3 + c]);
        float* o = &out[i].data[p * 3];
        for (int c = 0; c < 3; ++c) o[c] = acc[c] + (emissive.empty() ? 0.0f : emissive[p * 3 + c]);
      }
  });
  return out;
}

GridLightImages tile_store_images(const TileStoreReader& tiles) {
  return [&tiles](const std::vector<uint32_t>& indices) {
    const TileLayout& L = tiles.layout();
    const size_t nl = L.lights;
    for (uint32_t j : indices)
      if (j >= nl) throw_input(tiles.dir(), "tile store: grid light {} of {}", j, nl);
    std::vector<std::vector<uint16_t>> img(indices.size());
    for (auto& im : img) im.resize(size_t(L.width) * size_t(L.height) * 3);
    if (indices.empty()) return img;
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
            for (size_t s = 0; s < indices.size(); ++s)
              for (int c = 0; c < 3; ++c) img[s][p * 3 + c] = px[size_t(indices[s]) * 3 + c];
          }
      }
    });
    return img;
  };
}

GridLightImages replay_images(const BakeReplay& replay) {
  return [&replay](const std::vector<uint32_t>& indices) {
    const PanoramaSpec& P = replay.manifest.pano;
    const size_t n = size_t(P.width) * size_t(P.height) * 3;
    std::vector<std::vector<uint16_t>> img(indices.size());
    std::vector<float> rgb(n);
    // One light at a time (each render is parallel over fixed pixel blocks: the same bytes at
    // any thread count), rounded to half as ref/NNNN.exr and the tile store hold it.
    for (size_t s = 0; s < indices.size(); ++s) {
      if (indices[s] >= replay.manifest.grid.size())
        throw_input(replay.bake_dir, "grid light {} of {}", indices[s],
                    replay.manifest.grid.size());
      replay.render_grid_light(indices[s], rgb.data());
      img[s].resize(n);
      floats_to_half(rgb.data(), img[s].data(), n);
    }
    return img;
  };
}

std::vector<Image> relight_floor(const TileStoreReader& tiles, const std::vector<Light>& lights,
                                 const std::vector<float>& emissive) {
  const TileLayout& L = tiles.layout();
  const LightGrid& grid = tiles.bake().grid;
  if (grid.size() != L.lights)
    throw_input(tiles.dir(), "tile store: {} lights, its grid {} has {}", L.lights, grid.spec(),
                grid.size());
  return relight_floor(grid, L.width, L.height, tile_store_images(tiles), lights, emissive,
                       tiles.dir());
}

std::vector<Image> relight_floor(const BakeReplay& replay, const std::vector<Light>& lights,
                                 const std::vector<float>& emissive) {
  const BakeManifest& m = replay.manifest;
  return relight_floor(m.grid, m.pano.width, m.pano.height, replay_images(replay), lights, emissive,
                       replay.bake_dir);
}

namespace {

// The held-out directional lights of f.bake_dir (their heldout.json indices into f.heldout);
// empty when the bake has none.
std::vector<Light> heldout_directional(FloorEval& f) {
  const std::string hj_path = path_join(f.bake_dir, "heldout/heldout.json");
  if (!fs::exists(hj_path)) return {};
  const HeldoutInfo info = read_heldout_info(path_join(f.bake_dir, "heldout"));
  const std::vector<Light>& all = info.lights;
  std::vector<Light> dir;
  // A sun path's frames (heldout.json "case": "sun-path", math/sun_path.hpp) are left out, as
  // they are of the report's directional means (report.hpp).
  auto day_frame = [&](size_t i) {
    return i < info.light_entries.size() && info.light_entries[i].is_object() &&
           info.light_entries[i].value("case", std::string()) == "sun-path";
  };
  for (size_t i = 0; i < all.size(); ++i)
    if (all[i].type == LightType::Directional && !day_frame(i)) {
      f.heldout.push_back(i);
      dir.push_back(all[i]);
    }
  return dir;
}

// The floor's images of `dir` (relight(emissive)) against the held-out truth of f.bake_dir
// over its hit pixels; `what` names the grid samples' size in messages ("the tiles").
void compare_floor(FloorEval& f, const std::vector<Light>& dir, int width, int height,
                   const std::string& what,
                   const std::function<std::vector<Image>(const std::vector<float>&)>& relight,
                   bool keep_images) {
  const std::string pts_path = path_join(f.bake_dir, "points.exr");
  const Image points = read_image(pts_path);
  if (points.width != width || points.height != height)
    throw_input(pts_path, "size {}x{}, {} are {}x{}", points.width, points.height, what, width,
                height);
  const PixelMask mask = hit_mask(points, pts_path);
  std::vector<float> emissive;
  const std::string em_path = path_join(f.bake_dir, "emissive.exr");
  if (fs::exists(em_path)) emissive = read_emissive(em_path, width, height);
  std::vector<Image> imgs = relight(emissive);

  double s_srgb = 0, s_psnr = 0, s_rel = 0, s_rmse = 0, s_ssim = 0;
  int n = 0;
  for (size_t k = 0; k < dir.size(); ++k) {
    const std::string tp = path_join(f.bake_dir, heldout_name(f.heldout[k]));
    const Image truth = read_image(tp);
    if (truth.width != width || truth.height != height || truth.nch() < 3)
      throw_input(tp, "size {}x{} ({} channels), {} are {}x{}", truth.width, truth.height,
                  truth.nch(), what, width, height);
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
}

}  // namespace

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
  const std::vector<Light> dir = heldout_directional(f);
  if (dir.empty()) return f;
  const TileLayout& L = tiles.layout();
  compare_floor(
      f, dir, L.width, L.height, "the tiles",
      [&](const std::vector<float>& em) { return relight_floor(tiles, dir, em); }, keep_images);
  return f;
}

FloorEval evaluate_floor_replay(const std::string& bake_dir, bool keep_images) {
  const BakeManifest m = read_manifest(bake_dir);
  FloorEval f;
  f.source = "replay";
  f.bake_dir = bake_dir;
  f.spec = m.grid.spec();
  f.grid_lights = m.grid.size();
  const std::vector<Light> dir = heldout_directional(f);
  if (dir.empty()) return f;
  const BakeReplay replay = replay_bake(bake_dir);
  compare_floor(
      f, dir, m.pano.width, m.pano.height, "the bake's panoramas",
      [&](const std::vector<float>& em) { return relight_floor(replay, dir, em); }, keep_images);
  return f;
}

nlohmann::ordered_json floor_to_json(const FloorEval& f) {
  nlohmann::ordered_json j;
  j["spec"] = f.spec;
  j["grid_lights"] = f.grid_lights;
  j["source"] = f.source;
  j["tiles"] =
      f.tiles_dir.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(f.tiles_dir);
  j["bake"] = f.bake_dir;
  j["rule"] =
      "held-out directional lights relit from the grid samples (the tile store's, or the bake's "
      "grid lights rendered again and rounded to half when it has no tile store), interpolated "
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
