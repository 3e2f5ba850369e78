// --max-memory: the size parser and the up-front check; the allocator setting (memlimit.hpp).
#include "panorelight/core/memlimit.hpp"

#include <malloc.h>
#include <sys/resource.h>

#include <algorithm>
#include <cctype>
#include <cstdio>

#include "panorelight/core/error.hpp"

namespace pano {
namespace {
double mib(uint64_t b) {
  return double(b) / 1048576.0;
}
}  // namespace

uint64_t peak_rss_bytes() {
  // VmHWM belongs to this process image; ru_maxrss can carry a (v)forking parent's peak
  // across exec, so it is only the fallback.
  if (FILE* f = std::fopen("/proc/self/status", "r")) {
    char line[256];
    unsigned long long kb = 0;
    bool found = false;
    while (std::fgets(line, sizeof line, f))
      if (std::sscanf(line, "VmHWM: %llu kB", &kb) == 1) {
        found = true;
        break;
      }
    std::fclose(f);
    if (found) return uint64_t(kb) * 1024;
  }
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  return uint64_t(ru.ru_maxrss) * 1024;  // Linux: kilobytes
}

uint64_t parse_memory_size(const std::string& s, const std::string& option) {
  if (s.empty()) throw_usage("bad {} '': expected e.g. 1G, 512M, 64K or bytes", option);
  size_t n = s.size();
  uint64_t mult = 1;
  char last = char(std::toupper(static_cast<unsigned char>(s[n - 1])));
  if (last == 'K' || last == 'M' || last == 'G' || last == 'T') {
    mult = last == 'K'   ? (1ull << 10)
           : last == 'M' ? (1ull << 20)
           : last == 'G' ? (1ull << 30)
                         : (1ull << 40);
    --n;
  }
  if (n == 0 || n > 12) throw_usage("bad {} '{}': expected e.g. 1G, 512M, 64K or bytes", option, s);
  uint64_t v = 0;
  for (size_t i = 0; i < n; ++i) {
    if (s[i] < '0' || s[i] > '9')
      throw_usage("bad {} '{}': expected e.g. 1G, 512M, 64K or bytes", option, s);
    v = v * 10 + uint64_t(s[i] - '0');
  }
  if (v == 0) throw_usage("bad {} '{}': must be positive", option, s);
  return v * mult;
}

uint64_t parse_max_memory(const std::string& s) {
  return s == "none" ? 0 : parse_memory_size(s);
}

void check_max_memory(const std::string& file, uint64_t estimate, uint64_t cap,
                      const std::string& detail) {
  if (cap == 0 || estimate <= cap) return;
  throw Error(Exit::Usage, file,
              fmt::format("estimated peak memory {:.1f} MiB ({}) exceeds --max-memory {:.1f} MiB",
                          mib(estimate), detail, mib(cap)));
}

void keep_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

}  // namespace pano
