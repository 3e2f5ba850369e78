// panorelight — pano-glview's work: load a model (OUT/pack or OUT/fit) of either basis, the
// intersection map and the seed path's 8-bit inputs, then relight every light of a light list
// in OpenGL — headless (EGL) for --verify, --bench and --screenshot or when no display is
// there, or in a GLFW window (window.hpp).
//
// The basis is model.hpp's model_basis(dir): "sh" (SH maps, both paths), "cpca" (cpca.hpp:
// load_cpca_pack for a pack, load_cpca_fit for a fit; the modern path only, gl/cpca_gl.hpp,
// with --cpca-directional and --cpca-layout choosing its variants) or "vis" (vis_model.hpp
// load_vis; the modern path only: gl/vis_gl.hpp for the direct light, the indirect model's
// CpcaPass with the same options).
//
// Inputs: load_shmaps(dir) (shmap.hpp) for the float maps and emissive; dir/points.exr for
// point lights; for the seed path the u8 maps of OUT/pack read directly (seed_inputs.hpp) or,
// for other inputs, the float maps quantised with pack.hpp's per-map u8 codes; the Y_i
// cube-maps from --ycube (pano-ycube output) or generated at GL texel centres (u8, face size
// --cube-size).
//
// Headless outputs (stdout, one JSON object per line):
//   {"frame": i, "path": ..., "light": "directional"|"point", "peak": ..., ["verify": {...}]}
//   {"bench": "glview", "basis", "path", "light", "width", "height", "k", "frames",
//    "ms_per_frame", "fps", "renderer"}  for each loaded path × {directional, point (when
//    points.exr is there)}; point lines add "point_model" and, for the near-field model,
//    "nearfield": {"model" (pointlight.hpp describe()), "gpu_bytes" (its buffers)}; CPCA:
//    "k" = terms, plus "clusters", "variant" (directional: both "buffer" and "lookup" are
//    timed; point: "lookup") and "textures" (CpcaGlLayout); vis: "k" = the indirect's terms,
//    plus "vis": {"grid", "lights", "texture_bytes"} and the indirect's "clusters"
// Point lights: the near-field model (gl/nearfield_gl.hpp) when the folder has pointlight.bin
// (--point-model, as pano-relight's), else the basis's tile at L = S − P. --verify refuses a
// reference relit with the other model (DIR/relight.json params.point_model), naming both.
// --verify DIR compares frame i to DIR/NNNN.exr (verify.hpp tolerances; --tolerance X
// replaces them by X·peak); a disagreement throws Error Verify (exit 4) naming the worst
// frame's reference, with its worst pixel, values and error.
// --env FILE adds one environment frame after the lights (modern path, Relighter::
// render_environment), {"light": "environment"}; --verify compares it with DIR/env.exr (what
// pano-relight --env FILE writes) at the modern tolerance; --bench times it too.
// --sum renders one frame instead, {"frame": 0, "light": "sum", "lights": n, ["env"]}: every
// light and the environment summed (Relighter::render_sum); --verify compares it with
// DIR/sum.exr (pano-relight --sum) at 1e−3·peak of the sum plus each light's own allowance
// beyond 1e−3·peak (its filtering bound), with the near-field check when a light took the
// near-field model.
// --screenshot FILE writes frame 0: .exr (float R G B, linear, pano:* metadata) or .png
// (8-bit sRGB preview).
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "panorelight/gl/relighter.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/relight/pointlight.hpp"
#include "panorelight/relight/vis_model.hpp"

namespace pano::gl {

struct GlviewOptions {
  std::string maps_dir;
  std::string ycube_dir;  // "" = generate the Y_i cube-maps
  std::string lights_file;
  std::string env_file;  // --env: an environment frame after the lights (envmap.hpp)
  std::string verify_dir;
  std::string screenshot;
  bool bench = false;
  bool sum = false;  // --sum: one frame of every light and the environment (Relighter::render_sum)
  RenderPath path = RenderPath::Modern;
  double tolerance = 0;  // 0 = per-path tolerance (verify.hpp); else X·peak
  int bench_frames = 0;  // 0 = as many as fit in about a second (at least 10)
  int cube_size = 64;    // generated cube-map face size
  bool window = false;   // interactive window (needs a display)
  CpcaGlOptions cpca;    // CPCA models: directional variant, function layout
  // Point and spot lights on the modern path, as pano-relight --point-model: Auto (the
  // near-field model when the folder has pointlight.bin), Nearfield or Seed.
  PointModel point_model = PointModel::Auto;
};

// Everything pano-glview loads from disk, CPU side.
struct GlviewData {
  Basis basis = Basis::Sh;
  ShMaps maps;     // sh
  CpcaModel cpca;  // cpca
  VisModel vis;    // vis
  CpcaGlOptions cpca_options;
  Image points;  // empty when the folder has no points.exr
  bool has_points = false;
  SeedMaps seed;
  SeedCubes cubes;
  bool has_seed = false;
  std::vector<Light> lights;
  std::string lights_hash;
  std::optional<PointLightRelighter> nearfield;  // the folder's pointlight.bin (modern path)
  RelightInputs inputs() const;
  int width() const;
  int height() const;
  int k() const;  // SH: k; cpca: terms; vis: the indirect model's terms (0 without one)
  const std::string& source() const;
  const std::string& bake_hash() const;
};

// A traced model's intersection map (P.X P.Y P.Z A) from its depth, eye and N_g
// (bake/ray_origin.hpp's P, the point the traced pass lights): its folder has no points.exr.
Image traced_points(const DirectVisibility& d);

// Loads the model, points, lights and (when `need_seed` and the basis is sh) the seed inputs.
// Throws Error.
GlviewData load_glview_data(const GlviewOptions& o, bool need_seed);

// Runs the headless work; `out` receives each stdout line. Throws Error (Verify on a failed
// comparison).
void run_headless(const GlviewOptions& o, const std::string& tool,
                  const std::function<void(const std::string&)>& out);

// The light the benchmark uses when the list has none of that type: directional from
// normalize(1, 1, 1); point at the centroid of the hit points raised by 0.5 (world +Y).
Light bench_light(const GlviewData& d, LightType type);

}  // namespace pano::gl
