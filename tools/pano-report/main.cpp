// pano-report: the reconstruction-error report of one or more scene builds (report.hpp).
#include <fmt/format.h>

#include <string>
#include <vector>

#include "cli.hpp"
#include "panorelight/report/report.hpp"

int main(int argc, char** argv) {
  pano::Cli cli("pano-report",
                "Reconstruction-error report (index.html, report.json, SVG charts) of scene "
                "build folders: held-out error against k, rate-distortion, speed, grids, "
                "stability, the recommendation and adaptive k");
  pano::ReportOptions o;
  auto& app = cli.app;
  app.add_option("out", o.outs,
                 "Scene build folders (OUT of Makefile.assets); the first is "
                 "the primary one")
      ->required();
  app.add_option("-o,--output", o.out_dir, "Report folder (e.g. OUT/report)")->required();
  app.add_option("--metric", o.metric,
                 "Budget metric (mean over held-out directional lights): srgb-psnr (dB, sRGB "
                 "values, peak 1: tracks visible error), psnr (dB, linear, peak = max of the "
                 "truth), rel-rmse (lower is better) or ssim")
      ->capture_default_str()
      ->check(CLI::IsMember({"psnr", "srgb-psnr", "rel-rmse", "ssim"}));
  app.add_option("--budget", o.budget,
                 "Budget in the metric's unit (dB for the PSNRs; met when >=, rel-rmse: <=)")
      ->capture_default_str();
  app.add_option("--lights", o.lights_file,
                 "Held-out light list with 'name'/'case' tags (default: the one the bake "
                 "recorded)");
  app.add_option("--fps-seconds", o.fps_seconds, "Minimum timing per relight-speed measurement")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 60.0));
  app.add_option("--gnuplot", o.gnuplot, "gnuplot executable")->capture_default_str();
  app.add_option("--ffmpeg", o.ffmpeg,
                 "ffmpeg executable (the day of sun's animation; missing: the report says so)")
      ->capture_default_str();
  return cli.run(argc, argv, [&] {
    o.progress = cli.progress();
    pano::build_report(o, cli.tool());  // one scene per OUT, or an error
    cli.info(fmt::format("{}: index.html, report.json ({} scene(s))", o.out_dir, o.outs.size()));
  });
}
