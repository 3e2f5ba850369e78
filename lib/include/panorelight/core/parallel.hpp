// panorelight — threads. All parallel work goes through oneTBB; set_threads(n) caps the
// worker count for the process (0 = all cores). Results never depend on the thread count:
// work is split into fixed blocks whose outputs are independent, and reductions are done in
// a fixed order.
#pragma once
#include <cstddef>
#include <functional>

namespace pano {

void set_threads(int n);
int thread_count();

// Calls fn(begin, end) over [0, n) in blocks of `grain` (a fixed partition: block b is
// [b·grain, min(n, (b+1)·grain))), in parallel.
void parallel_blocks(size_t n, size_t grain, const std::function<void(size_t, size_t)>& fn);

}  // namespace pano
