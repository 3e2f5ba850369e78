// --max-memory estimates and the up-front check; the allocator setting (memlimit.hpp).
#include "panorelight/memlimit.hpp"

#include <malloc.h>

#include <algorithm>

#include "panorelight/bake.hpp"
#include "panorelight/error.hpp"
#include "panorelight/rebin.hpp"

namespace pano {
namespace {
double mib(uint64_t b) {
  return double(b) / 1048576.0;
}
}  // namespace

uint64_t parse_max_memory(const std::string& s) {
  return s == "none" ? 0 : parse_memory_size(s, "--max-memory");
}

void check_max_memory(const std::string& file, uint64_t estimate, uint64_t cap,
                      const std::string& detail) {
  if (cap == 0 || estimate <= cap) return;
  throw Error(Exit::Usage, file,
              fmt::format("estimated peak memory {:.1f} MiB ({}) exceeds --max-memory {:.1f} MiB",
                          mib(estimate), detail, mib(cap)));
}

uint64_t bake_memory_estimate(int width, int height, size_t grid_lights, bool tiles, int tile_w,
                              int tile_h, int threads) {
  const uint64_t px = uint64_t(width) * uint64_t(height);
  const uint64_t t = uint64_t(std::max(threads, 1));
  // hit + depth + 18 float arrays + BRDF parameters + albedo + emissive.
  const uint64_t per_pixel = 1 + 4 + 18 * 4 + sizeof(BrdfParams) + 2 * 12;
  uint64_t est = px * per_pixel + px * 16;  // + the largest primary map (points, 4 floats)
  est += t * px * 12 * 2;                   // per thread: RGB float panorama + encode copy
  if (tiles) est += t * uint64_t(tile_w) * uint64_t(tile_h) * grid_lights * 12;
  return est;
}

uint64_t fit_memory_estimate(int width, int height, int k, int tile_w, int tile_h, size_t lights,
                             int threads) {
  const uint64_t px = uint64_t(width) * uint64_t(height);
  const uint64_t tpx = uint64_t(tile_w) * uint64_t(tile_h);
  const uint64_t t = uint64_t(std::max(threads, 1));
  const uint64_t maps = px * uint64_t(k) * 3 * 4;
  return 2 * maps + t * (tpx * lights * 3 * (2 + 4) + tpx * uint64_t(k) * 3 * 4);
}

uint64_t relight_memory_estimate(int width, int height, int k, bool points) {
  const uint64_t px = uint64_t(width) * uint64_t(height);
  uint64_t est = 2 * px * uint64_t(k) * 3 * 4;
  if (points) est += 2 * px * 4 * 4;
  return est + 2 * px * 3 * 4;
}

void keep_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

}  // namespace pano
