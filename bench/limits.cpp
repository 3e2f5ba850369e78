// Machine limits shared by the benchmarks: memory read bandwidth, timing.
#include <immintrin.h>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <thread>
#include <vector>

#include "bench.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/parallel.hpp"

namespace pano::bench {

double wall_of(const std::string& cmd) {
  auto t0 = std::chrono::steady_clock::now();
  int rc = std::system(cmd.c_str());
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (rc != 0) throw_io("", "benchmark command failed: {}", cmd);
  return s;
}

double time_best(int reps, const std::function<void()>& fn) {
  double best = 1e300;
  for (int r = 0; r < reps; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    fn();
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::min(best, s);
  }
  return best;
}

double memory_read_bandwidth(int threads) {
  // 1 GiB buffer of floats, summed with AVX2 loads (the read-only streaming limit).
  const size_t n = (size_t(1024) << 20) / sizeof(float);
  std::vector<float> buf(n);
  parallel_blocks(n, 1 << 20, [&](size_t lo, size_t hi) {
    for (size_t i = lo; i < hi; ++i) buf[i] = float(i & 1023) * 1e-3f;
  });
  (void)threads;
  volatile float sink = 0;
  double t = time_best(5, [&] {
    const size_t grain = 1 << 20;
    const size_t blocks = (n + grain - 1) / grain;
    std::vector<float> partial(blocks, 0.0f);
    parallel_blocks(n, grain, [&](size_t lo, size_t hi) {
      __m256 a0 = _mm256_setzero_ps(), a1 = a0, a2 = a0, a3 = a0;
      size_t i = lo;
      for (; i + 32 <= hi; i += 32) {
        a0 = _mm256_add_ps(a0, _mm256_loadu_ps(&buf[i]));
        a1 = _mm256_add_ps(a1, _mm256_loadu_ps(&buf[i + 8]));
        a2 = _mm256_add_ps(a2, _mm256_loadu_ps(&buf[i + 16]));
        a3 = _mm256_add_ps(a3, _mm256_loadu_ps(&buf[i + 24]));
      }
      __m256 s = _mm256_add_ps(_mm256_add_ps(a0, a1), _mm256_add_ps(a2, a3));
      float tmp[8];
      _mm256_storeu_ps(tmp, s);
      float acc = 0;
      for (float v : tmp) acc += v;
      for (; i < hi; ++i) acc += buf[i];
      partial[lo / grain] = acc;
    });
    float total = 0;
    for (float p : partial) total += p;
    sink = total;
  });
  (void)sink;
  return double(n * sizeof(float)) / t;
}

double fma_peak_flops() {
  // Per thread 12 independent chains of 8-wide FMAs (more than latency × throughput of two
  // FMA ports, 4 × 2), in registers: no memory traffic. 2 flops per lane per FMA.
  const size_t blocks = size_t(thread_count()) * 4;
  const int iters = 1 << 22;
  std::vector<float> out(blocks, 0.0f);
  double t = time_best(3, [&] {
    parallel_blocks(blocks, 1, [&](size_t lo, size_t hi) {
      for (size_t b = lo; b < hi; ++b) {
        const __m256 m = _mm256_set1_ps(0.999999f), a = _mm256_set1_ps(1e-7f);
        __m256 x[12];
        for (int k = 0; k < 12; ++k) x[k] = _mm256_set1_ps(float(k + b));
        for (int i = 0; i < iters; ++i)
          for (int k = 0; k < 12; ++k) x[k] = _mm256_fmadd_ps(x[k], m, a);
        __m256 s = x[0];
        for (int k = 1; k < 12; ++k) s = _mm256_add_ps(s, x[k]);
        float tmp[8];
        _mm256_storeu_ps(tmp, s);
        out[b] = tmp[0] + tmp[7];
      }
    });
  });
  volatile float sink = out[0];
  (void)sink;
  return double(blocks) * iters * 12 * 8 * 2 / t;
}

namespace {
// The limits themselves, reported so every run shows what the machine does.
const bool reg = add("memory", [](const Context& c) {
  double bw = memory_read_bandwidth(c.threads);
  double fl = fma_peak_flops();
  return std::vector<Figure>{{"memory.read", bw, bw, "bytes/s", "1 GiB AVX2 sum, all threads"},
                             {"cpu.fma", fl, fl, "flop/s",
                              "8-wide FMA chains in registers, all threads (fma_peak_flops)"}};
});
}  // namespace

}  // namespace pano::bench
