// pano-glview's headless work (gl/glview.hpp).
#include "panorelight/gl/glview.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "panorelight/bake/ray_origin.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/gl/context.hpp"
#include "panorelight/gl/verify.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/envmap.hpp"
#include "panorelight/pack/pack_info.hpp"
#include "panorelight/relight/model.hpp"
#include "panorelight/relight/relight_job.hpp"

namespace pano::gl {

namespace fs = std::filesystem;

int GlviewData::width() const {
  return surface_basis(basis) ? vis.width() : basis == Basis::Cpca ? cpca.width : maps.width;
}
int GlviewData::height() const {
  return surface_basis(basis) ? vis.height() : basis == Basis::Cpca ? cpca.height : maps.height;
}
int GlviewData::k() const {
  if (surface_basis(basis)) return vis.indirect ? vis.indirect->terms : 0;
  return basis == Basis::Cpca ? cpca.terms : maps.k;
}
const std::string& GlviewData::source() const {
  return surface_basis(basis) ? vis.source : basis == Basis::Cpca ? cpca.source : maps.source;
}
const std::string& GlviewData::bake_hash() const {
  return surface_basis(basis)   ? vis.direct.bake_hash
         : basis == Basis::Cpca ? cpca.bake_hash
                                : maps.bake_hash;
}

RelightInputs GlviewData::inputs() const {
  RelightInputs in;
  if (surface_basis(basis)) {
    in.vis = &vis;
    in.cpca_options = cpca_options;
  } else if (basis == Basis::Cpca) {
    in.cpca = &cpca;
    in.cpca_options = cpca_options;
  } else {
    in.maps = &maps;
  }
  in.points = has_points ? &points : nullptr;
  in.nearfield = nearfield ? &*nearfield : nullptr;
  in.seed = has_seed ? &seed : nullptr;
  in.cubes = has_seed ? &cubes : nullptr;
  return in;
}

GlviewData load_glview_data(const GlviewOptions& o, bool need_seed) {
  GlviewData d;
  d.lights = read_lights(o.lights_file);
  if (d.lights.empty() && !o.bench && o.env_file.empty())
    throw_input(o.lights_file, "the light list is empty (and no --env)");
  d.lights_hash = hash_file(o.lights_file);
  std::error_code ec;
  if (!fs::is_directory(o.maps_dir, ec))
    throw_io(o.maps_dir, "no such folder (want OUT/pack or OUT/fit)");
  d.basis = model_basis(o.maps_dir);
  if (d.basis == Basis::Traced && !o.env_file.empty())
    throw_input(o.maps_dir,
                "a traced model's environments are not relit in GL (--env {}): its peak lights "
                "and the latlong:16x32 splat would need 512+ shadow maps a frame (relight it "
                "with pano-relight)",
                o.env_file);
  if (surface_basis(d.basis)) {
    d.vis = load_vis(o.maps_dir);
    d.cpca_options = o.cpca;
    need_seed = false;
  } else if (d.basis == Basis::Cpca) {
    d.cpca = load_cpca_model(o.maps_dir);
    d.cpca_options = o.cpca;
    need_seed = false;
  } else {
    d.maps = load_shmaps(o.maps_dir);
  }
  const std::string pf = (fs::path(o.maps_dir) / "points.exr").string();
  if (fs::exists(pf, ec)) {
    d.points = read_image(pf);
    d.has_points = true;
  } else if (d.basis == Basis::Traced) {
    d.points = traced_points(d.vis.direct);  // P from the depth, as the traced pass uses it
    d.has_points = true;
  }
  bool point_lights = o.bench;
  for (const Light& l : d.lights) point_lights |= l.type == LightType::Point;
  if (o.path == RenderPath::Seed && o.point_model == PointModel::Nearfield)
    throw_usage("--point-model nearfield relights on the modern path (--path seed is the seed's)");
  if (o.path == RenderPath::Modern)
    if (auto m = load_point_model(o.maps_dir, o.point_model, point_lights, d.bake_hash(), d.width(),
                                  d.height()))
      d.nearfield.emplace(std::move(*m));
  for (const Light& l : d.lights)
    if (l.type == LightType::Point && !d.has_points && !d.nearfield)
      throw_input(pf, "the light list has point lights but the maps folder has no points.exr");
  if (need_seed) {
    std::optional<PackInfo> pack;
    if (fs::exists(fs::path(o.maps_dir) / "pack.json", ec)) pack = read_pack_info(o.maps_dir);
    d.seed = pack && pack->format == PackFormat::U8 ? load_seed_maps(*pack, o.maps_dir)
                                                    : seed_maps_from_float(d.maps);
    d.cubes = o.ycube_dir.empty() ? make_seed_cubes(d.maps.k, o.cube_size, true)
                                  : load_seed_cubes(o.ycube_dir, d.maps.k);
    d.has_seed = true;
  }
  return d;
}

Light bench_light(const GlviewData& d, LightType type) {
  for (const Light& l : d.lights)
    if (l.type == type) return l;
  Light l;
  l.type = type;
  if (type == LightType::Directional) {
    l.direction = glm::dvec3(1, 1, 1) / std::sqrt(3.0);
    return l;
  }
  glm::dvec3 c(0);
  double n = 0;
  if (d.has_points) {
    const Image& P = d.points;
    const int ix = P.channel_index("P.X"), iy = P.channel_index("P.Y"), iz = P.channel_index("P.Z"),
              ia = P.channel_index("A");
    if (ix >= 0 && iy >= 0 && iz >= 0 && ia >= 0)
      for (size_t p = 0; p < P.npixels(); ++p) {
        const float* v = &P.data[p * P.nch()];
        if (v[ia] <= 0.5f) continue;
        c += glm::dvec3(v[ix], v[iy], v[iz]);
        n += 1;
      }
  }
  l.position = (n > 0 ? c / n : c) + glm::dvec3(0, 0.5, 0);
  return l;
}

Image traced_points(const DirectVisibility& d) {
  Image img(d.width, d.height, {"P.X", "P.Y", "P.Z", "A"});
  for (size_t p = 0; p < d.count(); ++p) {
    if (!d.hit[p]) continue;
    const int x = int(p % size_t(d.width)), y = int(p / size_t(d.width));
    const RayStart rs =
        ray_start(d.eye, d.pano.pixel_direction(x, y), d.depth[p], d.ng[p], d.diagonal);
    for (int c = 0; c < 3; ++c) img.data[p * 4 + size_t(c)] = rs.p[c];
    img.data[p * 4 + 3] = 1.0f;
  }
  return img;
}

namespace {

const char* type_name(LightType t) {
  return t == LightType::Point ? "point" : "directional";
}

void write_screenshot(const std::string& path, Image frame, const GlviewOptions& o,
                      const GlviewData& d, const std::string& tool) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  frame.meta =
      json{{"provenance", provenance_json(tool)},
           {"conventions", conventions_json()},
           {"params",
            {{"path", render_path_name(o.path)},
             {"light", d.lights.empty() ? json{{"type", "environment"}, {"file", o.env_file}}
                                        : lights_to_json({d.lights.front()})["lights"][0]},
             {"basis", basis_name(d.basis)},
             {"k", d.k()}}},
           {"inputs",
            {{"maps", o.maps_dir},
             {"maps_source", d.source()},
             {"bake_hash", d.bake_hash()},
             {"lights_hash", d.lights_hash}}}};
  if (ext == ".exr")
    write_image(path, frame, WriteOptions{PixelType::Float});
  else if (ext == ".png")
    write_preview_png(path, frame);
  else
    throw_usage("--screenshot {}: the name must end in .exr or .png", path);
}

}  // namespace

void run_headless(const GlviewOptions& o, const std::string& tool,
                  const std::function<void(const std::string&)>& out) {
  if (!o.screenshot.empty()) {
    std::string ext = fs::path(o.screenshot).extension().string();
    if (ext != ".exr" && ext != ".png" && ext != ".EXR" && ext != ".PNG")
      throw_usage("--screenshot {}: the name must end in .exr or .png", o.screenshot);
  }
  if (!o.verify_dir.empty()) {
    std::error_code ec;
    if (!fs::is_directory(o.verify_dir, ec)) throw_io(o.verify_dir, "no such folder");
  }
  if (!o.env_file.empty() && o.path == RenderPath::Seed)
    throw_usage("--env relights on the modern path only (the seed's passes are per light)");
  const bool need_seed = o.path == RenderPath::Seed || o.bench;
  GlviewData d = load_glview_data(o, need_seed);
  // A reference relit with another point-light model is refused by name.
  if (!o.verify_dir.empty()) {
    const std::string rj = path_join(o.verify_dir, "relight.json");
    bool points = false;
    for (const Light& L : d.lights) points |= L.type != LightType::Directional;
    const PointModel gl_model =
        o.path == RenderPath::Modern && d.nearfield ? PointModel::Nearfield : PointModel::Seed;
    std::error_code ec;
    if (points && fs::exists(rj, ec)) {
      const PointModel ref_model = read_relight_info(o.verify_dir).point_model;
      if (ref_model != gl_model)
        throw_input(rj,
                    "relights point lights with the {} model, these GL frames with the {} "
                    "model ({} path{}): verify against pano-relight --point-model {}",
                    point_model_name(ref_model), point_model_name(gl_model),
                    render_path_name(o.path),
                    gl_model == PointModel::Seed && o.path == RenderPath::Modern
                        ? fmt::format(", no {} in {}", kPointLightFile, o.maps_dir)
                        : std::string(),
                    point_model_name(gl_model));
    }
  }
  if (d.basis != Basis::Sh && o.path == RenderPath::Seed)
    throw_usage("--path seed relights SH maps only; {} holds a {} model (use --path modern)",
                o.maps_dir, basis_name(d.basis));
  HeadlessContext ctx;
  Relighter r(d.inputs());
  const std::string renderer = gl_description();
  // Frames: every light in file order.
  bool all_ok = true;
  FrameCheck worst;
  std::string worst_file;
  size_t worst_frame = 0;
  double worst_ratio = -1;
  const bool frames = !o.verify_dir.empty() || !o.screenshot.empty() || !o.bench;
  // One --bench line: {"bench": "glview", basis, path, light, size, k, frames, timings, renderer}.
  auto bench_line = [&](const std::string& path, const std::string& light, int n, double spf) {
    return json{{"bench", "glview"},
                {"basis", basis_name(r.basis())},
                {"path", path},
                {"light", light},
                {"width", r.width()},
                {"height", r.height()},
                {"k", r.k()},
                {"frames", n},
                {"ms_per_frame", spf * 1e3},
                {"fps", 1.0 / spf},
                {"renderer", renderer}};
  };
  // Compares frame `i` with `ref_file` at tolerance tol(peak of the reference).
  // `nearfield`: a near-field point light's frame, checked by nearfield_frame_check (verify.hpp)
  // unless --tolerance gives one bound for every pixel.
  std::string worst_note;
  auto verify = [&](json& line, const Image& frame, size_t i, const std::string& ref_file,
                    const std::function<double(double)>& tol_of, bool nearfield = false) {
    Image ref = read_image(ref_file);
    const double peak = image_peak(ref);
    const double tol = o.tolerance > 0 ? o.tolerance * peak : tol_of(peak);
    FrameCheck c;
    std::string note;
    json extra = json::object();
    if (r.traced()) {  // with --tolerance too: its bound per pixel, the same edge allowance
      const NearFieldCheck n = traced_frame_check(frame, ref, tol, ref_file);
      c = n.frame;
      c.ok = n.ok;
      extra = {{"pixels_over", n.over},
               {"pixels", n.pixels},
               {"pixels_allowed", n.allowed},
               {"edge_fraction", kTracedEdgeFraction},
               {"shadow_maps",
                {{"sun", kSunMapSize},
                 {"cube_face", kCubeMapSize},
                 {"normal_offset_texels", kShadowNormalOffset},
                 {"depth_bias_texels", kShadowDepthBias}}}};
      note = fmt::format(
          " ({} of {} pixels over the tolerance, {} allowed: shadow-map edges, {:.3g}% of the "
          "frame; RMSE {:.6g})",
          n.over, n.pixels, n.allowed, 100 * kTracedEdgeFraction, n.frame.rmse);
    } else if (nearfield && !(o.tolerance > 0)) {
      const NearFieldCheck n = nearfield_frame_check(frame, ref, ref_file);
      c = n.frame;
      c.ok = n.ok;
      extra = {{"pixels_over", n.over}, {"pixels", n.pixels}, {"pixels_allowed", n.allowed}};
      note = fmt::format(" ({} of {} pixels over the tolerance, {} allowed; RMSE {:.6g})", n.over,
                         n.pixels, n.allowed, n.frame.rmse);
    } else {
      c = compare_frame(frame, ref, tol, ref_file);
    }
    line["verify"] = {{"reference", ref_file},
                      {"ok", c.ok},
                      {"tolerance", c.tolerance},
                      {"max_error", c.max_error},
                      {"rmse", c.rmse},
                      {"ref_peak", c.peak},
                      {"worst_pixel", {c.x, c.y}},
                      {"worst_channel", std::string(1, "RGB"[c.channel])},
                      {"gl_value", c.gl_value},
                      {"ref_value", c.ref_value}};
    line["verify"].update(extra);
    double ratio = c.max_error / std::max(c.tolerance, 1e-300);
    if (c.ok) ratio = std::min(ratio, 1.0);  // a passing frame never outranks a failing one
    if (!c.ok) all_ok = false;
    if (ratio > worst_ratio) {  // a failing frame has ratio > 1
      worst_ratio = ratio;
      worst = c;
      worst_file = ref_file;
      worst_frame = i;
      worst_note = note;
    }
  };
  std::vector<float> env_w;
  if (!o.env_file.empty()) {
    const EnvImage env = read_env_image(o.env_file);
    env_w = r.environment_weights(env, 1.0);
  }
  const Image* pts = d.has_points ? &d.points : nullptr;
  // The tolerance of light L's frame at reference peak `peak` (verify.hpp).
  auto light_tolerance = [&](const Light& L, double peak) {
    if (r.traced() && r.vis_indirect() &&
        !(L.type == LightType::Point && r.point_model(o.path) == PointModel::Nearfield))
      return cpca_frame_tolerance(*d.vis.indirect, L, peak, r.vis_indirect()->filters(L), pts);
    if (r.traced()) return frame_tolerance(RenderPath::Modern, L, peak, nullptr, nullptr, nullptr);
    if (L.type == LightType::Point && r.point_model(o.path) == PointModel::Nearfield)
      return frame_tolerance(RenderPath::Modern, L, peak, nullptr, nullptr, nullptr);
    if (r.vis_indirect())  // the direct part needs no more than the modern bound
      return cpca_frame_tolerance(*d.vis.indirect, L, peak, r.vis_indirect()->filters(L), pts);
    if (r.vis()) return frame_tolerance(RenderPath::Modern, L, peak, nullptr, nullptr, nullptr);
    return r.cpca() ? cpca_frame_tolerance(d.cpca, L, peak, r.cpca()->filters(L), pts)
                    : frame_tolerance(o.path, L, peak, d.has_seed ? &d.seed : nullptr,
                                      d.has_seed ? &d.cubes : nullptr, pts);
  };
  if (o.sum && frames) {
    r.render_sum(o.path, d.lights, env_w.empty() ? nullptr : &env_w);
    Image frame = r.read_frame();
    json line{{"frame", 0},
              {"path", render_path_name(o.path)},
              {"light", "sum"},
              {"lights", d.lights.size()},
              {"peak", image_peak(frame)}};
    if (!env_w.empty()) line["env"] = o.env_file;
    bool nf = false;
    for (const Light& L : d.lights)
      nf |= L.type == LightType::Point && r.point_model(o.path) == PointModel::Nearfield;
    if (!o.verify_dir.empty())
      verify(
          line, frame, 0, path_join(o.verify_dir, "sum.exr"),
          [&](double peak) {
            double tol = 1e-3 * peak;
            for (const Light& L : d.lights)
              tol += std::max(0.0, light_tolerance(L, peak) - 1e-3 * peak);
            return std::max(tol, 1e-6);
          },
          nf);
    if (!o.screenshot.empty()) write_screenshot(o.screenshot, frame, o, d, tool);
    out(line.dump());
  }
  for (size_t i = 0; frames && !o.sum && i < d.lights.size(); ++i) {
    const Light& L = d.lights[i];
    r.render(o.path, L);
    Image frame = r.read_frame();
    json line{{"frame", i},
              {"path", render_path_name(o.path)},
              {"light", type_name(L.type)},
              {"peak", image_peak(frame)}};
    if (!o.verify_dir.empty()) {
      const bool nf = L.type == LightType::Point && r.point_model(o.path) == PointModel::Nearfield;
      verify(
          line, frame, i, verify_reference_path(o.verify_dir, i),
          [&](double peak) { return light_tolerance(L, peak); }, nf);
    }
    if (i == 0 && !o.screenshot.empty()) write_screenshot(o.screenshot, frame, o, d, tool);
    out(line.dump());
  }
  // The environment (--env): one frame after the lights, verified against DIR/env.exr
  // (pano-relight --env's image) at the modern path's tolerance (no texture filtering).
  if (frames && !o.sum && !env_w.empty()) {
    const size_t i = d.lights.size();
    r.render_environment(o.path, env_w);
    Image frame = r.read_frame();
    json line{{"frame", i},
              {"path", render_path_name(o.path)},
              {"light", "environment"},
              {"env", o.env_file},
              {"peak", image_peak(frame)}};
    if (!o.verify_dir.empty())
      verify(line, frame, i, path_join(o.verify_dir, "env.exr"), [&](double peak) {
        return frame_tolerance(RenderPath::Modern, Light{}, peak, nullptr, nullptr, nullptr);
      });
    if (i == 0 && !o.screenshot.empty()) write_screenshot(o.screenshot, frame, o, d, tool);
    out(line.dump());
  }
  if (o.bench && !env_w.empty()) {
    int n = o.bench_frames;
    if (n <= 0)
      n = int(std::clamp(1.0 / std::max(r.time_environment(env_w, 3), 1e-6), 10.0, 2000.0));
    const double spf = r.time_environment(env_w, n);
    out(bench_line("modern", "environment", n, spf).dump());
  }
  if (o.bench) {
    for (RenderPath p : {RenderPath::Modern, RenderPath::Seed}) {
      if (!r.has_path(p)) continue;
      for (LightType t : {LightType::Directional, LightType::Point}) {
        if (t == LightType::Point && !d.has_points) continue;
        Light L = bench_light(d, t);
        // CPCA directional: both variants (the buffer of values, the texture lookups).
        std::vector<CpcaDirectional> variants{CpcaDirectional::Buffer};
        if (r.cpca() && t == LightType::Directional)
          variants = {CpcaDirectional::Buffer, CpcaDirectional::Lookup};
        const CpcaDirectional chosen = r.cpca() ? r.cpca()->directional() : variants[0];
        for (CpcaDirectional v : variants) {
          if (r.cpca()) r.cpca()->set_directional(v);
          int n = o.bench_frames;
          if (n <= 0) {
            double probe = r.time_frames(p, L, 3);
            n = int(std::clamp(1.0 / std::max(probe, 1e-6), 10.0, 2000.0));
          }
          double spf = r.time_frames(p, L, n);
          json b = bench_line(render_path_name(p), type_name(t), n, spf);
          if (t == LightType::Point) {
            b["point_model"] = point_model_name(r.point_model(p));
            if (p == RenderPath::Modern && r.nearfield())
              b["nearfield"] = {{"model", r.nearfield()->describe()},
                                {"gpu_bytes", r.nearfield()->buffer_bytes()}};
          }
          if (r.traced()) {
            b["traced"] = {{"triangles", r.traced()->triangles()},
                           {"masked_triangles", r.traced()->masked_triangles()},
                           {"sun_map", kSunMapSize},
                           {"cube_face", kCubeMapSize},
                           {"texture_bytes", r.traced()->texture_bytes()}};
            if (d.vis.indirect) b["clusters"] = d.vis.indirect->clusters;
          }
          if (r.vis()) {
            b["vis"] = {{"grid", r.vis()->grid()},
                        {"lights", r.vis()->lights()},
                        {"texture_bytes", r.vis()->texture_bytes()}};
            if (d.vis.indirect) b["clusters"] = d.vis.indirect->clusters;
          }
          if (r.cpca()) {
            const CpcaGlLayout& lay = r.cpca()->layout();
            b["clusters"] = d.cpca.clusters;
            b["variant"] = t == LightType::Point ? "lookup" : cpca_directional_name(v);
            b["textures"] = {{"coefficients", lay.coeff_format},
                             {"colour", lay.colour_format},
                             {"functions", lay.function_format},
                             {"function_layers", lay.function_layers},
                             {"max_layers", lay.max_layers},
                             {"bytes", lay.texture_bytes},
                             {"srgb_decode_error", lay.srgb_decode_error}};
          }
          out(b.dump());
        }
        if (r.cpca()) r.cpca()->set_directional(chosen);
      }
    }
  }
  if (!all_ok)
    throw Error(
        Exit::Verify, worst_file,
        fmt::format("frame {} ({} path) disagrees with the CPU image: worst pixel ({}, {}) "
                    "channel {}: GL {} vs reference {}, error {:.6g} > tolerance {:.6g}{}",
                    worst_frame, render_path_name(o.path), worst.x, worst.y, "RGB"[worst.channel],
                    worst.gl_value, worst.ref_value, worst.max_error, worst.tolerance, worst_note));
}

}  // namespace pano::gl
