// pano-bench — each benchmark measures our figure and the machine's limit in the same run
// and reports both; main prints them (text, or --json: [{"name","ours","limit","unit",
// "ratio"}]). Benchmarks register themselves from their own file:
//   static const bool reg = pano::bench::add("fit", [](const Context& c) { ...; return figs; });
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace pano {
struct CpcaModel;
}

namespace pano::bench {

struct Figure {
  std::string name;  // e.g. "bake.occlusion"
  double ours = 0;   // our throughput
  double limit = 0;  // the limit measured in the same run, same unit
  std::string unit;  // e.g. "rays/s", "bytes/s"
  std::string note;  // workload, extra figures (wall times), free text
};

struct Context {
  std::string work_dir;  // scratch folder for generated data
  std::string bin_dir;   // where the tools are (for workloads that run them)
  bool quick = false;    // smaller workloads (for CI smoke runs)
  int threads = 0;
};

using Fn = std::function<std::vector<Figure>(const Context&)>;
bool add(const std::string& group, Fn fn);

// Memory read bandwidth in bytes/s: sustained streaming sum over a buffer far larger than the
// caches, on all threads (the best of several runs).
double memory_read_bandwidth(int threads = 0);

// Single-precision FMA peak in flop/s: independent AVX2 FMA chains in registers on all
// threads (the best of several runs); the compute limit of a kernel that is not memory-bound.
double fma_peak_flops();

// Wall seconds of a shell command (std::system); a non-zero exit throws Error IO.
double wall_of(const std::string& cmd);

// A cpca model of random values on latlong:16x32 (the relight benchmarks' workload;
// bench_relight_cpca.cpp).
CpcaModel random_cpca(int w, int h, int clusters, int terms);

// Wall time of fn in seconds (best of `reps`).
double time_best(int reps, const std::function<void()>& fn);

}  // namespace pano::bench
