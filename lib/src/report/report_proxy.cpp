// The report's occluder-proxy section (report_html.hpp): what bake/occluders.bin keeps of the
// scene (triangles, masked triangles, bytes, the simplifier's error bound and reach) and its
// shadows against the full scene's at the held-out point-like lights (bake/occluders_check.hpp:
// per light, the hit pixels on the other side of lit/shadow; goal at most 0.5% at every light,
// the proxy at most 1 MB). The full scene is the bake's (its manifest's scene_file, checked
// against its scene_hash); without it the agreement is not measured and the section says why.
// report.json "proxy": {file, bytes, triangles, masked_triangles, source_triangles,
// target_error_m, error_m, agreement: null | {hits, lights: [{index, name, facing, shadowed,
// differ, fraction}], mean_fraction, worst_fraction}, not_measured: "<why>"}.
#include <fmt/format.h>

#include <filesystem>

#include "panorelight/bake/manifest.hpp"
#include "panorelight/bake/occluders.hpp"
#include "panorelight/bake/occluders_check.hpp"
#include "panorelight/bake/pointlight_file.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/report/report_html.hpp"
#include "panorelight/scene/scene.hpp"

namespace pano {

namespace fs = std::filesystem;

void section_proxy(ReportCtx& c, const OutData& d, json& sj) {
  const std::string bake = path_join(d.out, "bake");
  const std::string file = path_join(bake, kOccludersFile);
  c.h += "<h3>Occluder proxy: the shadows the traced model casts</h3>\n";
  if (!fs::exists(file)) {
    c.h += "<p class=\"nodata\">The bake has no occluders.bin (baked before the proxy).</p>\n";
    sj["proxy"] = nullptr;
    return;
  }
  const BakeManifest m = read_manifest(bake);
  const OccluderProxy p = read_occluders(file, m.bake_hash);
  const uint64_t bytes = fs::file_size(file);
  json pj = {{"file", file},
             {"bytes", bytes},
             {"triangles", p.triangles()},
             {"masked_triangles", p.masked_triangles()},
             {"source_triangles", p.source_triangles},
             {"target_error_m", p.target_error_m},
             {"error_m", p.error_m},
             {"agreement", nullptr}};
  c.h += fmt::format(
      "<p>bake/occluders.bin, part of every traced model's bytes: {} opaque and {} alpha-masked "
      "triangles of the scene's {} (meshoptimizer, simplified per 2 m cell to {} mm, reached "
      "{} mm; masks kept with their UVs), <b>{:.3f} MB</b> (goal at most 1 MB). Its shadows "
      "against the full scene's, per held-out light: the hit pixels facing the light whose "
      "shadow ray the scene blocks and the proxy does not, or the reverse (goal at most "
      "0.5% of the hit pixels at every light).</p>\n",
      p.triangles(), p.masked_triangles(), p.source_triangles, fmt_num(p.target_error_m * 1e3, 2),
      fmt_num(p.error_m * 1e3, 3), double(bytes) / 1e6);
  std::vector<Light> lights;
  std::vector<size_t> index;
  for (size_t i = 0; i < d.heldout.lights.size(); ++i) {
    lights.push_back(d.heldout.lights[i].light);
    index.push_back(i);
  }
  std::string why;
  if (lights.empty()) why = "no held-out point-like lights";
  const std::string pl = path_join(bake, kPointLightFile);
  if (why.empty() && !fs::exists(pl)) why = "the bake has no pointlight.bin (its ray origins)";
  std::unique_ptr<Scene> full;
  if (why.empty()) {
    try {
      full = std::make_unique<Scene>(load_scene(m.scene_file));
      if (full->source_hash != m.scene_hash)
        why = fmt::format("{} changed since the bake (content hash {}, the bake's {})",
                          m.scene_file, full->source_hash, m.scene_hash);
    } catch (const Error& e) {
      why = fmt::format("the bake's scene is not readable: {}", e.what());
    }
  }
  if (!why.empty()) {
    pj["not_measured"] = why;
    c.h += fmt::format("<p class=\"nodata\">Agreement not measured: {}.</p>\n", html_escape(why));
    sj["proxy"] = pj;
    return;
  }
  const ProxyAgreement a = proxy_agreement(*full, p, read_pointlight(pl), lights);
  json lj = json::array();
  c.h +=
      "<table><tr><th>light</th><th>type</th><th>pixels facing it</th><th>in the scene's "
      "shadow</th><th>differ</th><th>of hit pixels</th></tr>\n";
  for (size_t k = 0; k < lights.size(); ++k) {
    const HeldoutLight& h = d.heldout.lights[index[k]];
    const ProxyAgreement::PerLight& r = a.lights[k];
    lj.push_back({{"index", index[k]},
                  {"name", h.name},
                  {"facing", r.facing},
                  {"shadowed", r.shadowed},
                  {"differ", r.differ},
                  {"fraction", a.fraction(k)}});
    c.h += fmt::format(
        "<tr><td>{} {}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}%</td></tr>\n",
        index[k], html_escape(h.name), h.directional() ? "directional" : "point", r.facing,
        r.shadowed, r.differ, fmt_num(100.0 * a.fraction(k), 3));
  }
  c.h += fmt::format(
      "</table>\n<p>Over {} hit pixels: the shadows differ on {}% of them on average, at most "
      "{}% at one light ({}).</p>\n",
      a.hits, fmt_num(100.0 * a.mean_fraction(), 3), fmt_num(100.0 * a.worst_fraction(), 3),
      a.worst_fraction() <= 0.005 ? "the goal is met" : "<b>over the 0.5% goal</b>");
  pj["agreement"] = {{"hits", a.hits},
                     {"lights", lj},
                     {"mean_fraction", a.mean_fraction()},
                     {"worst_fraction", a.worst_fraction()}};
  sj["proxy"] = pj;
}

}  // namespace pano
