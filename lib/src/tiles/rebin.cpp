// Rebinning ref panoramas into the tile store, band by band (rebin.hpp); pixel tiles and
// mosaics for inspection.
#include "panorelight/tiles/rebin.hpp"

#include <OpenImageIO/imageio.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "../io/image_oiio.hpp"
#include "panorelight/bake/manifest.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/memlimit.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/core/progress.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/tiles/tiles.hpp"

namespace fs = std::filesystem;

namespace pano {

uint64_t rebin_working_set(int width, int tile_w, int tile_h, size_t lights, int threads) {
  uint64_t band = uint64_t(width) * uint64_t(tile_h) * lights * 6;
  uint64_t tile = uint64_t(tile_w) * uint64_t(tile_h) * lights * 6;
  // + per thread: one tile buffer, and an open EXR reader's decode buffers (slack 4 MiB).
  return band + uint64_t(std::max(threads, 1)) * (tile + (4ull << 20)) + (32ull << 20);
}

namespace {

std::string ref_path(const std::string& bake_dir, size_t i) {
  return path_join(bake_dir, ref_name(i));
}

std::unique_ptr<OIIO::ImageInput> open_ref(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw_input(path, "missing reference image");
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw_input(path, "cannot read image: {}", OIIO::geterror());
  return in;
}

void check_ref(const std::string& path, const BakeManifest& m) {
  if (std::error_code ec; fs::exists(path, ec)) oiio::check_exr_header(path);
  auto in = open_ref(path);
  const OIIO::ImageSpec& s = in->spec();
  if (s.width != m.pano.width || s.height != m.pano.height)
    throw_input(path, "size {}x{}, the manifest says {}x{}", s.width, s.height, m.pano.width,
                m.pano.height);
  if (s.nchannels != 3 || s.channel_name(0) != "R" || s.channel_name(1) != "G" ||
      s.channel_name(2) != "B")
    throw_input(path, "channels must be exactly R G B");
  std::string h = s.get_string_attribute("pano:bake_hash");
  if (h.size() >= 2 && h.front() == '"' && h.back() == '"') h = h.substr(1, h.size() - 2);
  if (h != m.bake_hash)
    throw_input(path, "pano:bake_hash '{}' is not the manifest's bake_hash {}", h, m.bake_hash);
  in->close();
}

}  // namespace

RebinStats rebin(const std::string& bake_dir, const std::string& tiles_dir, const RebinOptions& o,
                 const std::string& tool, Progress* progress) {
  auto t0 = std::chrono::steady_clock::now();
  BakeManifest m = read_manifest(bake_dir);
  const std::string manifest_path = path_join(bake_dir, "manifest.json");
  if (!m.has_ref) throw_input(manifest_path, "this bake has no ref/ images (a fused --tiles bake)");
  TileLayout L;
  L.width = m.pano.width;
  L.height = m.pano.height;
  L.tile_w = std::min(o.tile_w, L.width);
  L.tile_h = std::min(o.tile_h, L.height);
  L.lights = m.grid.size();
  const size_t N = L.lights;
  const int threads = thread_count();
  RebinStats st;
  st.lights = N;
  st.bands = size_t(L.tiles_y());
  st.band_bytes = uint64_t(L.width) * uint64_t(L.tile_h) * N * 6;
  st.working_set = rebin_working_set(L.width, L.tile_w, L.tile_h, N, threads);
  if (st.working_set > o.memory)
    throw_usage(
        "estimated working set {} bytes ({} MiB: one band of {} lights, {}x{} pixels, {} "
        "threads) exceeds --max-memory {} bytes",
        st.working_set, (st.working_set + 1048575) >> 20, N, L.width, L.tile_h, threads, o.memory);

  // Every ref image checked before anything is written.
  parallel_blocks(N, 16, [&](size_t lo, size_t hi) {
    for (size_t i = lo; i < hi; ++i) check_ref(ref_path(bake_dir, i), m);
  });

  TileStoreWriter writer(tiles_dir, L, m, tool);
  writer.set_bake_dir(bake_dir);
  writer.set_params({{"tile", fmt::format("{}x{}", L.tile_w, L.tile_h)},
                     {"memory", o.memory},
                     {"bake", bake_dir}});
  std::vector<uint16_t> band(size_t(st.band_bytes / 2));
  if (progress) progress->set_total(st.bands, "rebin");
  const size_t W = size_t(L.width);
  for (int ty = 0; ty < L.tiles_y(); ++ty) {
    const int y0 = ty * L.tile_h, rows = std::min(L.tile_h, L.height - y0);
    const size_t per_light = W * size_t(rows) * 3;
    parallel_blocks(N, 4, [&](size_t lo, size_t hi) {
      for (size_t i = lo; i < hi; ++i) {
        std::string path = ref_path(bake_dir, i);
        auto in = open_ref(path);
        if (!in->read_scanlines(0, 0, y0, y0 + rows, 0, 0, 3, OIIO::TypeHalf,
                                band.data() + i * per_light))
          throw_input(path, "corrupt image: {}", in->geterror());
        in->close();
      }
    });
    parallel_blocks(size_t(L.tiles_x()), 1, [&](size_t lo, size_t hi) {
      thread_local std::vector<uint16_t> tile;
      for (size_t tx = lo; tx < hi; ++tx) {
        size_t t = size_t(ty) * size_t(L.tiles_x()) + tx;
        int x0, yy0, tw, th;
        L.tile_rect(t, x0, yy0, tw, th);
        tile.resize(size_t(tw) * size_t(th) * N * 3);
        uint16_t* out = tile.data();
        for (int dy = 0; dy < th; ++dy)
          for (int dx = 0; dx < tw; ++dx) {
            const uint16_t* src = band.data() + (size_t(dy) * W + size_t(x0 + dx)) * 3;
            for (size_t i = 0; i < N; ++i, out += 3) {
              const uint16_t* s = src + i * per_light;
              out[0] = s[0];
              out[1] = s[1];
              out[2] = s[2];
            }
          }
        writer.write_tile_raw(t, tile.data());
      }
    });
    if (progress) progress->advance();
  }
  writer.commit();
  if (progress) progress->finish();
  st.bytes_written = L.total_bytes();
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  st.peak_rss = peak_rss_bytes();
  return st;
}

// ---- one pixel's tile ------------------------------------------------------------------------

std::vector<float> pixel_tile(const std::string& dir, int x, int y, LightGrid& grid) {
  std::error_code ec;
  if (fs::exists(fs::path(dir) / "tiles.json", ec)) {
    TileStoreReader r(dir);
    const TileLayout& L = r.layout();
    if (x < 0 || y < 0 || x >= L.width || y >= L.height)
      throw_input(dir, "pixel {},{} outside the {}x{} panorama", x, y, L.width, L.height);
    grid = r.bake().grid;
    size_t t = size_t(y / L.tile_h) * size_t(L.tiles_x()) + size_t(x / L.tile_w);
    int x0, y0, tw, th;
    L.tile_rect(t, x0, y0, tw, th);
    std::vector<float> all;
    r.read_tile(t, all);
    size_t p = size_t(y - y0) * size_t(tw) + size_t(x - x0);
    return std::vector<float>(all.begin() + std::ptrdiff_t(p * L.lights * 3),
                              all.begin() + std::ptrdiff_t((p + 1) * L.lights * 3));
  }
  BakeManifest m = read_manifest(dir);
  if (x < 0 || y < 0 || x >= m.pano.width || y >= m.pano.height)
    throw_input(dir, "pixel {},{} outside the {}x{} panorama", x, y, m.pano.width, m.pano.height);
  grid = m.grid;
  std::vector<float> v(grid.size() * 3), row(size_t(m.pano.width) * 3);
  for (size_t i = 0; i < grid.size(); ++i) {
    std::string path = ref_path(dir, i);
    check_ref(path, m);
    auto in = open_ref(path);
    if (!in->read_scanline(y, 0, OIIO::TypeFloat, row.data()))
      throw_input(path, "corrupt image: {}", in->geterror());
    for (int c = 0; c < 3; ++c) v[i * 3 + size_t(c)] = row[size_t(x) * 3 + size_t(c)];
  }
  return v;
}

std::string write_mosaic(const std::string& dir, int x, int y, const std::string& out,
                         const std::string& tool) {
  LightGrid g;
  std::vector<float> v = pixel_tile(dir, x, y, g);
  Image img;
  if (g.kind == GridKind::Fibonacci) {
    const int S = 64;
    img = Image(2 * S, S, {"R", "G", "B"});
    const double pi = std::numbers::pi;
    for (int py = 0; py < S; ++py)
      for (int px = 0; px < 2 * S; ++px) {
        double th = (py + 0.5) * pi / S, ph = (px + 0.5) * pi / S;
        glm::dvec3 d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
        size_t best = 0;
        double bd = -2;
        for (size_t i = 0; i < g.size(); ++i) {
          double dd = d.x * g.dirs[i].x + d.y * g.dirs[i].y + d.z * g.dirs[i].z;
          if (dd > bd) bd = dd, best = i;
        }
        for (int c = 0; c < 3; ++c) img.px(px, py)[c] = v[best * 3 + size_t(c)];
      }
  } else {
    img = Image(g.n_phi, g.n_theta, {"R", "G", "B"});
    for (int j = 0; j < g.n_theta; ++j)
      for (int i = 0; i < g.n_phi; ++i)
        for (int c = 0; c < 3; ++c)
          img.px(i, j)[c] = v[(size_t(j) * size_t(g.n_phi) + size_t(i)) * 3 + size_t(c)];
  }
  img.meta["provenance"] = provenance_json(tool);
  img.meta["mosaic"] = {{"pixel", {x, y}},
                        {"grid", g.spec()},
                        {"source", dir},
                        {"layout", g.kind == GridKind::Fibonacci
                                       ? "equirect splat: theta = acos z rows, phi = atan2(y,x) "
                                         "columns from 0, nearest grid light"
                                       : "rows = theta rings from +Z, columns = phi samples"}};
  img.meta["conventions"] = conventions_json();
  std::string path = out;
  std::string ext = fs::path(out).extension().string();
  if (ext != ".exr") {
    make_dirs(out);
    path = path_join(out, fmt::format("mosaic_{}_{}.exr", x, y));
  }
  write_image(path, img, WriteOptions{PixelType::Float, "zip", {{"DateTime", ""}}});
  return path;
}

}  // namespace pano
