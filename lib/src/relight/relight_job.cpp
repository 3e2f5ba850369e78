// The pano-relight job (relight_job.hpp): maps + lights → relit images (+ comparison).
#include "panorelight/relight/relight_job.hpp"
#include "panorelight/bake/heldout_info.hpp"
#include "panorelight/relight/compare_info.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/memlimit.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/core/progress.hpp"
#include "panorelight/math/envmap.hpp"
#include "panorelight/math/sun_path.hpp"
#include "panorelight/math/view.hpp"
#include "panorelight/relight/metrics.hpp"
#include "panorelight/relight/model.hpp"
#include "panorelight/relight/model_util.hpp"

namespace fs = std::filesystem;

namespace pano {
namespace {

std::string numbered(size_t i) {
  return fmt::format("{:04d}", i);
}

// Refuses a lights file that differs from the held-out lights (count, type, geometry,
// colour, intensity, falloff, range, cone; numbers to 1e-6 relative).
void check_same_lights(const std::vector<Light>& a, const std::vector<Light>& b,
                       const std::string& file, const std::string& heldout_json) {
  if (a.size() != b.size())
    throw_input(file, "{} lights, but {} lists {}", a.size(), heldout_json, b.size());
  for (size_t i = 0; i < a.size(); ++i)
    if (!same_light(a[i], b[i]))
      throw_input(file, "light {} differs from light {} of {}", i, i, heldout_json);
}

// Refuses an artifact stamped with another bake than the model's (when both are stamped).
// `hash`: the bake a file says it is from ("" when it names none).
void check_bake_hash(const std::string& hash, const std::string& maps_hash,
                     const std::string& file) {
  if (!maps_hash.empty() && !hash.empty() && hash != maps_hash)
    throw_input(file, "from bake {}, but the model is from bake {}", hash, maps_hash);
}

void check_bake(const json& meta, const std::string& maps_hash, const std::string& file) {
  if (!meta.is_object() || !meta.contains("bake_hash") || !meta["bake_hash"].is_string()) return;
  check_bake_hash(meta["bake_hash"].get<std::string>(), maps_hash, file);
}

// An environment truth of the compared bake (heldout.json "environments", bake_env.hpp):
// the radiance the relight takes, scaled, and the truth image.
struct HeldoutEnv {
  size_t index = 0;
  EnvImage env;
  double intensity = 1;
  std::string env_file, truth;
  json entry;
};

std::vector<HeldoutEnv> heldout_environments(const HeldoutInfo& hj) {
  std::vector<HeldoutEnv> out;
  for (size_t i = 0; i < hj.environments.size(); ++i) {
    const HeldoutEnvEntry& e = hj.environments[i];
    HeldoutEnv h;
    h.index = i;
    h.entry = e.entry;
    h.env_file = e.env_file;
    h.truth = e.truth_file;
    h.intensity = e.intensity;
    h.env = read_env_image(h.env_file);
    out.push_back(std::move(h));
  }
  return out;
}

struct Inputs {
  std::unique_ptr<RelightModel> model;
  std::vector<Light> lights;
  std::optional<EnvImage> env;
  std::optional<Image> points;
  std::string points_path;
  json hashes = json::object();
  std::vector<HeldoutEnv> heldout_envs;  // --compare: the bake's environment truths
  std::optional<PointLightRelighter> nearfield;
  bool nearfield_points = false;       // point and spot lights through `nearfield`
  bool nearfield_directional = false;  // directional lights through `nearfield`
  // The list's entries, sun paths expanded (index = the light's), for the frames' names.
  json light_entries = json::array();
};

Inputs load_inputs(const RelightJob& job) {
  Inputs in;
  in.model = load_model(job.maps_dir);
  const RelightModel& model = *in.model;
  for (const char* f : {"fit.json", "pack.json", "shmaps.exr", "cpca.exr", "bases.exr"})
    if (fs::exists(path_join(job.maps_dir, f)))
      in.hashes[f] = hash_file(path_join(job.maps_dir, f));
  in.hashes["bake_hash"] = model.bake_hash;
  if (!job.lights_file.empty()) {
    in.lights = read_lights(job.lights_file);
    in.hashes["lights"] = hash_file(job.lights_file);
    in.light_entries =
        expand_sun_paths(read_json_file(job.lights_file)["lights"], job.lights_file).entries;
  }
  if (!job.compare_dir.empty()) {
    std::string hj = path_join(job.compare_dir, "heldout.json");
    const HeldoutInfo hinfo = read_heldout_info(job.compare_dir);
    check_bake_hash(hinfo.bake_hash, model.bake_hash, hj);
    const std::vector<Light>& held = hinfo.lights;
    in.hashes["heldout.json"] = hash_file(hj);
    in.heldout_envs = heldout_environments(hinfo);
    if (in.lights.empty()) {
      in.lights = held;
      in.light_entries = hinfo.light_entries;
    } else
      check_same_lights(in.lights, held, job.lights_file, hj);
  }
  if (!job.env_file.empty()) {
    in.env = read_env_image(job.env_file);
    in.hashes["env"] = in.env->hash;
  }
  if (in.lights.empty() && !in.env && in.heldout_envs.empty())
    throw_usage("nothing to relight: give --lights, --env or --compare");
  bool need_points = false;
  for (const Light& l : in.lights) need_points |= l.type == LightType::Point;
  in.points_path =
      job.points_file.empty() ? path_join(job.maps_dir, "points.exr") : job.points_file;
  // Points are needed for point lights; for --compare they give the hit mask when present.
  if (need_points || !job.points_file.empty() ||
      (!job.compare_dir.empty() && fs::exists(in.points_path))) {
    in.points = read_image(in.points_path);
    check_bake(in.points->meta, model.bake_hash, in.points_path);
    if (in.points->width != model.width || in.points->height != model.height)
      throw_input(in.points_path, "size {}x{}, the model is {}x{}", in.points->width,
                  in.points->height, model.width, model.height);
    in.hashes["points"] = hash_file(in.points_path);
  }
  // The point-light model.
  in.nearfield_directional = job.directional_model == DirectionalModel::Nearfield;
  auto m = load_point_model(job.maps_dir, job.point_model, need_points, model.bake_hash,
                            model.width, model.height);
  in.nearfield_points = m.has_value();
  if (!m && in.nearfield_directional)
    m = load_point_model(job.maps_dir, PointModel::Nearfield, true, model.bake_hash, model.width,
                         model.height);
  if (m) {
    in.hashes["pointlight"] = hash_file(path_join(job.maps_dir, kPointLightFile));
    in.nearfield.emplace(std::move(*m));
  }
  return in;
}

// The SH model's k (coefficients per channel); 0 for other bases.
int sh_terms(const RelightModel& maps) {
  return maps.basis() == Basis::Sh ? maps.info.k() : 0;
}

// --max-memory: refuses the run before any output when its estimate is above the cap.
void check_relight_memory(const RelightJob& job, const Inputs& in) {
  const RelightModel& maps = *in.model;
  const bool sh = maps.basis() == Basis::Sh;
  const int k = sh_terms(maps);
  check_max_memory(
      job.maps_dir,
      (in.nearfield ? in.nearfield->memory_bytes() : 0) +
          (sh ? relight_memory_estimate(maps.width, maps.height, k, bool(in.points))
              : 2 * maps.memory_bytes() +
                    relight_memory_estimate(maps.width, maps.height, 0, bool(in.points))),
      job.max_memory, fmt::format("{}x{} pixels, {}", maps.width, maps.height, maps.describe()));
}

// relight.json's and every output's "params".
json relight_params(const RelightJob& job, const Inputs& in) {
  const RelightModel& maps = *in.model;
  json params = {{"maps", job.maps_dir},
                 {"lights", job.lights_file},
                 {"points", in.points ? in.points_path : ""},
                 {"env", job.env_file},
                 {"compare", job.compare_dir},
                 {"clamp", job.clamp},
                 {"mode", job.sum ? "sum" : "each"},
                 {"view", job.view},
                 {"basis", basis_name(maps.basis())},
                 {"model", maps.describe()},
                 {"maps_source", maps.source}};
  if (maps.basis() == Basis::Sh) params["k"] = sh_terms(maps);
  params["point_model"] = in.nearfield_points ? in.nearfield->describe()
                                              : json("seed (the tile at L = S - P x falloff)");
  params["directional_model"] = in.nearfield_directional ? in.nearfield->describe() : json("basis");
  return params;
}

// The --env environment's "relight" entry (add_environment adds its own fields).
json environment_json(const RelightJob& job, const EnvImage& env) {
  return {{"type", "environment"},
          {"file", job.env_file},
          {"layout", env_layout_name(env.layout)},
          {"hash", env.hash},
          {"size", {env.image.width, env.image.height}}};
}

// What the steps of one run share: the job, its inputs, the hit mask, the metadata every
// output carries, and the outputs written so far.
struct RelightRun {
  const RelightJob& job;
  const Inputs& in;
  const RelightModel& maps;
  const std::optional<ViewSpec>& view;
  std::optional<PointMap> pmap;
  PixelMask mask;
  const PointLightRelighter* nf = nullptr;      // point lights' model (null: the seed's)
  const PointLightRelighter* nf_dir = nullptr;  // directional lights' (null: the basis)
  json params, base_meta;
  json env_json;  // --env: the environment's entry
  json outputs = json::array();
  int images = 0;
  std::vector<Image> relit, relit_env;  // kept for --compare only

  // <stem>.exr (and its --preview PNG and --view rendering) from acc, listed in outputs.
  Image emit(const std::string& stem, RelightAccum& acc, const json& what) {
    Image img = acc.to_image(maps.emissive, job.clamp);
    img.meta = base_meta;
    img.meta["relight"] = what;
    std::string path = path_join(job.out_dir, stem + ".exr");
    write_image(path, img, WriteOptions{PixelType::Float});
    json o = {{"file", stem + ".exr"},
              {"relight", what},
              {"min_value", min_value(img, mask)},
              {"negative_pixels", negative_pixels(img, mask)}};
    if (job.preview) write_preview_png(path_join(job.out_dir, stem + ".png"), img);
    if (view) {
      make_dirs(path_join(job.out_dir, "view"));
      Image v = render_view(img, maps.pano, *view);
      v.meta = img.meta;
      v.meta["view"] = view_to_string(*view);
      write_image(path_join(job.out_dir, "view/" + stem + ".exr"), v,
                  WriteOptions{PixelType::Float});
      if (job.preview) write_preview_png(path_join(job.out_dir, "view/" + stem + ".png"), v);
    }
    outputs.push_back(o);
    ++images;
    return img;
  }

  void accumulate_light(const Light& l, RelightAccum& acc) {
    if (nf_dir && l.type == LightType::Directional)
      nf_dir->add(l, acc);
    else
      add_light(maps, pmap ? &*pmap : nullptr, l, acc, nf);
  }
  // The --env environment at intensity 1; env_json takes the fields add_environment returns.
  void accumulate_env(RelightAccum& acc) {
    env_json.update(maps.add_environment(*in.env, 1.0, acc));
  }

  // --sum: sum.exr, every light and the environment.
  void relight_sum(Progress& bar) {
    RelightAccum acc(maps.width, maps.height);
    for (const Light& l : in.lights) {
      accumulate_light(l, acc);
      bar.advance();
    }
    if (in.env) {
      accumulate_env(acc);
      bar.advance();
    }
    json what = {{"mode", "sum"}, {"lights", lights_to_json(in.lights)["lights"]}};
    if (in.env) what["environment"] = env_json;
    emit("sum", acc, what);
  }

  // --each: NNNN.exr per light, env.exr, and for --compare env-NNNN.exr per environment truth.
  void relight_each(Progress& bar) {
    RelightAccum acc(maps.width, maps.height);
    for (size_t i = 0; i < in.lights.size(); ++i) {
      acc.clear();
      accumulate_light(in.lights[i], acc);
      json what = {{"index", i}, {"light", lights_to_json({in.lights[i]})["lights"][0]}};
      // A sun-path frame (math/sun_path.hpp) keeps its name and local time, in list order.
      if (i < in.light_entries.size() && in.light_entries[i].is_object())
        for (const char* k : {"name", "sun_path", "time"})
          if (in.light_entries[i].contains(k)) what[k] = in.light_entries[i][k];
      Image img = emit(numbered(i), acc, what);
      if (!job.compare_dir.empty()) relit.push_back(std::move(img));
      bar.advance();
    }
    if (in.env) {
      acc.clear();
      accumulate_env(acc);
      emit("env", acc, env_json);
      bar.advance();
    }
    for (const HeldoutEnv& h : in.heldout_envs) {  // --compare: the bake's environment truths
      acc.clear();
      maps.add_environment(h.env, h.intensity, acc);
      json what = {{"index", h.index},
                   {"type", "environment"},
                   {"env", h.env_file},
                   {"env_intensity", h.intensity},
                   {"layout", env_layout_name(h.env.layout)},
                   {"hash", h.env.hash}};
      relit_env.push_back(emit(fmt::format("env-{:04d}", h.index), acc, what));
    }
  }

  // error/<stem>.exr and compare.json's entry for one relit image against its truth; the
  // first --max-rmse failure goes to verify_fail.
  CompareEntry compare_one(const Image& img, const std::string& stem, const std::string& tpath,
                           size_t i, const char* what, std::string& verify_fail) {
    Image truth = read_image(tpath);
    check_bake(truth.meta, maps.bake_hash, tpath);
    if (truth.width != maps.width || truth.height != maps.height)
      throw_input(tpath, "size {}x{}, the model is {}x{}", truth.width, truth.height, maps.width,
                  maps.height);
    CompareStats s = compare_images(img, truth, mask, tpath);
    Image err = error_map(img, truth, mask, tpath);
    err.meta = base_meta;
    err.meta["error_map"] = {{"relit", stem + ".exr"},
                             {"truth", tpath},
                             {"value", "|relit - truth| per channel, 0 on miss pixels"}};
    write_image(path_join(job.out_dir, "error/" + stem + ".exr"), err,
                WriteOptions{PixelType::Float});
    if (job.max_rmse >= 0 && s.rmse > job.max_rmse && verify_fail.empty())
      verify_fail = fmt::format("{} {}: RMSE {:.6g} exceeds --max-rmse {:.6g}", what, i, s.rmse,
                                job.max_rmse);
    return {i, tpath, hash_file(tpath), "error/" + stem + ".exr", s};
  }

  // --compare: error/*.exr and compare.json; returns the --max-rmse failure ("" if none).
  std::string compare_with_truth() {
    std::string verify_fail;
    make_dirs(path_join(job.out_dir, "error"));
    CompareInfo cmp;
    cmp.tool = job.tool;
    cmp.params = params;
    cmp.inputs = in.hashes;
    cmp.mask = in.points ? "hit pixels (A = 1) of " + in.points_path
                         : std::string("all pixels (no points.exr)");
    if (job.max_rmse >= 0) cmp.max_rmse = job.max_rmse;
    for (size_t e = 0; e < relit_env.size(); ++e) {
      const HeldoutEnv& h = in.heldout_envs[e];
      cmp.environments.push_back(compare_one(relit_env[e], fmt::format("env-{:04d}", h.index),
                                             h.truth, h.index, "environment", verify_fail));
    }
    for (size_t i = 0; i < relit.size(); ++i)
      cmp.lights.push_back(compare_one(relit[i], numbered(i),
                                       path_join(job.compare_dir, numbered(i) + ".exr"), i, "light",
                                       verify_fail));
    write_json_file(path_join(job.out_dir, "compare.json"), compare_info_to_json(cmp));
    return verify_fail;
  }
};

}  // namespace

uint64_t relight_memory_estimate(int width, int height, int k, bool points) {
  const uint64_t px = uint64_t(width) * uint64_t(height);
  uint64_t est = 2 * px * uint64_t(k) * 3 * 4;
  if (points) est += 2 * px * 4 * 4;
  return est + 2 * px * 3 * 4;
}

RelightResult run_relight(const RelightJob& job) {
  if (job.sum && !job.compare_dir.empty())
    throw_usage("--compare needs one image per light (--each), not --sum");
  std::optional<ViewSpec> view;
  if (!job.view.empty()) view = parse_view(job.view);
  Inputs in = load_inputs(job);
  check_relight_memory(job, in);
  make_dirs(job.out_dir);
  check_writable_dir(job.out_dir);

  RelightRun run{job, in, *in.model, view};
  if (in.points) run.pmap = block_points(*in.points, in.points_path);
  if (in.points) run.mask = hit_mask(*in.points, in.points_path);
  run.nf = in.nearfield && in.nearfield_points ? &*in.nearfield : nullptr;
  run.nf_dir = in.nearfield && in.nearfield_directional ? &*in.nearfield : nullptr;
  run.params = relight_params(job, in);
  run.base_meta = {{"provenance", provenance_json(job.tool)},
                   {"conventions", conventions_json()},
                   {"params", run.params},
                   {"inputs", in.hashes},
                   {"bake_hash", run.maps.bake_hash}};
  if (in.env) run.env_json = environment_json(job, *in.env);

  Progress bar("relight", in.lights.size() + (in.env ? 1 : 0), job.progress);
  if (job.sum)
    run.relight_sum(bar);
  else
    run.relight_each(bar);
  bar.finish();

  json summary = {{"provenance", provenance_json(job.tool)},
                  {"conventions", conventions_json()},
                  {"params", run.params},
                  {"inputs", in.hashes},
                  {"bake_hash", run.maps.bake_hash},
                  {"outputs", run.outputs}};
  std::string verify_fail;
  if (!job.compare_dir.empty()) {
    verify_fail = run.compare_with_truth();
    summary["compare"] = "compare.json";
  }
  write_json_file(path_join(job.out_dir, "relight.json"), summary);
  RelightResult res;
  res.images = run.images;
  res.summary = summary;
  if (!verify_fail.empty())
    throw Error(Exit::Verify, path_join(job.out_dir, "compare.json"), verify_fail);
  return res;
}

RelightInfo read_relight_info(const std::string& dir) {
  const std::string file = path_join(dir, "relight.json");
  const json j = read_json_file(file);
  if (!j.is_object()) throw_input(file, "not a JSON object");
  RelightInfo r;
  r.params = optional_object(j, "params", file);
  r.bake_hash = optional_string(j, "bake_hash", file).value_or("");
  r.basis = parse_basis(optional_string(r.params, "basis", file).value_or("sh"), file);
  // params.point_model: the near-field model's describe() object, or the seed's sentence.
  const json* pm = optional_field(r.params, "point_model");
  r.point_model =
      pm && pm->is_object() &&
              pm->value("model", std::string()) == point_model_name(PointModel::Nearfield)
          ? PointModel::Nearfield
          : PointModel::Seed;
  return r;
}

}  // namespace pano
