// Benchmarks of the fit stage (group "fit"):
//   rebin.throughput  tile-store bytes written per second by pano-rebin (a subprocess, so its
//                     peak RSS is its own, as it reports it) on the seed-size workload,
//                     against decoding the same reference EXRs whole (OpenImageIO/OpenEXR, all
//                     threads, to half: the same bytes, no transpose, no write), the rate any
//                     rebin of these files is bound by; memory bandwidth and peak RSS in the
//                     note.
//   fit.project       flop/s of the SH projection (k = 16, all threads, tiles from the page
//                     cache: read_tile_raw + project_pixels; 2·k·3 flops per tile sample)
//                     against fma_peak_flops() in the same run (16 flops per byte: the kernel
//                     is compute-bound); goal ratio >= 0.5; bytes/s and bandwidth in the note.
// Workload: the seed's 1024x256 panorama x 512 lights (latlong:16x32), synthetic values;
// --quick: 256x64 x 128 lights (latlong:8x16).
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>

#include <OpenImageIO/imageio.h>

#include "bench.hpp"
#include "panorelight/bake/manifest.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/fit/shfit.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/tiles/tiles.hpp"

extern char** environ;
namespace fs = std::filesystem;

namespace pano::bench {
namespace {

std::string make_bake(const Context& c, int W, int H, const std::string& grid) {
  std::string dir = (fs::path(c.work_dir) /
                     fmt::format("fit-bake-{}x{}-{}", W, H, grid.substr(grid.find(':') + 1)))
                        .string();
  BakeManifest m;
  m.scene_file = "synthetic";
  m.scene_hash = "00000000000000b1";
  m.pano.width = W;
  m.pano.height = H;
  m.grid = make_grid(grid);
  m.params = {{"bench", "fit"}};
  m.bake_hash = compute_bake_hash(m);
  std::error_code ec;
  if (fs::exists(fs::path(dir) / "manifest.json", ec)) {
    try {
      if (read_manifest(dir).bake_hash == m.bake_hash) return dir;  // reuse
    } catch (const Error&) {
    }
  }
  fs::create_directories(fs::path(dir) / "ref");
  parallel_blocks(m.grid.size(), 1, [&](size_t lo, size_t hi) {
    for (size_t j = lo; j < hi; ++j) {
      Image img(W, H, {"R", "G", "B"});
      const auto& L = m.grid.dirs[j];
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
          double n = 0.5 + 0.5 * std::sin(0.01 * x + 0.03 * y);
          double v = std::max(0.0, L.x * n + L.y * (1 - n) + 0.3 * L.z);
          float* p = img.px(x, y);
          p[0] = float(v);
          p[1] = float(0.8 * v);
          p[2] = float(0.6 * v + 0.01 * ((x + y) & 7));
        }
      img.meta["bake_hash"] = m.bake_hash;
      write_image((fs::path(dir) / ref_name(j)).string(), img);
    }
  });
  Image em(W, H, {"R", "G", "B"});
  write_image((fs::path(dir) / "emissive.exr").string(), em);
  Image pts(W, H, {"P.X", "P.Y", "P.Z", "A"});
  write_image((fs::path(dir) / "points.exr").string(), pts, WriteOptions{PixelType::Float});
  write_manifest(dir, m, "pano-bench");
  return dir;
}

// Runs a tool; returns its exit status, fills its wall time and its own peak RSS (bytes) as
// pano-rebin reports it on stderr ("peak RSS X MiB", VmHWM: ru_maxrss of a posix_spawn child
// would carry this process's 1 GiB bandwidth buffer).
int run_child(const std::vector<std::string>& args, const std::string& err_path, uint64_t& rss,
              double& secs) {
  std::vector<std::string> a = args;
  std::vector<char*> argv;
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  auto t0 = std::chrono::steady_clock::now();
  pid_t pid;
  if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) {
    posix_spawn_file_actions_destroy(&fa);
    return -1;
  }
  posix_spawn_file_actions_destroy(&fa);
  int status = 0;
  waitpid(pid, &status, 0);
  secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::string err = read_file(err_path);
  size_t at = err.find("peak RSS ");
  rss = at == std::string::npos ? 0 : uint64_t(std::atof(err.c_str() + at + 9) * 1048576.0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

const bool reg = add("fit", [](const Context& c) {
  const int W = c.quick ? 256 : 1024, H = c.quick ? 64 : 256;
  const std::string grid = c.quick ? "latlong:8x16" : "latlong:16x32";
  std::string bake = make_bake(c, W, H, grid);
  std::string tiles = (fs::path(c.work_dir) / "fit-tiles").string();
  std::vector<Figure> figs;

  // rebin.throughput (best of 2 runs), before the bandwidth buffer exists.
  uint64_t rss = 0;
  double best = 1e300;
  for (int rep = 0; rep < 2; ++rep) {
    uint64_t r = 0;
    double s = 0;
    std::vector<std::string> args{(fs::path(c.bin_dir) / "pano-rebin").string(), bake, "-o", tiles};
    if (c.threads > 0) {
      args.push_back("--threads");
      args.push_back(std::to_string(c.threads));
    }
    int rc = run_child(args, tiles + ".log", r, s);
    if (rc != 0) throw_io(tiles, "pano-rebin failed (exit {})", rc);
    best = std::min(best, s);
    rss = std::max(rss, r);
  }
  // The decode limit: every ref read whole to half, in parallel over files (best of 2).
  const size_t lights = make_grid(grid).size();
  const double decode = time_best(2, [&] {
    parallel_blocks(lights, 1, [&](size_t lo, size_t hi) {
      thread_local std::vector<uint16_t> px;
      px.resize(size_t(W) * size_t(H) * 3);
      for (size_t j = lo; j < hi; ++j) {
        std::string path = (fs::path(bake) / ref_name(j)).string();
        auto in = OIIO::ImageInput::open(path);
        if (!in || !in->read_image(0, 0, 0, 3, OIIO::TypeHalf, px.data()))
          throw_io(path, "cannot decode: {}", OIIO::geterror());
      }
    });
  });
  const double bw = memory_read_bandwidth(c.threads);
  TileStoreReader reader(tiles);
  const TileLayout& L = reader.layout();
  const double bytes = double(L.total_bytes());
  const double decoded = double(W) * H * 6.0 * double(lights);
  figs.push_back(
      {"rebin.throughput", bytes / best, decoded / decode, "bytes/s",
       fmt::format("{}x{} x {} lights -> {:.0f} MiB tiles in {:.2f} s; limit = decoding the "
                   "{} refs alone ({:.2f} s); memory read {:.3g} bytes/s (ratio {:.3f}); peak "
                   "RSS {:.0f} MiB",
                   W, H, L.lights, bytes / 1048576.0, best, lights, decode, bw, bytes / best / bw,
                   rss / 1048576.0)});

  // fit.project.
  FitOptions o;
  o.k = 16;
  o.method = FitMethod::LeastSquares;
  ShProjection P = make_projection(reader.bake().grid, o);
  std::atomic<double> sink{0};
  auto pass = [&] {
    parallel_blocks(L.tile_count(), 1, [&](size_t lo, size_t hi) {
      thread_local FitScratch s;
      thread_local std::vector<uint16_t> raw;
      thread_local std::vector<float> coeffs;
      for (size_t t = lo; t < hi; ++t) {
        reader.read_tile_raw(t, raw);
        size_t npix = L.tile_pixels(t);
        coeffs.resize(npix * 16 * 3);
        project_pixels(P, raw.data(), npix, coeffs.data(), s);
        sink = sink + coeffs[0];
      }
    });
  };
  pass();  // warm the page cache
  double t = time_best(3, pass);
  // The kernel alone, on the tiles held in memory: how much of a pass is the page-cache read.
  double t_kernel = 0;
  {
    std::vector<std::vector<uint16_t>> all(L.tile_count());
    for (size_t q = 0; q < all.size(); ++q) reader.read_tile_raw(q, all[q]);
    t_kernel = time_best(3, [&] {
      parallel_blocks(L.tile_count(), 1, [&](size_t lo, size_t hi) {
        thread_local FitScratch s;
        thread_local std::vector<float> coeffs;
        for (size_t q = lo; q < hi; ++q) {
          coeffs.resize(L.tile_pixels(q) * 16 * 3);
          project_pixels(P, all[q].data(), L.tile_pixels(q), coeffs.data(), s);
          sink = sink + coeffs[0];
        }
      });
    });
  }
  // CPU seconds of one pass: on a shared machine the wall time includes waiting for a core;
  // bytes per CPU-second x threads is the rate an otherwise idle machine would see.
  timespec c0{}, c1{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
  pass();
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
  double cpu = double(c1.tv_sec - c0.tv_sec) + 1e-9 * double(c1.tv_nsec - c0.tv_nsec);
  double tile_bytes = bytes - double(TileLayout::kHeaderBytes);
  // The kernel does 2·k·3 flops per tile sample (one FMA per coefficient and channel) on 6
  // bytes: 16 flops per byte, compute-bound, so its limit is the FMA peak, not the bandwidth.
  const double flops = 2.0 * 16 * 3 * double(L.lights) * W * H;
  const double peak = fma_peak_flops();
  figs.push_back(
      {"fit.project", flops / t, peak, "flop/s",
       fmt::format("k=16 over {:.0f} MiB of half tiles ({}x{} x {} lights) in {:.3f} s "
                   "({:.3g} bytes/s; memory read {:.3g} bytes/s); limit = the FMA peak of the "
                   "same run; page cache; {:.2f} CPU s ({} threads: {:.3g} flop/s if idle); "
                   "the kernel alone on tiles in memory {:.3f} s (ratio {:.3f})",
                   tile_bytes / 1048576.0, W, H, L.lights, t, tile_bytes / t, bw, cpu,
                   thread_count(), flops / cpu * thread_count(), t_kernel,
                   flops / t_kernel / peak)});
  return figs;
});

}  // namespace
}  // namespace pano::bench
