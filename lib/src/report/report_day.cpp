// The report's day of sun (report.hpp): the held-out lights that are a sun path's frames
// (math/sun_path.hpp), per path: a table and charts of each shown model's per-frame sRGB PSNR
// and wrong-side fraction (wrong_side.hpp) over the local time of day, a strip of frames (truth
// over the recommended model) and an animation a browser plays (animated WebP made by ffmpeg;
// without ffmpeg the report says so and goes on).
//
// Models shown: the recommendation (report_analysis.hpp recommend), then per basis the model
// (scope main or sweep) with the highest mean sRGB PSNR over the day's frames. Every evaluated
// model's per-frame figures are in report.json's evaluations ("lights"[i].wrong_side_fraction);
// the goal checked is the recommendation's: every frame ≥ 36 dB sRGB PSNR and ≤ 0.5 % of the
// ground's pixels on the wrong side.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>

#include <sys/wait.h>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/report/report_analysis.hpp"
#include "panorelight/report/report_html.hpp"

namespace fs = std::filesystem;

namespace pano {

namespace {

constexpr double kGoalDb = 36.0, kGoalWrong = 0.005;
constexpr double kDeg = 180.0 / 3.14159265358979323846;
constexpr int kStripWidth = 320, kAnimWidth = 512;

// Local hours of "YYYY-MM-DDTHH:MM:SS±HH:MM"; NaN when malformed.
double local_hours(const std::string& t) {
  if (t.size() < 19 || t[10] != 'T') return kNaN;
  try {
    return std::stoi(t.substr(11, 2)) + std::stoi(t.substr(14, 2)) / 60.0 +
           std::stoi(t.substr(17, 2)) / 3600.0;
  } catch (...) {
    return kNaN;
  }
}

// Box-filtered by the integer factor that brings the width to at most `w`.
Image shrink(const Image& im, int w) {
  const int f = std::max(1, (im.width + w - 1) / w);
  Image out(im.width / f, im.height / f, {"R", "G", "B"});
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      float* o = out.px(x, y);
      for (int j = 0; j < f; ++j)
        for (int i = 0; i < f; ++i) {
          const float* p = im.px(x * f + i, y * f + j);
          for (int ch = 0; ch < 3; ++ch) o[ch] += p[ch];
        }
      for (int ch = 0; ch < 3; ++ch) o[ch] /= float(f * f);
    }
  return out;
}

// a over b.
Image stack(const Image& a, const Image& b) {
  Image out(a.width, a.height + b.height, {"R", "G", "B"});
  std::copy(a.data.begin(), a.data.end(), out.data.begin());
  std::copy(b.data.begin(), b.data.end(), out.data.begin() + long(a.data.size()));
  return out;
}

double day_mean(const MapsEval& e, const std::vector<size_t>& frames) {
  double s = 0;
  int n = 0;
  for (size_t i : frames)
    if (i < e.lights.size() && std::isfinite(e.lights[i].srgb_psnr))
      s += e.lights[i].srgb_psnr, ++n;
  return n ? s / n : kNaN;
}

// The animation: frames/f000.png ... → `webp` by ffmpeg. Returns "" when written, else why not
// (ffmpeg not found); throws Error IO when ffmpeg fails.
std::string make_animation(const std::string& ffmpeg, const std::string& frames_dir, size_t n,
                           const std::string& webp) {
  if (n == 0) return "no frames";
  AtomicFile out(webp);
  const std::string log = webp + ".log";
  const std::string cmd = fmt::format(
      "'{}' -nostdin -y -loglevel error -framerate 3 -i '{}/f%03d.png' -c:v libwebp_anim "
      "-lossless 0 -quality 80 -loop 0 -f webp '{}' 2>'{}'",
      ffmpeg, frames_dir, out.tmp_path(), log);
  const int rc = std::system(cmd.c_str());
  std::string msg;
  if (fs::exists(log)) {
    msg = read_file(log);
    fs::remove(log);
  }
  const int status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  if (status == 127)
    return fmt::format("{} not found (scripts/install-deps.sh installs ffmpeg): no animation",
                       ffmpeg);
  if (status != 0 || !fs::exists(out.tmp_path()) || fs::file_size(out.tmp_path()) == 0)
    throw_io(webp, "{} failed (status {}): {}", ffmpeg, status, msg);
  out.commit();
  return "";
}

}  // namespace

void section_day(ReportCtx& c, const OutData& d, json& sj) {
  std::map<std::string, std::vector<size_t>> paths;  // in frame order within each path
  std::vector<std::string> order;
  for (size_t i = 0; i < d.heldout.lights.size(); ++i) {
    const HeldoutLight& l = d.heldout.lights[i];
    if (l.sun_path.empty() || !l.directional()) continue;
    if (!paths.count(l.sun_path)) order.push_back(l.sun_path);
    paths[l.sun_path].push_back(i);
  }
  if (order.empty()) {
    sj["day_of_sun"] = nullptr;
    return;
  }
  c.h += "<h3>A day of sun</h3>\n";
  const Budget b = report_budget(c.opt.metric, c.opt.budget);
  const size_t nl = d.heldout.lights.size();
  int rec = recommend(d, b).chosen;
  if (rec >= 0 && (d.evals[rec].lights.size() != nl || d.evals[rec].wrong_side.size() != nl))
    rec = -1;  // a model evaluated against another bake's truth (a swept grid's)
  // The recommendation's relit frames: those the report already holds, else relit here.
  std::vector<Image> own;
  const std::vector<Image>* relit = nullptr;
  if (rec >= 0) {
    if (rec == d.best_eval && d.best_relit.size() == nl)
      relit = &d.best_relit;
    else if ((rec == d.main_pack || (d.main_pack < 0 && rec == d.main_fit)) &&
             d.main_relit.size() == nl)
      relit = &d.main_relit;
    else {
      MapsEval tmp;
      own = relight_heldout(*load_eval_model(d.evals[rec].dir, tmp), d.heldout);
      relit = &own;
    }
  }
  json jdays = json::array();
  for (const std::string& name : order) {
    const std::vector<size_t>& fr = paths[name];
    // The models shown: the recommendation, then the best of each basis over the day.
    std::vector<int> shown;
    if (rec >= 0) shown.push_back(rec);
    std::map<Basis, int> best;
    for (size_t k = 0; k < d.evals.size(); ++k) {
      const MapsEval& e = d.evals[k];
      if (e.scope == "grid" || e.lights.size() != nl || e.wrong_side.size() != nl) continue;
      const double m = day_mean(e, fr);
      if (!std::isfinite(m)) continue;
      auto it = best.find(e.basis);
      if (it == best.end() || m > day_mean(d.evals[it->second], fr)) best[e.basis] = int(k);
    }
    for (auto& [basis, k] : best)
      if (std::find(shown.begin(), shown.end(), k) == shown.end()) shown.push_back(k);

    const std::string tag = c.prefix + "day-" + name;
    c.h += fmt::format(
        "<h4>{}: {} frames</h4>\n<p>Each frame is a held-out directional light of the sun path "
        "<b>{}</b> (math/sun_path.hpp: NOAA's solar position, the times local), rendered by the "
        "bake with its bounces and relit by each model below. The goal: every frame ≥ {} dB "
        "sRGB PSNR and at most {} % of the ground's pixels on the wrong side of lit/shadowed "
        "(wrong_side.hpp: the ground = up-facing pixels at the ground's height; each pixel's "
        "level q = luminance / (albedo × colour × N·L); the truth's shadowed and lit levels by "
        "2-means, the threshold their midpoint).</p>\n",
        html_escape(name), fr.size(), html_escape(name), kGoalDb, kGoalWrong * 100);
    std::vector<Series> ps;
    std::string head = "<tr><th>time</th><th>sun elevation</th>";
    for (int k : shown) {
      Series s;
      s.title = d.evals[k].name + (k == rec ? " (recommended)" : "");
      for (size_t i : fr) {
        const double h = local_hours(d.heldout.lights[i].time);
        s.rows.push_back({h, d.evals[k].lights[i].srgb_psnr, 100.0 * d.evals[k].wrong_side[i]});
      }
      ps.push_back(std::move(s));
      head += "<th>" + html_escape(d.evals[k].name) + ": sRGB PSNR</th><th>wrong side %</th>";
    }
    const std::string xl = "local time (hours)";
    line_chart(
        c, "day_" + name + "_srgb_psnr", ps, xl, "sRGB PSNR per frame (dB)", 2, "set key below",
        false, "lp",
        fmt::format(", {} w l dt 2 lw 1.5 lc rgb '#c00000' t 'goal {} dB'", kGoalDb, kGoalDb));
    line_chart(c, "day_" + name + "_wrong_side", ps, xl,
               "ground pixels on the wrong side of lit/shadowed (%)", 3, "set key below", false,
               "lp",
               fmt::format(", {} w l dt 2 lw 1.5 lc rgb '#c00000' t 'goal {} %'", kGoalWrong * 100,
                           kGoalWrong * 100));
    c.h += "<div class=\"row\">" +
           img_tag(fmt::format("charts/{}day_{}_srgb_psnr.svg", c.prefix, name), "per-frame PSNR") +
           img_tag(fmt::format("charts/{}day_{}_wrong_side.svg", c.prefix, name),
                   "per-frame wrong-side fraction") +
           "</div>\n";

    // The table, the strip and the animation's frames.
    std::string rows;
    json jframes = json::array();
    double mn = INFINITY, sum = 0, wmax = 0;
    int nfin = 0;
    bool goal = rec >= 0;
    const double exposure =
        relit ? 0.9 / p99_max_channel(d.heldout.truth[fr[fr.size() / 2]], d.heldout.mask) : 1.0;
    const std::string frames_dir = path_join(c.img, tag + "-frames.tmp");
    if (relit) make_dirs(frames_dir);
    std::string strip;
    for (size_t n = 0; n < fr.size(); ++n) {
      const size_t i = fr[n];
      const HeldoutLight& l = d.heldout.lights[i];
      const double el = std::asin(std::clamp(l.light.direction.y, -1.0, 1.0)) * kDeg;
      rows += fmt::format("<tr><td>{}</td><td>{:.1f}°</td>", html_escape(l.time), el);
      json jf = {{"index", i}, {"name", l.name}, {"time", l.time}, {"elevation_deg", el}};
      if (!d.heldout.ground.index.empty()) {  // the truth's own classes (wrong_side.hpp)
        const WrongSide t =
            wrong_side(d.heldout.truth[i], d.heldout.truth[i], d.heldout.ground, l.light);
        jf["ground_pixels"] = t.pixels;
        jf["truth_lit_pixels"] = t.truth_lit;
        jf["truth_shadowed_pixels"] = t.pixels - t.truth_lit;
      }
      json jm = json::object();
      for (int k : shown) {
        const MapsEval& e = d.evals[k];
        rows += fmt::format("<td>{}</td><td>{}</td>", fmt_num(e.lights[i].srgb_psnr),
                            fmt_num(100.0 * e.wrong_side[i], 3));
        jm[e.label] = {{"srgb_psnr_db", num_or_null(e.lights[i].srgb_psnr)},
                       {"wrong_side_fraction", num_or_null(e.wrong_side[i])}};
      }
      jf["models"] = jm;
      if (rec >= 0) {
        const double p = d.evals[rec].lights[i].srgb_psnr, w = d.evals[rec].wrong_side[i];
        if (std::isfinite(p)) mn = std::min(mn, p), sum += p, ++nfin;
        if (std::isfinite(w)) wmax = std::max(wmax, w);
        goal = goal && p >= kGoalDb && std::isfinite(w) && w <= kGoalWrong;
      }
      if (relit) {
        const Image ts = shrink(d.heldout.truth[i], kStripWidth);
        const Image rs = shrink((*relit)[i], kStripWidth);
        const std::string base = fmt::format("{}-{:02d}", tag, n);
        write_preview_png(path_join(c.img, base + "-truth.png"), ts, float(exposure));
        write_preview_png(path_join(c.img, base + "-relit.png"), rs, float(exposure));
        strip += fmt::format(
            "<figure style=\"margin:2px\">{}<br>{}<figcaption class=\"cap\">{} ({:.0f}°)"
            "</figcaption></figure>",
            img_tag("img/" + base + "-truth.png", "truth " + l.name, "day"),
            img_tag("img/" + base + "-relit.png", "relit " + l.name, "day"),
            html_escape(l.time.size() >= 16 ? l.time.substr(11, 5) : l.time), el);
        jf["truth_png"] = "img/" + base + "-truth.png";
        jf["relit_png"] = "img/" + base + "-relit.png";
        const Image frame =
            stack(shrink(d.heldout.truth[i], kAnimWidth), shrink((*relit)[i], kAnimWidth));
        write_preview_png(path_join(frames_dir, fmt::format("f{:03d}.png", n)), frame,
                          float(exposure));
      }
      rows += "</tr>\n";
      jframes.push_back(jf);
    }
    c.h += "<table>" + head + "</tr>\n" + rows + "</table>\n";
    json jd;
    jd["name"] = name;
    jd["frames"] = jframes;
    jd["goal"] = {{"srgb_psnr_db_min", kGoalDb}, {"wrong_side_fraction_max", kGoalWrong}};
    jd["recommended"] = rec >= 0 ? json(d.evals[rec].label) : json(nullptr);
    jd["shown_models"] = json::array();
    for (int k : shown) jd["shown_models"].push_back(d.evals[k].label);
    jd["min_srgb_psnr_db"] = num_or_null(nfin ? mn : kNaN);
    jd["mean_srgb_psnr_db"] = num_or_null(nfin ? sum / nfin : kNaN);
    jd["max_wrong_side_fraction"] = num_or_null(rec >= 0 ? wmax : kNaN);
    jd["meets_goal"] = goal;
    if (rec >= 0)
      c.h += fmt::format(
          "<div class=\"rec{}\">{}: <b>{}</b> over the {} frames: sRGB PSNR min <b>{} dB</b>, "
          "mean {} dB; wrong side at most <b>{} %</b> of the ground's pixels: goal {}.</div>\n",
          goal ? "" : " fail", "Recommended model", html_escape(d.evals[rec].name), fr.size(),
          fmt_num(nfin ? mn : kNaN), fmt_num(nfin ? sum / nfin : kNaN), fmt_num(100 * wmax, 3),
          goal ? "met" : "not met");
    if (relit) {
      c.h += "<p class=\"cap\">The day, truth (top) over " + html_escape(d.evals[rec].name) +
             " (bottom), one exposure for every frame:</p>\n<div class=\"row\">" + strip +
             "</div>\n";
      const std::string webp = path_join(c.img, tag + ".webp");
      const std::string why = make_animation(c.opt.ffmpeg, frames_dir, fr.size(), webp);
      std::error_code ec;
      fs::remove_all(frames_dir, ec);
      if (why.empty()) {
        c.h += "<p class=\"cap\">Animation (animated WebP, 3 frames/s, truth over relit):</p>" +
               img_tag("img/" + tag + ".webp", "the day, animated", "wide") + "\n";
        jd["animation"] = "img/" + tag + ".webp";
      } else {
        c.h += "<p class=\"nodata\">" + html_escape(why) + "</p>\n";
        jd["animation"] = nullptr;
        jd["animation_note"] = why;
      }
    }
    jdays.push_back(jd);
  }
  sj["day_of_sun"] = jdays;
}

}  // namespace pano
