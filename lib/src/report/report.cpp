// pano-report: collects what exists under each OUT, evaluates it, and writes the report
// (report.hpp). Presentation (charts, images, HTML) is report_html.cpp.
#include "panorelight/report/report.hpp"
#include "panorelight/report/report_analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "panorelight/bake/manifest.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/math/panorama.hpp"
#include "panorelight/report/report_data.hpp"
#include "panorelight/tiles/tiles.hpp"

namespace fs = std::filesystem;

namespace pano {

// report_html.cpp
nlohmann::ordered_json write_report_pages(const std::vector<OutData>& outs,
                                          const ReportOptions& opt, const std::string& tool);

namespace {

void label_fit(MapsEval& e, const FitInfo& fit) {
  e.method = fit.method_spec();
  if (fit.grid) {
    e.grid = fit.grid->spec;
    e.grid_lights = fit.grid->count;
  }
}

// A pack's method and grid: those of the fit it was packed from (pack.json "fit.dir").
void label_pack(MapsEval& e, const std::string& pack_dir) {
  if (!e.info.pack || e.info.pack->fit_dir.empty()) return;
  fs::path fd = e.info.pack->fit_dir;
  std::vector<fs::path> cands = {fd, fs::path(pack_dir) / fd};
  for (const fs::path& c : cands)
    if (fs::exists(c / "fit.json")) {
      label_fit(e, read_fit_info(c.string()));
      return;
    }
}

// Evaluates `dir` into out.evals; sweep folders that fail are noted, not fatal.
void try_eval(OutData& d, const std::string& dir, const std::string& label,
              const std::string& scope, const ReportOptions& o, bool keep, bool fatal) {
  try {
    std::vector<Image> relit;
    MapsEval e = evaluate_maps(dir, d.heldout, o.fps_seconds, keep ? &relit : nullptr);
    e.label = label;
    e.scope = scope;
    if (e.info.fit)
      label_fit(e, *e.info.fit);
    else
      label_pack(e, dir);
    if (keep && !relit.empty()) d.main_relit = std::move(relit);
    d.evals.push_back(std::move(e));
  } catch (const Error& err) {
    if (fatal) throw;
    d.notes.push_back(fmt::format("{}: not evaluated: {}", label, err.what()));
  }
}

// The subfolders of `dir` holding `sidecar` (fit.json, pack.json, bake/manifest.json), in
// name order: what a folder is comes from its sidecar, never from its name.
std::vector<std::string> sorted_subdirs(const std::string& dir, const std::string& sidecar) {
  std::vector<std::string> r;
  if (!fs::is_directory(dir)) return r;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && fs::exists(e.path() / sidecar))
      r.push_back(e.path().filename().string());
  std::sort(r.begin(), r.end());
  return r;
}

// One JSON object per line (pano-glview --verify --bench); null when the file is absent.
json read_jsonl(const std::string& path) {
  if (!fs::exists(path)) return nullptr;
  json a = json::array();
  std::istringstream in(read_file(path));
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) a.push_back(parse_json(line, path));
  return a;
}

OutData collect(const std::string& out, const ReportOptions& o) {
  OutData d;
  d.out = out;
  const std::string bake = path_join(out, "bake");
  const std::string mpath = path_join(bake, "manifest.json");
  if (!fs::exists(mpath)) throw_input(out, "no bake/manifest.json: not a scene build folder");
  d.manifest = read_json_file(mpath);
  const BakeManifest m = read_manifest(bake);
  d.scene = m.scene_file;
  d.grid = m.grid.spec();
  d.width = m.pano.width;
  d.height = m.pano.height;
  d.mapping = mapping_name(m.pano.mapping);
  std::string tags = o.lights_file;
  if (tags.empty() && m.params.contains("heldout_lights") && m.params["heldout_lights"].is_string())
    tags = m.params["heldout_lights"].get<std::string>();
  if (!tags.empty() && !fs::exists(tags)) tags.clear();
  d.heldout = read_heldout(bake, tags);
  if (fs::exists(path_join(out, "tiles/tiles.json"))) {
    TileStoreReader r(path_join(out, "tiles"));
    d.heldout.tile_w = r.layout().tile_w;
    d.heldout.tile_h = r.layout().tile_h;
  }
  if (d.heldout.lights.empty())
    d.notes.push_back("no held-out lights (bake/heldout/heldout.json): no held-out errors");
  // What the bake did not render as a glTF viewer would (scene.hpp Scene::warnings).
  if (m.params.contains("scene_warnings") && m.params["scene_warnings"].is_array())
    for (const auto& w : m.params["scene_warnings"])
      if (w.is_string()) d.notes.push_back("scene: " + w.get<std::string>());

  const bool has_pack = fs::exists(path_join(out, "pack/pack.json"));
  if (fs::exists(path_join(out, "fit/fit.json"))) {
    try_eval(d, path_join(out, "fit"), "fit", "main", o, true, true);
    d.main_fit = int(d.evals.size()) - 1;
  }
  if (has_pack) {
    const size_t before = d.evals.size();
    try_eval(d, path_join(out, "pack"), "pack", "main", o, true, false);
    if (d.evals.size() > before) d.main_pack = int(d.evals.size()) - 1;
  }
  const std::string sw = path_join(out, "sweep");
  for (const std::string& s : sorted_subdirs(sw, "fit.json"))
    try_eval(d, path_join(sw, s), "sweep/" + s, "sweep", o, false, false);
  for (const std::string& s : sorted_subdirs(sw, "pack.json"))
    try_eval(d, path_join(sw, s), "sweep/" + s, "sweep", o, false, false);

  // The floor of the main grid: the held-out lights relit from the tile store.
  if (fs::exists(path_join(out, "tiles/tiles.json")) && !d.heldout.lights.empty()) {
    try {
      d.floors.push_back(evaluate_floor(path_join(out, "tiles"), bake));
      d.floor_scope.push_back("main");
    } catch (const Error& err) {
      d.notes.push_back(fmt::format("tiles: no floor: {}", err.what()));
    }
  }
  if (d.main_fit >= 0 && fs::exists(path_join(out, "tiles/tiles.json"))) {
    try {
      d.dirs.push_back(direction_errors(path_join(out, "tiles"), *d.evals[d.main_fit].info.fit));
    } catch (const Error& err) {
      d.notes.push_back(fmt::format("tiles: no per-direction errors: {}", err.what()));
    }
  }
  for (const std::string& g : sorted_subdirs(sw, "bake/manifest.json")) {
    const std::string gd = path_join(sw, g);
    try {
      GridEval ge;
      ge.manifest = read_json_file(path_join(gd, "bake/manifest.json"));
      const BakeManifest gm = read_manifest(path_join(gd, "bake"));
      ge.spec = gm.grid.spec();
      OutData tmp;
      tmp.heldout = read_heldout(path_join(gd, "bake"), tags);
      tmp.heldout.tile_w = d.heldout.tile_w;
      tmp.heldout.tile_h = d.heldout.tile_h;
      for (const std::string& f : sorted_subdirs(gd, "fit.json")) {
        try_eval(tmp, path_join(gd, f), "sweep/" + g + "/" + f, "grid", o, false, false);
        if (!tmp.evals.empty() && tmp.evals.back().label == "sweep/" + g + "/" + f &&
            fs::exists(path_join(gd, "tiles/tiles.json")))
          ge.dirs.push_back(direction_errors(path_join(gd, "tiles"), *tmp.evals.back().info.fit));
      }
      // The grid's packs (e.g. a dense grid's, OUT/sweep/grid-*/pack-*) join the main
      // evaluations, scope "grid", as candidates of the comparison and the recommendation
      // (report_analysis.hpp); against this grid's held-out truth, on this grid.
      const size_t fits = tmp.evals.size();
      for (const std::string& p : sorted_subdirs(gd, "pack.json"))
        try_eval(tmp, path_join(gd, p), "sweep/" + g + "/" + p, "grid", o, false, false);
      for (size_t i = fits; i < tmp.evals.size(); ++i) {
        MapsEval& e = tmp.evals[i];
        if (e.grid.empty()) {  // its fit not found: the grid folder's
          e.grid = ge.spec;
          e.grid_lights = gm.grid.size();
        }
        d.evals.push_back(std::move(e));
      }
      tmp.evals.resize(fits);
      ge.fits = std::move(tmp.evals);
      // The grid's floor: from its tile store, else (a dense grid baked without one) by
      // replaying the bake (floor.hpp evaluate_floor_replay: needs the scene file unchanged).
      if (!tmp.heldout.lights.empty()) {
        try {
          d.floors.push_back(fs::exists(path_join(gd, "tiles/tiles.json"))
                                 ? evaluate_floor(path_join(gd, "tiles"), path_join(gd, "bake"))
                                 : evaluate_floor_replay(path_join(gd, "bake")));
          d.floor_scope.push_back("sweep/" + g);
        } catch (const Error& err) {
          d.notes.push_back(fmt::format("sweep/{}: no floor: {}", g, err.what()));
        }
      }
      for (auto& n : tmp.notes) d.notes.push_back(n);
      d.grids.push_back(std::move(ge));
    } catch (const Error& err) {
      d.notes.push_back(fmt::format("sweep/{}: not read: {}", g, err.what()));
    }
  }
  // The model shown beside the main one in the images (report_analysis.hpp best_model).
  d.best_eval = best_model(d, report_budget(o.metric, o.budget));
  if (d.best_eval >= 0 && !d.heldout.lights.empty()) {
    try {
      MapsEval tmp;
      d.best_relit = relight_heldout(*load_eval_model(d.evals[d.best_eval].dir, tmp), d.heldout);
    } catch (const Error& err) {
      d.notes.push_back(
          fmt::format("{}: not relit for the images: {}", d.evals[d.best_eval].label, err.what()));
      d.best_eval = -1;
    }
  }
  if (fs::exists(path_join(out, "relight/compare.json")))
    d.compare = read_compare_info(path_join(out, "relight"));
  // pano-glview --verify --bench output, the main model's and the traced sweep pack's.
  d.verify = read_jsonl(path_join(out, "verify/verify.jsonl"));
  d.verify_traced = read_jsonl(path_join(out, "verify/traced/verify.jsonl"));
  return d;
}

}  // namespace

nlohmann::ordered_json build_report(const ReportOptions& opt, const std::string& tool) {
  if (opt.outs.empty()) throw_usage("no OUT folder given");
  (void)report_budget(opt.metric, opt.budget);  // checks --metric and --budget
  make_dirs(opt.out_dir);
  check_writable_dir(opt.out_dir);
  std::vector<OutData> outs;
  for (const std::string& o : opt.outs) outs.push_back(collect(o, opt));
  return write_report_pages(outs, opt, tool);
}

}  // namespace pano
