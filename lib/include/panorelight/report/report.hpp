// panorelight — the reconstruction-error report (pano-report): OUT [OUT2 ...] → report/.
//
// Reads what exists under each OUT (DESIGN.md "Files between stages"): bake/manifest.json,
// bake/heldout/ (ground truth), tiles/, fit/, pack/, relight/compare.json, verify/verify.json
// and the subfolders of OUT/sweep, each known by its sidecar (in name order):
//   a fit.json: a fit of the main tiles; a pack.json: a pack (of a sweep fit);
//   a bake/manifest.json: another light grid of the same scene and eye, with its own bake,
//   tiles/ (or, a dense grid, none: its floor replays the bake) and fit and pack subfolders
//   (again known by fit.json / pack.json).
// Makefile.assets names them fit-<method>-k<K>, pack-<fmt>-k<K>, grid-<spec>; the report reads
// no name.
// Every model folder found (OUT/fit, OUT/pack, each sweep fit and pack, of any basis: SH maps,
// CPCA; model.hpp) is evaluated here through the library, against the bake's held-out truth,
// exactly as pano-relight --compare does: the model's own add_directional / add_point /
// add_environment, + emissive, unclamped; metrics.hpp over hit pixels. What a folder is comes
// from its fit.json / pack.json (basis, k or clusters and terms, format, size_on_disk), never
// from its name. Relit frames/s: the time of the model's add_directional for one directional
// light over the whole panorama (the model as loaded: a pack dequantised to float), repeated
// for at least `fps_seconds`, at the process's thread count, the same for every basis.
// The models are compared on one rate-distortion chart (the budget metric against bytes on
// disk, one series per basis and format, the swept grids' packs a series per grid, the floors
// as lines) and on the metric against
// relight frames/s; the images show truth, the main pack and the best other model per
// held-out light. report.json "comparison" lists every model, "recommendation" the chosen one
// (report_analysis.hpp; the swept grids' packs are candidates too).
// The budget is met when the MEAN of the chosen metric (--metric, default srgb-psnr; see
// report_analysis.hpp) over the held-out DIRECTIONAL lights meets the budget (lights whose truth is
// black everywhere, peak 0, have no PSNR and are left out of every mean; point lights are outside
// what the tiles saw and are reported apart; a sun path's frames, math/sun_path.hpp, are left out
// of the means, the per-tile errors and the floor, and reported in their own section with their
// own goal, report_day.cpp; the rule is printed in the report). Nothing is invented: a section
// with no data says so.
// The floor (floor.hpp) of the main grid (OUT/tiles) and of every swept grid (its tile store,
// else, baked without one, its bake replayed: evaluate_floor_replay, which needs the scene
// file unchanged; a failure is a note): the held-out directional lights relit from the
// uncompressed grid samples; report.json
// "floor" (per grid: spec, means and per-light figures) and "floor_limit" (whether k, the
// basis or the grid limits each fit method, report_floor.cpp's rule), drawn dotted blue on
// every directional error chart.
//
// Outputs (atomic): report/index.html, report/report.json (written last), report/charts/*.svg
// (gnuplot, terminal svg, fixed size and font: deterministic for equal data),
// report/img/*.png (truth | relit | error previews, sRGB), report/data/*.dat (chart data).
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace pano {

struct ReportOptions {
  std::vector<std::string> outs;     // OUT folders; the first is the primary scene build
  std::string out_dir;               // report folder
  std::string metric = "srgb-psnr";  // budget metric (report_analysis.hpp): psnr|srgb-psnr|...
  double budget = 30;                // in the metric's unit (dB for the PSNRs)
  std::string lights_file;           // held-out light list with "name"/"case" tags ("" = none)
  double fps_seconds = 0.2;          // minimum timing per measurement
  std::string gnuplot = "gnuplot";
  std::string ffmpeg = "ffmpeg";  // the day of sun's animation (report_day.cpp); missing: skipped
  bool progress = false;
};

// Builds the report; returns report.json's contents. Throws Error: Usage (no OUT), BadInput
// (an OUT without bake/manifest.json, inconsistent artifacts), IO (unwritable, gnuplot
// failing).
nlohmann::ordered_json build_report(const ReportOptions& opt, const std::string& tool);

}  // namespace pano
