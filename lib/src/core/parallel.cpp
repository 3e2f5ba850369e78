// Thread control over oneTBB (parallel.hpp).
#include "panorelight/core/parallel.hpp"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <memory>

namespace pano {
namespace {
std::unique_ptr<tbb::global_control> g_control;
int g_threads = 0;
}  // namespace

void set_threads(int n) {
  g_control.reset();
  g_threads = n > 0 ? n : 0;
  if (n > 0)
    g_control = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                      size_t(n));
}

int thread_count() {
  return g_threads > 0 ? g_threads : tbb::this_task_arena::max_concurrency();
}

void parallel_blocks(size_t n, size_t grain, const std::function<void(size_t, size_t)>& fn) {
  if (n == 0) return;
  if (grain == 0) grain = 1;
  size_t blocks = (n + grain - 1) / grain;
  tbb::parallel_for(size_t(0), blocks, [&](size_t b) {
    size_t lo = b * grain, hi = std::min(n, lo + grain);
    fn(lo, hi);
  });
}

}  // namespace pano
