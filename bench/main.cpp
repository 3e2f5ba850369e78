// pano-bench: runs the registered benchmarks and prints our figure, the limit, and their ratio.
#include <fmt/format.h>

#include <filesystem>
#include <map>

#include "bench.hpp"
#include "cli.hpp"
#include "panorelight/core/metadata.hpp"

namespace pano::bench {
std::map<std::string, Fn>& registry() {
  static std::map<std::string, Fn> r;
  return r;
}
bool add(const std::string& group, Fn fn) {
  registry()[group] = std::move(fn);
  return true;
}
}  // namespace pano::bench

int main(int argc, char** argv) {
  using namespace pano;
  Cli cli("pano-bench", "Benchmarks against the machine's limits, measured in the same run");
  bool as_json = false;
  std::string filter, work = "pano-bench-work";
  bench::Context ctx;
  cli.app.add_flag("--json", as_json, "Print a JSON array of {name, ours, limit, unit, ratio}");
  cli.app.add_option("--filter", filter, "Only run benchmark groups whose name contains this");
  cli.app.add_option("--work", work, "Scratch folder for generated workloads");
  cli.app.add_flag("--quick", ctx.quick, "Small workloads (smoke test)");
  return cli.run(argc, argv, [&] {
    ctx.work_dir = work;
    ctx.threads = cli.threads;
    ctx.bin_dir = std::filesystem::path(argv[0]).parent_path().string();
    std::filesystem::create_directories(work);
    json out = json::array();
    for (auto& [group, fn] : bench::registry()) {
      if (!filter.empty() && group.find(filter) == std::string::npos) continue;
      for (const bench::Figure& f : fn(ctx)) {
        double ratio = f.limit > 0 ? f.ours / f.limit : 0.0;
        out.push_back({{"name", f.name},
                       {"ours", f.ours},
                       {"limit", f.limit},
                       {"unit", f.unit},
                       {"ratio", ratio},
                       {"note", f.note}});
        if (!as_json)
          fmt::print("{:<24} ours {:12.4g}  limit {:12.4g} {:<10} ratio {:.3f}  {}\n", f.name,
                     f.ours, f.limit, f.unit, ratio, f.note);
      }
    }
    if (as_json) fmt::print("{}\n", out.dump(2));
  });
}
