// panorelight — the report's measured data (report.hpp): held-out truth, the evaluation of
// one model folder (fit or pack, any basis: model.hpp) against it, errors over the sphere of
// directions, and the chart writer. Internal to pano-report's library files (report*.cpp).
#pragma once
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "panorelight/io/image.hpp"
#include "panorelight/math/envmap.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/relight/compare_info.hpp"
#include "panorelight/relight/metrics.hpp"
#include "panorelight/relight/model.hpp"
#include "panorelight/relight/pointlight.hpp"
#include "panorelight/report/floor.hpp"
#include "panorelight/report/wrong_side.hpp"

namespace pano {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct HeldoutLight {
  Light light;
  std::string name, kase;  // from the tagged light list ("" when untagged)
  // A sun-path's frame (math/sun_path.hpp): the path's name and the local time ("" otherwise).
  std::string sun_path, time;
  bool directional() const { return light.type == LightType::Directional; }
};

// An environment or sky truth of the bake (heldout.json "environments", bake_env.hpp): the
// radiance image the relight takes (scaled by `intensity`) and the ray-traced truth.
struct HeldoutEnvTruth {
  std::string name;      // the entry's "name", else "env-<i>"
  std::string env_file;  // absolute or relative to the working folder
  double intensity = 1;
  EnvImage env;  // the radiance image, read once (envmap.hpp)
  Image truth;   // heldout/env-NNNN.exr
};

// One bake's held-out ground truth, read once and shared by every evaluation.
struct HeldoutSet {
  std::string bake_dir;
  int width = 0, height = 0;
  std::vector<HeldoutLight> lights;
  std::vector<Image> truth;  // heldout/NNNN.exr
  std::vector<HeldoutEnvTruth> envs;
  Image points;    // bake/points.exr
  PixelMask mask;  // hit pixels
  // The ground's pixels (wrong_side.hpp), read when a light is a sun-path frame and the bake
  // has normals.exr and albedo.exr; empty otherwise.
  GroundPixels ground;
  // The near-field point-light model (bake/pointlight.bin, pointlight.hpp) when the bake has
  // one: every evaluation relights point lights with it, as pano-relight does by default.
  std::shared_ptr<const PointLightRelighter> nearfield;
  uint64_t nearfield_bytes = 0;  // pointlight.bin on disk
  // The near-field relight of each held-out point light (emissive excluded; empty images for
  // the other lights), made once by the first relight_heldout that needs it: it is the same
  // for every model evaluated.
  struct NearFieldImages {
    std::once_flag once;
    std::vector<Image> images;
  };
  std::shared_ptr<NearFieldImages> nearfield_images = std::make_shared<NearFieldImages>();
  // The same, its indirect light only, its cache samples shadowed by the occluder proxy
  // (pointlight.hpp add_indirect): a traced model's point lights add their own traced direct
  // light to it (model_util.hpp add_light). Made with the first traced model's proxy, which is
  // every traced model's of this bake (occluders.bin, checked against the bake hash).
  std::shared_ptr<NearFieldImages> nearfield_indirect = std::make_shared<NearFieldImages>();
  int tile_w = 16, tile_h = 16;
  int tiles_x() const { return (width + tile_w - 1) / tile_w; }
  int tiles_y() const { return (height + tile_h - 1) / tile_h; }
};

// Reads bake_dir/heldout (heldout.json + NNNN.exr) and points.exr; tags lights by index from
// `tags_file` when its list has the same length and types (else untagged). Throws Error.
HeldoutSet read_heldout(const std::string& bake_dir, const std::string& tags_file);

// One model folder (any basis) evaluated against held-out truth.
struct MapsEval {
  std::string dir, label;   // label: path relative to its OUT
  std::string name;         // ModelInfo::label (model_info.hpp): "sh k=16 u8", "cpca 1024x2 u8"
  Basis basis = Basis::Sh;  // ModelInfo::basis
  std::string kind;         // "fit" | "pack"
  std::string scope;        // "main" | "sweep" | "grid" (OUT/sweep/grid-*/fit-* and pack-*)
  std::string method, format = "float", grid;  // method: the SH fit method ("cpca" for CPCA)
  int k = 0;                                   // SH coefficients (0 for other bases)
  int clusters = 0, terms = 0;                 // CPCA
  size_t grid_lights = 0;
  uint64_t bytes = 0;  // the model's files on disk (ModelInfo::bytes: pack size_on_disk; fit files)
  double fps = kNaN;   // CPU directional relight frames/s (RelightModel::add_directional)
  std::vector<CompareStats> lights;
  // Per held-out light: the share of the ground's pixels on the wrong side of lit/shadowed
  // (wrong_side.hpp) for sun-path frames; NaN for the other lights.
  std::vector<double> wrong_side;
  double psnr_dir = kNaN, ssim_dir = kNaN, rmse_dir = kNaN, psnr_point = kNaN, min_value = kNaN;
  double srgb_psnr_dir = kNaN, rel_rmse_dir = kNaN;  // means over directional lights
  std::vector<CompareStats> envs;                    // per environment truth
  double srgb_psnr_env = kNaN, rel_rmse_env = kNaN;  // means over environment truths
  int black_lights = 0;               // held-out lights whose truth is black (peak 0): no PSNR
  std::vector<double> tile_nmse;      // per tile: mean over directional lights of MSE / peak²
  std::vector<double> tile_srgb_mse;  // per tile: mean of the sRGB-encoded squared error
  std::vector<double> tile_rel_rmse;  // per tile: sqrt(Σ se / Σ truth²) over lights, pixels
  std::vector<double> tile_ssim;      // per tile: mean of the SSIM maps over lights, pixels
  std::vector<double> band_rms;       // SH: RMS of the coefficients of each band l (pixels, RGB)
  ModelInfo info;                     // its fit.json or pack.json
};

// An SH fit's condition number of G (of G + λI when `with_lambda`), from its fit.json; NaN for
// packs, other bases, and when not finite.
double sh_condition(const MapsEval& e, bool with_lambda);

// Loads `dir` (load_model, any basis), relights every held-out light and environment truth
// through the model's methods, compares (metrics.hpp: compare_images, tile_errors), times the
// directional relight (add_directional). `keep_relit` receives the relit images when non-null.
MapsEval evaluate_maps(const std::string& dir, const HeldoutSet& h, double fps_seconds,
                       std::vector<Image>* keep_relit = nullptr);
// The first half of evaluate_maps: loads the model of `dir` and fills e's description (dir,
// basis, kind, format, bytes, name, k or clusters/terms, meta, SH band RMS).
std::unique_ptr<RelightModel> load_eval_model(const std::string& dir, MapsEval& e);
// The held-out lights relit by `model` (add_light, + emissive, unclamped), in heldout order;
// point lights by h.nearfield unless `seed` (then the model's own tile lookup).
std::vector<Image> relight_heldout(const RelightModel& model, const HeldoutSet& h,
                                   bool seed = false);

// The fit's error per grid light, from the tiles (sampled pixels: every 3rd tile, every 5th
// pixel of it): r_j = T_j − Σ_i C_i Y_i(L_j), its leave-one-out r_j/(1 − H_jj) (shfit.hpp).
struct DirectionErrors {
  std::string grid;
  int k = 0;
  std::string method;
  size_t pixels = 0;
  std::vector<glm::dvec3> dirs;
  std::vector<double> rms_tile, rms_residual, rms_loo;  // per grid light, over pixels and RGB
};
DirectionErrors direction_errors(const std::string& tiles_dir, const FitInfo& fit);

// One gnuplot chart: `script` (plot commands; data as inline datablocks) is written to
// charts/<name>.gp and run with terminal svg size w,h; output charts/<name>.svg, atomic.
void gnuplot_svg(const std::string& gnuplot, const std::string& charts_dir, const std::string& name,
                 const std::string& script, int w = 720, int h = 420);

// Everything measured for one OUT (report.cpp collects it, report_html.cpp presents it).
struct GridEval {
  std::string spec;  // e.g. "hemi-latlong:8x32"
  nlohmann::ordered_json manifest;
  std::vector<MapsEval> fits;  // one per method
  std::vector<DirectionErrors> dirs;
};
struct OutData {
  std::string out, scene, grid, mapping;
  int width = 0, height = 0;
  nlohmann::ordered_json manifest, verify;  // null when absent
  nlohmann::ordered_json verify_traced;     // OUT/verify/traced/verify.jsonl, null when absent
  std::optional<CompareInfo> compare;       // relight/compare.json, when present
  HeldoutSet heldout;
  // Main fit, main pack, sweep fits and packs, then the swept grids' packs (scope "grid", on
  // their grid, against their bake's truth; the swept grids' fits are in `grids`).
  std::vector<MapsEval> evals;
  int main_fit = -1, main_pack = -1;
  std::vector<Image> main_relit;  // of the main pack (else fit), per held-out light
  // The model shown beside the main one (the recommendation, or the best other model when the
  // recommendation is the main model itself): index into evals (-1: none) and its relit images.
  int best_eval = -1;
  std::vector<Image> best_relit;
  std::vector<DirectionErrors> dirs;  // of the main fit
  std::vector<GridEval> grids;
  // The floor (floor.hpp) of every grid with held-out lights: the main grid's first (when
  // OUT/tiles exists), then the sweep grids' in folder order, from their tile store or, a grid
  // baked without one, by replaying its bake (evaluate_floor_replay). `floor_scope`: "main" |
  // the sweep folder ("sweep/grid-...").
  std::vector<FloorEval> floors;
  std::vector<std::string> floor_scope;
  std::vector<std::string> notes;  // what could not be read, and why
};

// Formats a number for HTML/JSON tables ("–" for NaN, "∞" for inf).
std::string fmt_num(double v, int prec = 2);
nlohmann::ordered_json num_or_null(double v);

}  // namespace pano
