// The report's evaluation of model folders (any basis) against held-out truth (report_data.hpp).
#include <fmt/format.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "panorelight/bake/heldout_info.hpp"
#include "panorelight/bake/manifest.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/fit/shmap.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/env_light.hpp"
#include "panorelight/math/envmap.hpp"
#include "panorelight/math/sh.hpp"
#include "panorelight/math/sun_path.hpp"
#include "panorelight/relight/model.hpp"
#include "panorelight/relight/model_util.hpp"
#include "panorelight/relight/relight.hpp"
#include "panorelight/report/report_data.hpp"

namespace fs = std::filesystem;

namespace pano {

namespace {

bool same_kind(const Light& a, const Light& b) {
  if (a.type != b.type) return false;
  const glm::dvec3 d =
      a.type == LightType::Directional ? a.direction - b.direction : a.position - b.position;
  return std::abs(d.x) + std::abs(d.y) + std::abs(d.z) < 1e-6;
}

}  // namespace

HeldoutSet read_heldout(const std::string& bake_dir, const std::string& tags_file) {
  HeldoutSet h;
  h.bake_dir = bake_dir;
  const std::string hj_path = path_join(bake_dir, "heldout/heldout.json");
  if (!fs::exists(hj_path)) return h;  // no held-out lights: sections say so
  const HeldoutInfo hj = read_heldout_info(path_join(bake_dir, "heldout"));
  const std::vector<Light>& lights = hj.lights;
  json tags = json::array();
  if (!tags_file.empty()) {
    const json t = read_json_file(tags_file);
    // A light list may mix environments and skies in (env_light.hpp): tag the lights only.
    std::vector<Light> tl = parse_light_list(t, tags_file).lights;
    json light_entries = json::array();
    for (const json& l : expand_sun_paths(t["lights"], tags_file).entries) {
      const std::string type = l.value("type", "");
      if (type != "environment" && type != "sky") light_entries.push_back(l);
    }
    bool match = tl.size() == lights.size();
    for (size_t i = 0; match && i < tl.size(); ++i) match = same_kind(tl[i], lights[i]);
    if (match) tags = light_entries;
  }
  if (tags.empty()) tags = hj.light_entries;  // names the bake gave (e.g. "scene:<name>")
  h.points = read_image(path_join(bake_dir, "points.exr"));
  h.mask = hit_mask(h.points, path_join(bake_dir, "points.exr"));
  h.width = h.points.width;
  h.height = h.points.height;
  const std::string pl = path_join(bake_dir, kPointLightFile);
  if (fs::exists(pl)) {
    h.nearfield = std::make_shared<const PointLightRelighter>(read_pointlight(pl));
    h.nearfield_bytes = fs::file_size(pl);
    if (h.nearfield->maps().width != h.width || h.nearfield->maps().height != h.height)
      throw_input(pl, "size {}x{}, points.exr is {}x{}", h.nearfield->maps().width,
                  h.nearfield->maps().height, h.width, h.height);
  }
  for (size_t i = 0; i < lights.size(); ++i) {
    HeldoutLight l;
    l.light = lights[i];
    if (i < tags.size()) {
      if (tags[i].contains("name") && tags[i]["name"].is_string()) l.name = tags[i]["name"];
      if (tags[i].contains("case") && tags[i]["case"].is_string()) l.kase = tags[i]["case"];
      if (tags[i].contains("sun_path") && tags[i]["sun_path"].is_string())
        l.sun_path = tags[i]["sun_path"];
      if (tags[i].contains("time") && tags[i]["time"].is_string()) l.time = tags[i]["time"];
    }
    if (l.name.empty()) l.name = fmt::format("light-{}", i);
    if (l.kase.empty()) l.kase = l.directional() ? "directional" : "point";
    const std::string tp = path_join(bake_dir, heldout_name(i));
    Image t = read_image(tp);
    if (t.width != h.width || t.height != h.height || t.nch() < 3)
      throw_input(tp, "size {}x{} ({} channels), points.exr is {}x{}", t.width, t.height, t.nch(),
                  h.width, h.height);
    h.lights.push_back(l);
    h.truth.push_back(std::move(t));
  }
  // The ground, for the sun-path frames' wrong-side fractions (wrong_side.hpp).
  const bool day = std::any_of(h.lights.begin(), h.lights.end(), [](const HeldoutLight& l) {
    return !l.sun_path.empty() && l.directional();
  });
  const std::string np = path_join(bake_dir, "normals.exr"), ap = path_join(bake_dir, "albedo.exr");
  if (day && fs::exists(np) && fs::exists(ap))
    h.ground = ground_pixels(h.points, read_image(np), read_image(ap), bake_dir);
  for (const HeldoutEnvEntry& en : hj.environments) {
    HeldoutEnvTruth et;
    et.env_file = en.env_file;
    et.intensity = en.intensity;
    et.name = en.name;
    const std::string& tp = en.truth_file;
    et.truth = read_image(tp);
    et.env = read_env_image(et.env_file);
    if (et.truth.width != h.width || et.truth.height != h.height || et.truth.nch() < 3)
      throw_input(tp, "size {}x{} ({} channels), points.exr is {}x{}", et.truth.width,
                  et.truth.height, et.truth.nch(), h.width, h.height);
    h.envs.push_back(std::move(et));
  }
  return h;
}

namespace {

// RMS of the SH coefficients per band l (over pixels and RGB).
std::vector<double> band_rms(const ShMaps& maps) {
  const int band = sh_band_for_count(maps.k);
  std::vector<double> sum(size_t(band) + 1, 0.0), r(size_t(band) + 1, 0.0);
  std::vector<size_t> cnt(size_t(band) + 1, 0);
  const size_t np = size_t(maps.width) * maps.height;
  for (size_t p = 0; p < np; ++p) {
    const float* c = maps.pixel(p);
    for (int l = 0, i = 0; l <= band; ++l)
      for (int m = -l; m <= l; ++m, ++i)
        for (int ch = 0; ch < 3; ++ch) sum[l] += double(c[i * 3 + ch]) * c[i * 3 + ch];
    for (int l = 0; l <= band; ++l) cnt[l] += size_t(2 * l + 1) * 3;
  }
  for (int l = 0; l <= band; ++l) r[l] = cnt[l] ? std::sqrt(sum[l] / cnt[l]) : 0.0;
  return r;
}

}  // namespace

double sh_condition(const MapsEval& e, bool with_lambda) {
  if (!e.info.fit || e.info.fit->basis != Basis::Sh) return kNaN;
  const ShFitStats& s = e.info.fit->sh;
  return (with_lambda ? s.fit_condition_number : s.condition_number).value_or(kNaN);
}

std::unique_ptr<RelightModel> load_eval_model(const std::string& dir, MapsEval& e) {
  e.dir = dir;
  e.basis = model_basis(dir);
  std::unique_ptr<RelightModel> model;
  if (e.basis == Basis::Sh) {
    ShMaps maps = load_shmaps(dir);
    e.band_rms = band_rms(maps);
    model = make_model(std::move(maps));
  } else {
    model = load_model(dir);
  }
  model->info = read_model_info(dir);
  e.info = model->info;
  e.kind = e.info.is_pack() ? "pack" : "fit";
  e.format = e.info.format();
  e.bytes = e.info.bytes(dir);
  e.name = e.info.label();
  e.k = e.info.k();
  e.clusters = e.info.clusters();
  e.terms = e.info.terms();
  if (e.basis != Basis::Sh) e.method = basis_name(e.basis);
  return model;
}

std::vector<Image> relight_heldout(const RelightModel& model, const HeldoutSet& h, bool seed) {
  const PointMap pm = block_points(h.points, path_join(h.bake_dir, "points.exr"));
  RelightAccum acc(model.width, model.height);
  const std::vector<Image>* near = nullptr;
  // A traced model takes the near-field model's bounces only and adds its own direct light.
  const bool traced = model.basis() == Basis::Traced;
  if (h.nearfield && !seed) {
    HeldoutSet::NearFieldImages& cache = traced ? *h.nearfield_indirect : *h.nearfield_images;
    std::call_once(cache.once, [&] {
      RelightAccum a(h.width, h.height);
      for (const HeldoutLight& l : h.lights) {
        if (l.light.type == LightType::Directional) {
          cache.images.emplace_back();
          continue;
        }
        a.clear();
        if (traced)
          h.nearfield->add_indirect(l.light, *model.proxy_shadows(), a);
        else
          h.nearfield->add(l.light, a);
        cache.images.push_back(a.to_image({}, false));
      }
    });
    near = &cache.images;
  }
  std::vector<Image> out;
  for (size_t i = 0; i < h.lights.size(); ++i) {
    const Light& light = h.lights[i].light;
    if (near && light.type != LightType::Directional) {
      // The cached relight plus this model's emissive, as RelightAccum::to_image adds it (and
      // a traced model's direct light).
      Image img = (*near)[i];
      if (model.emissive.size() == img.data.size())
        for (size_t k = 0; k < img.data.size(); ++k) img.data[k] += model.emissive[k];
      if (traced) {
        acc.clear();
        model.add_direct_traced(light, acc);
        const Image direct = acc.to_image({}, false);
        for (size_t k = 0; k < img.data.size(); ++k) img.data[k] += direct.data[k];
      }
      out.push_back(std::move(img));
      continue;
    }
    acc.clear();  // directional lights, and point lights by the seed's model
    add_light(model, &pm, light, acc);
    out.push_back(acc.to_image(model.emissive, false));
  }
  return out;
}

namespace {

// Sums over the directional held-out lights (per tile: pixels × lights), averaged by
// finish_means.
struct LightSums {
  std::vector<double> nmse, srgb, se, t2, ss;
  std::vector<size_t> cnt;
  double psnr = 0, ssim = 0, rmse = 0, srgb_psnr = 0, rel = 0, point_psnr = 0;
  int n_dir = 0, n_pt = 0;
  explicit LightSums(size_t ntiles)
      : nmse(ntiles, 0.0),
        srgb(ntiles, 0.0),
        se(ntiles, 0.0),
        t2(ntiles, 0.0),
        ss(ntiles, 0.0),
        cnt(ntiles, 0) {}
};

// Adds one directional light's comparison and its per-tile errors.
void add_directional_score(const CompareStats& s, const TileErrors& te, LightSums& a, MapsEval& e) {
  ++a.n_dir;
  a.psnr += s.psnr;
  a.ssim += s.ssim;
  a.rmse += s.rmse;
  // sRGB PSNR is +inf for a relit image identical (after encoding) to the truth; the mean
  // is then +inf too, which meets any budget, as it should.
  a.srgb_psnr += s.srgb_psnr;
  a.rel += s.rel_rmse;
  e.min_value = std::min(e.min_value, s.min_value);
  const double inv_peak2 = 1.0 / (s.peak * s.peak);
  for (size_t t = 0; t < a.cnt.size(); ++t) {
    a.nmse[t] += te.se[t] * inv_peak2 / 3.0;
    a.srgb[t] += te.srgb_se[t] / 3.0;
    a.se[t] += te.se[t];
    a.t2[t] += te.truth2[t];
    a.ss[t] += te.ssim[t];
    a.cnt[t] += te.pixels[t];
  }
}

// The held-out lights' comparisons into e.lights and the sums; black truths are counted, not
// scored (PSNR undefined).
LightSums score_lights(std::vector<Image>& images, const HeldoutSet& h, const std::string& dir,
                       MapsEval& e, std::vector<Image>* keep_relit) {
  LightSums a(size_t(h.tiles_x()) * h.tiles_y());
  e.min_value = std::numeric_limits<double>::infinity();
  e.wrong_side.assign(h.lights.size(), kNaN);
  for (size_t i = 0; i < h.lights.size(); ++i) {
    Image& relit = images[i];
    CompareStats s = compare_images(relit, h.truth[i], h.mask, dir);
    e.lights.push_back(s);
    if (!h.lights[i].sun_path.empty() && h.lights[i].directional() && !h.ground.index.empty())
      e.wrong_side[i] = wrong_side(h.truth[i], relit, h.ground, h.lights[i].light).fraction;
    if (!(s.peak > 0)) {
      ++e.black_lights;
    } else if (!h.lights[i].sun_path.empty()) {
      // A sun path's frame: its own figures (report_day.cpp), outside the directional means
      // and the per-tile errors, so a day of many suns does not outweigh the list's lights.
    } else if (h.lights[i].directional()) {
      add_directional_score(s, tile_errors(relit, h.truth[i], h.mask, h.tile_w, h.tile_h, dir), a,
                            e);
    } else {
      ++a.n_pt;
      a.point_psnr += s.psnr;
    }
    if (keep_relit) keep_relit->push_back(std::move(relit));
  }
  return a;
}

// The means over directional lights and per tile (tile counts are pixels × lights: the mean
// over both), and over point lights.
void finish_means(const LightSums& a, MapsEval& e) {
  if (a.n_dir) {
    e.psnr_dir = a.psnr / a.n_dir;
    e.ssim_dir = a.ssim / a.n_dir;
    e.rmse_dir = a.rmse / a.n_dir;
    e.srgb_psnr_dir = a.srgb_psnr / a.n_dir;
    e.rel_rmse_dir = a.rel / a.n_dir;
    const size_t ntiles = a.cnt.size();
    e.tile_nmse.resize(ntiles);
    e.tile_srgb_mse.resize(ntiles);
    e.tile_rel_rmse.resize(ntiles);
    e.tile_ssim.resize(ntiles);
    for (size_t t = 0; t < ntiles; ++t) {
      const double n = double(a.cnt[t]);
      e.tile_nmse[t] = a.cnt[t] ? a.nmse[t] / n : kNaN;
      e.tile_srgb_mse[t] = a.cnt[t] ? a.srgb[t] / n : kNaN;
      e.tile_rel_rmse[t] = !a.cnt[t]     ? kNaN
                           : a.t2[t] > 0 ? std::sqrt(a.se[t] / a.t2[t])
                           : a.se[t] > 0 ? INFINITY
                                         : 0.0;  // metrics.hpp: 0/0 → 0, x/0 → inf
      e.tile_ssim[t] = a.cnt[t] ? a.ss[t] / n : kNaN;
    }
  } else {
    e.min_value = kNaN;
  }
  if (a.n_pt) e.psnr_point = a.point_psnr / a.n_pt;
}

// Environment and sky truths: relit from their radiance images (as pano-relight --compare).
void score_environments(const RelightModel& m, const HeldoutSet& h, const std::string& dir,
                        MapsEval& e) {
  RelightAccum acc(m.width, m.height);
  double s_esrgb = 0, s_erel = 0;
  for (const HeldoutEnvTruth& et : h.envs) {
    acc.clear();
    m.add_environment(et.env, et.intensity, acc);
    Image relit = acc.to_image(m.emissive, false);
    CompareStats s = compare_images(relit, et.truth, h.mask, dir);
    e.envs.push_back(s);
    s_esrgb += s.srgb_psnr;
    s_erel += s.rel_rmse;
  }
  if (!h.envs.empty()) {
    e.srgb_psnr_env = s_esrgb / double(h.envs.size());
    e.rel_rmse_env = s_erel / double(h.envs.size());
  }
}

// Relight speed: one directional light over the whole panorama, through the model's own
// add_directional (every basis timed the same way, from the model as loaded); at least 3
// frames and `seconds`.
double directional_fps(const RelightModel& m, double seconds) {
  RelightAccum acc(m.width, m.height);
  Light probe;
  probe.direction = glm::normalize(glm::dvec3(0.3, 0.8, 0.5));
  using clk = std::chrono::steady_clock;
  int frames = 0;
  const auto t0 = clk::now();
  double secs = 0;
  while (frames < 3 || secs < seconds) {
    acc.clear();
    m.add_directional(probe, acc);
    ++frames;
    secs = std::chrono::duration<double>(clk::now() - t0).count();
  }
  return frames / secs;
}

}  // namespace

MapsEval evaluate_maps(const std::string& dir, const HeldoutSet& h, double fps_seconds,
                       std::vector<Image>* keep_relit) {
  MapsEval e;
  const std::unique_ptr<RelightModel> model = load_eval_model(dir, e);
  const RelightModel& m = *model;
  if (h.lights.empty() && h.envs.empty()) return e;
  if (m.width != h.width || m.height != h.height)
    throw_input(dir, "model {}x{}, held-out truth {}x{}", m.width, m.height, h.width, h.height);
  std::vector<Image> images = relight_heldout(m, h);
  finish_means(score_lights(images, h, dir, e, keep_relit), e);
  score_environments(m, h, dir, e);
  e.fps = directional_fps(m, fps_seconds);
  return e;
}

}  // namespace pano
