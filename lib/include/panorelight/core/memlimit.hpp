// panorelight — --max-memory: a request whose estimated peak memory exceeds the cap is refused
// up front (Error Usage, exit 1: the request is at fault, not the input), before any output is
// written. Each stage estimates its own peak (bake.hpp bake_memory_estimate, shfit.hpp
// fit_memory_estimate, relight_job.hpp relight_memory_estimate, the cpca fits and rebin
// beside their code): the big buffers each tool allocates (per-pixel arrays, images in flight,
// per-thread tile buffers), not the code, the scene's BVH or allocator slack; upper-bound style
// but not a guarantee of the resident set.
#pragma once
#include <cstdint>
#include <string>

namespace pano {

// Parses "1G", "512M", "64K", "1000000" (binary multiples: K = 1024, up to T); throws Error
// Usage naming `option`.
uint64_t parse_memory_size(const std::string& s, const std::string& option = "--max-memory");
// --max-memory's value: "none" (0, no cap) or parse_memory_size's; throws Error Usage.
uint64_t parse_max_memory(const std::string& s);
// Throws Error Usage naming `file` when cap > 0 and estimate > cap:
// "estimated peak memory N MiB (detail) exceeds --max-memory M MiB".
void check_max_memory(const std::string& file, uint64_t estimate, uint64_t cap,
                      const std::string& detail);

// Peak resident set size of this process: /proc/self/status VmHWM (else ru_maxrss).
uint64_t peak_rss_bytes();

// glibc malloc: keep freed blocks up to 256 MiB in the heap (mmap threshold 256 MiB, trim
// threshold 1 GiB) instead of handing them back to the kernel and faulting them in again.
// OpenEXR allocates and frees its line and decompression buffers on every open and read, so
// rebin (8,192 partial reads at 1024x256 x 512 lights) spent 46% of its time in page faults
// and TLB flushes: 6.3 s → 4.0 s wall, peak RSS 180 → 187 MiB. Called once by every tool.
void keep_freed_memory();

}  // namespace pano
