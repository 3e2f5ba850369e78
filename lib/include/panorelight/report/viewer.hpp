// panorelight — the report's interactive WebGL2 viewer (report/viewer.html), written by
// pano-report beside index.html. Internal to pano-report's library files (report*.cpp).
//
// The page is plain WebGL2 and JavaScript (no build step, nothing from the network; opened from
// file:// it says to serve the report folder, e.g. `python3 -m http.server -d out/attic/report`).
// It relights the report's u8 packs in a fragment shader at full resolution: the main pack and
// the recommended model when they are u8 packs, and every u8 cpca and vis pack of the sweep.
// Per scene i the report writes report/viewer/s<i>/:
//   viewer.json   what the page reads (size, mapping, the models with their decode codes from
//                 pack.json, i.e. PackInfo's fields, the held-out lights with their exposure
//                 and truth image, the report's CPU error figures per model and light);
//   m<j>/         model j's files, copied byte for byte from its pack folder (the page decodes
//                 the PNGs itself, 8 or 16 bits, into integer textures: no colour conversion);
//                 a vis pack's direct.bin (zstd, which a browser cannot inflate without a
//                 library) as direct-bits.png and direct-surface.png, 8-bit grey PNGs of the
//                 bytes of its values (the visibility bits as stored; the surface the CPU
//                 relights with as float32), its indirect/ cpca pack copied;
//   emissive.f32  only when the emissive light is not zero everywhere: emissive.exr's values as
//                 little-endian float32 R G B, row 0 at the top (the same values: lossless);
//   points.f32    bake/points.exr's P.X P.Y P.Z A as little-endian float32 (the same values), for
//                 point lights.
// and once report/viewer/shaders.js: the GLSL ES 3.00 snippets the page compiles, written from
// the same C++ functions pano-glview's passes use (gl/glsl_version.hpp header, light_glsl,
// brdf_glsl, grid_glsl, sh_glsl per k, grid_visibility_glsl), so the SH evaluation, the grid
// interpolation, the light, the BRDF and the grid visibility are not written again; and
// report/viewer.html and
// report/viewer/viewer.js (lib/src/report/viewer/, embedded at build time).
// Point lights are relit by each model's own basis (pano-relight --point-model seed: SH at L̂ per
// pixel, cpca's grid taps at L̂), not by the near-field model pano-relight uses by default (no
// WebGL2 path). Left out: spot, rect and ranged held-out lights, environments and skies.
// Deterministic: the same report data give the same bytes.
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace pano {

struct OutData;

// Writes report_dir/viewer/s<si>/ for scene `d` (clearing what an earlier run left there);
// returns its summary for report.json ("viewer": models, bytes).
nlohmann::ordered_json write_viewer_scene(const OutData& d, size_t si,
                                          const std::string& report_dir);

// Writes report_dir/viewer.html, viewer/viewer.js and viewer/shaders.js (SH snippets for the
// `sh_ks` the scenes' models use) and viewer/scenes.json listing the scenes.
void write_viewer_page(const std::string& report_dir, const std::vector<int>& sh_ks,
                       const nlohmann::ordered_json& scenes);

// The HTML paragraph index.html shows: the link and the command that serves `report_dir`, each
// model's bytes and the viewer's measured frames/s when OUT/bench/viewer-fps.json exists (the
// browser test writes it).
std::string viewer_section_html(const nlohmann::ordered_json& scene_summary,
                                const std::string& report_dir);

// The page's static assets (lib/src/report/viewer/, embedded by lib/CMakeLists.txt).
extern const char kViewer_viewer_html[];
extern const char kViewer_viewer_js[];

}  // namespace pano
