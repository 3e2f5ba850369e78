// The report's point-light section (report_html.hpp): the held-out point lights relit by the
// near-field model (pointlight.hpp) against the seed's (the main model's tile at L = S − P),
// truth | near-field | seed with error maps, the model's bytes, CPU speed and (from
// verify.jsonl) GL speed.
// report.json "point_lights": {model, bytes, fps, [gl_fps, gl_renderer], lights: [{index, name,
// case, nearfield, seed}], mean_srgb_psnr_db, mean_rel_rmse, seed_mean_srgb_psnr_db,
// seed_mean_rel_rmse}.
#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "panorelight/core/fsutil.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/relight/metrics.hpp"
#include "panorelight/report/report_html.hpp"

namespace pano {

namespace {

// Frames per second of the near-field relight of `l` (best of runs over about `seconds`).
double nearfield_fps(const PointLightRelighter& nf, const Light& l, double seconds) {
  RelightAccum acc(nf.maps().width, nf.maps().height);
  using clock = std::chrono::steady_clock;
  double best = 1e30, spent = 0;
  int runs = 0;
  while (runs < 3 || (spent < seconds && runs < 50)) {
    auto t0 = clock::now();
    nf.add(l, acc);
    const double t = std::chrono::duration<double>(clock::now() - t0).count();
    best = std::min(best, t);
    spent += t;
    ++runs;
  }
  return 1.0 / best;
}

}  // namespace

void section_point_lights(ReportCtx& c, const OutData& d, json& sj) {
  c.h += "<h3>Point lights: the near-field model against the seed's</h3>\n";
  json pj = json::object();
  std::vector<size_t> idx;
  for (size_t i = 0; i < d.heldout.lights.size(); ++i)
    if (!d.heldout.lights[i].directional()) idx.push_back(i);
  const int main = d.main_pack >= 0 ? d.main_pack : d.main_fit;
  if (idx.empty() || main < 0 || d.main_relit.size() != d.heldout.lights.size()) {
    c.h += "<p class=\"nodata\">No held-out point lights relit.</p>\n";
    sj["point_lights"] = nullptr;
    return;
  }
  const PointLightRelighter* nf = d.heldout.nearfield.get();
  if (!nf) {
    c.h +=
        "<p class=\"nodata\">The bake has no pointlight.bin (baked before the near-field model): "
        "point lights are relit by the seed's model only.</p>\n";
    pj["model"] = point_model_name(PointModel::Seed);
  } else {
    pj["model"] = nf->describe();
    pj["bytes"] = d.heldout.nearfield_bytes;
    pj["fps"] = num_or_null(
        nearfield_fps(*nf, d.heldout.lights[idx[0]].light, std::max(0.2, c.opt.fps_seconds)));
  }
  // OpenGL: pano-glview --bench's near-field point-light line (verify.jsonl), whose frames
  // --verify checked against pano-relight's.
  std::string gl_text;
  if (nf && d.verify.is_array())
    for (const json& l : d.verify)
      if (l.value("bench", std::string()) == "glview" &&
          l.value("light", std::string()) == "point" &&
          l.value("point_model", std::string()) == point_model_name(PointModel::Nearfield)) {
        pj["gl_fps"] = num_or_null(l.value("fps", kNaN));
        pj["gl_renderer"] = l.value("renderer", std::string());
        gl_text = fmt::format(
            "; in OpenGL (pano-glview, compute shaders, its frames verified against these) {} "
            "frames/s on {}",
            fmt_num(l.value("fps", kNaN), 1), html_escape(l.value("renderer", std::string())));
        break;
      }
  // The seed's relight of the same lights by the main model (its tile at L = S − P).
  MapsEval tmp;
  const std::vector<Image> seed =
      relight_heldout(*load_eval_model(d.evals[size_t(main)].dir, tmp), d.heldout, true);
  const MapsEval& me = d.evals[size_t(main)];
  c.h += fmt::format(
      "<p>Held-out point lights inside the scene. <b>Near-field</b> (pano-relight's default, "
      "pointlight.hpp): each pixel's BRDF under the light, shadows from a cube map rasterised "
      "from the panorama's own surface (and the cache samples the eye does not see), the "
      "bake's diffuse bounces through its GI operators{}. <b>Seed</b>: the main model ({}) "
      "looked up at L = S − P times the falloff, which holds only light from outside. "
      "Images: truth | near-field | seed, their |error|×4 below; same exposure.</p>\n",
      nf ? fmt::format("; {:.1f} MB (pointlight.bin, carried beside every fit and pack), "
                       "{:.0f} frames/s on this machine's CPU at {}x{}{}",
                       double(d.heldout.nearfield_bytes) / 1e6, pj["fps"].get<double>(), d.width,
                       d.height, gl_text)
         : std::string(),
      html_escape(me.name));
  c.h +=
      "<table><tr><th>light</th><th>case</th><th>near-field sRGB PSNR</th><th>rel RMSE</th>"
      "<th>seed sRGB PSNR</th><th>rel RMSE</th></tr>\n";
  json jl = json::array();
  double s_p = 0, s_r = 0, s_sp = 0, s_sr = 0;
  for (size_t i : idx) {
    const CompareStats a = compare_images(d.main_relit[i], d.heldout.truth[i], d.heldout.mask, "");
    const CompareStats b = compare_images(seed[i], d.heldout.truth[i], d.heldout.mask, "");
    c.h += fmt::format(
        "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
        html_escape(d.heldout.lights[i].name), html_escape(d.heldout.lights[i].kase),
        fmt_num(a.srgb_psnr), fmt_num(a.rel_rmse, 3), fmt_num(b.srgb_psnr), fmt_num(b.rel_rmse, 3));
    jl.push_back({{"index", i},
                  {"name", d.heldout.lights[i].name},
                  {"case", d.heldout.lights[i].kase},
                  {nf ? "nearfield" : "relit", stats_to_json(a)},
                  {"seed", stats_to_json(b)}});
    s_p += a.srgb_psnr, s_r += a.rel_rmse, s_sp += b.srgb_psnr, s_sr += b.rel_rmse;
  }
  const double n = double(idx.size());
  c.h += fmt::format(
      "<tr><td><b>mean</b></td><td></td><td><b>{}</b></td><td><b>{}</b></td><td>{}</td>"
      "<td>{}</td></tr>\n</table>\n",
      fmt_num(s_p / n), fmt_num(s_r / n, 3), fmt_num(s_sp / n), fmt_num(s_sr / n, 3));
  pj["lights"] = jl;
  pj["mean_srgb_psnr_db"] = num_or_null(s_p / n);
  pj["mean_rel_rmse"] = num_or_null(s_r / n);
  pj["seed_mean_srgb_psnr_db"] = num_or_null(s_sp / n);
  pj["seed_mean_rel_rmse"] = num_or_null(s_sr / n);
  for (size_t i : idx) {
    const Image& truth = d.heldout.truth[i];
    const double e = 0.9 / p99_max_channel(truth, d.heldout.mask);
    const std::string base = fmt::format("{}point{:02d}", c.prefix, i);
    std::string row1, row2 = "<span class=\"pano\"></span>";
    write_preview_png(path_join(c.img, base + "-truth.png"), truth, float(e));
    row1 += img_tag("img/" + base + "-truth.png", "truth", "pano");
    const std::pair<const Image*, const char*> shown[2] = {{&d.main_relit[i], "nearfield"},
                                                           {&seed[i], "seed"}};
    for (const auto& [img, tag] : shown) {
      write_preview_png(path_join(c.img, base + "-" + tag + ".png"), *img, float(e));
      write_preview_png(path_join(c.img, base + "-" + tag + "-error.png"),
                        error_map(*img, truth, d.heldout.mask, ""), float(4 * e));
      row1 += img_tag("img/" + base + "-" + tag + ".png", tag, "pano");
      row2 +=
          img_tag("img/" + base + "-" + tag + "-error.png", std::string(tag) + " error", "pano");
    }
    c.h += "<p class=\"cap\">" + html_escape(d.heldout.lights[i].name) +
           "</p><div class=\"trip\">" + row1 + "</div>\n<div class=\"trip\">" + row2 + "</div>\n";
  }
  sj["point_lights"] = pj;
}

}  // namespace pano
