// The report's WebGL2 viewer: its data folder per scene and its page (report/viewer.hpp).
#include "panorelight/report/viewer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <set>

#include "panorelight/bake/occluders.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/fit/direct_vis.hpp"
#include "panorelight/gl/brdf_glsl.hpp"
#include "panorelight/gl/glsl_version.hpp"
#include "panorelight/gl/grid_glsl.hpp"
#include "panorelight/gl/light_glsl.hpp"
#include "panorelight/gl/sh_glsl.hpp"
#include "panorelight/gl/visibility_glsl.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/pack/pack.hpp"
#include "panorelight/report/report_data.hpp"
#include "panorelight/report/report_html.hpp"

namespace fs = std::filesystem;

namespace pano {

using json = nlohmann::ordered_json;

static_assert(std::endian::native == std::endian::little, "the float32 files are little-endian");

namespace {

// The models the page offers: u8 SH, cpca, vis and traced packs of the scene's panorama (main
// pack, the recommendation, every cpca, vis and traced pack), in evaluation order.
std::vector<size_t> viewer_models(const OutData& d) {
  std::vector<size_t> r;
  for (size_t i = 0; i < d.evals.size(); ++i) {
    const MapsEval& e = d.evals[i];
    if (!e.info.pack || e.info.pack->format != PackFormat::U8) continue;
    if (e.info.pack->width != d.width || e.info.pack->height != d.height) continue;
    // The bases the page relights (a basis added later is left out until it has a path).
    if (e.basis != Basis::Sh && e.basis != Basis::Cpca && e.basis != Basis::Vis &&
        e.basis != Basis::Traced)
      continue;
    const bool wanted = int(i) == d.main_pack || int(i) == d.best_eval || e.basis != Basis::Sh;
    if (wanted) r.push_back(i);
  }
  return r;
}

// A held-out light as the page takes it; null for what the page cannot relight (spot, rect,
// range-limited lights: the held-out lists have none).
json grid_json(const FitGridInfo& g) {
  return {
      {"spec", g.spec}, {"n_theta", g.n_theta}, {"n_phi", g.n_phi}, {"hemisphere", g.hemisphere}};
}

json light_json(const Light& l) {
  json j;
  if (l.type == LightType::Directional) {
    j["type"] = "directional";
    j["direction"] = {l.direction.x, l.direction.y, l.direction.z};
  } else {
    if (l.spot || l.rect || l.range > 0) return nullptr;
    j["type"] = "point";
    j["position"] = {l.position.x, l.position.y, l.position.z};
    j["falloff"] = gl::falloff_code(l.falloff);  // light_glsl.hpp's uFalloff
  }
  j["color"] = {l.color.x, l.color.y, l.color.z};
  j["intensity"] = l.intensity;
  return j;
}

// The intersection map (P.X P.Y P.Z A) as little-endian float32 RGBA: the same values.
std::string points_bytes(const Image& pts, const std::string& bake_dir) {
  const int ci[4] = {pts.channel_index("P.X"), pts.channel_index("P.Y"), pts.channel_index("P.Z"),
                     pts.channel_index("A")};
  for (int c : ci)
    if (c < 0) throw_input(path_join(bake_dir, "points.exr"), "needs channels P.X P.Y P.Z A");
  std::vector<float> v(pts.npixels() * 4);
  for (size_t p = 0; p < pts.npixels(); ++p)
    for (int c = 0; c < 4; ++c)
      v[p * 4 + size_t(c)] = pts.data[p * size_t(pts.nch()) + size_t(ci[c])];
  std::string b(v.size() * sizeof(float), '\0');
  std::memcpy(b.data(), v.data(), b.size());
  return b;
}

// emissive.exr's values as little-endian float32 R G B; "" when zero everywhere.
std::string emissive_bytes(const std::vector<float>& e) {
  if (std::all_of(e.begin(), e.end(), [](float v) { return v == 0.0f; })) return {};
  std::string b(e.size() * sizeof(float), '\0');
  std::memcpy(b.data(), e.data(), b.size());
  return b;
}

// The page's decode of an SH or cpca pack: its files (as the page loads them, under `prefix`)
// and pack.json's codes.
json codes_json(const PackInfo& p, const std::string& prefix) {
  json m;
  m["basis"] = p.basis == Basis::Sh ? "sh" : "cpca";
  json files = json::array();
  uint64_t loaded = 0;
  for (const PackFile& f : p.files) {
    files.push_back({{"name", prefix + f.name}, {"bytes", f.bytes}, {"hash", f.hash}});
    loaded += f.bytes;
  }
  m["files"] = files;
  m["loaded_bytes"] = loaded;
  if (p.basis == Basis::Sh) {
    m["k"] = p.k;
    m["layout"] = p.layout;
    json maps = json::array();
    for (const PackMap& pm : p.maps)
      maps.push_back({{"file", prefix + pm.file},
                      {"channel", pm.channel},
                      {"scale", pm.scale},
                      {"bias", pm.bias}});
    m["maps"] = maps;
  } else {
    const PackCpcaCodes& c = *p.cpca_codes;
    m["clusters"] = p.clusters;
    m["terms"] = p.terms;
    m["grid"] = grid_json(*p.grid);
    m["cluster_bits"] = c.cluster_bits;
    m["colour_scale"] = c.colour_scale;
    m["colour_transfer"] = c.colour_transfer;
    m["function_codes"] = c.function_codes;
  }
  return m;
}

// A byte string as an 8-bit grey PNG `kRowBytes` wide (the last row padded with zeros): the same
// bytes, zlib-compressed, which the page inflates back.
constexpr int kRowBytes = 4096;
void write_bytes_png(const std::string& path, const uint8_t* b, size_t n) {
  const size_t rows = std::max<size_t>(1, (n + kRowBytes - 1) / kRowBytes);
  std::vector<uint16_t> q(rows * kRowBytes, 0);
  std::copy(b, b + n, q.begin());
  write_png_raw(path, kRowBytes, int(rows), 1, 8, q, 6);
}

// A vis pack: direct.bin's per-pixel surface and visibility bits written as PNGs of their
// bytes (direct.bin is zstd, which a browser cannot inflate): the values the CPU relights with.
// The indirect cpca pack's files are copied as they are.
// direct.bin's per-pixel surface as gl/vis_gl.cpp's surface layers, 5 × 4 floats a pixel (n hit,
// n_g specular, v metallic, base colour α², f0 0), written as direct-surface.png of its bytes.
void write_surface_png(const DirectVisibility& dv, const std::string& dpath,
                       const std::string& dir) {
  const size_t P = dv.count();
  if (dv.hit.size() != P || dv.n.size() != P || dv.ng.size() != P || dv.v.size() != P ||
      dv.brdf.size() != P)
    throw_input(dpath, "inconsistent surface");
  std::vector<float> surf(P * 20, 0.0f);
  for (size_t i = 0; i < P; ++i) {
    const BrdfParams& b = dv.brdf[i];
    const glm::vec3 a[5] = {dv.n[i], dv.ng[i], dv.v[i], b.base_color, b.f0};
    const float w[5] = {dv.hit[i] ? 1.0f : 0.0f, b.specular, b.metallic, b.alpha2, 0.0f};
    for (size_t k = 0; k < 5; ++k) {
      float* r = &surf[i * 20 + k * 4];
      r[0] = a[k].x, r[1] = a[k].y, r[2] = a[k].z, r[3] = w[k];
    }
  }
  write_bytes_png(path_join(dir, "direct-surface.png"),
                  reinterpret_cast<const uint8_t*>(surf.data()), surf.size() * sizeof(float));
}

const char* kSurfaceEncoding =
    "8-bit grey PNGs of bytes, 4096 a row: direct.bin's surface as little-endian float32, 20 a "
    "pixel (n, hit, n_g, specular, v, metallic, base colour, alpha2, f0, 0)";

// The vis or traced pack's indirect cpca model (copied as stored) into `m`, its files into
// `files` and `loaded`.
void indirect_json(const MapsEval& e, json& m, json& files, uint64_t& loaded) {
  const PackInfo& p = *e.info.pack;
  m["indirect"] = nullptr;
  if (p.indirect.empty()) return;
  const PackInfo ind = read_pack_info(path_join(e.dir, p.indirect));
  if (ind.basis != Basis::Cpca || ind.format != PackFormat::U8 || !ind.cpca_codes || !ind.grid)
    throw_input(path_join(e.dir, p.indirect), "the viewer reads u8 cpca indirect models");
  json in = codes_json(ind, p.indirect + "/");
  for (const json& f : in["files"]) files.push_back(f);
  loaded += in["loaded_bytes"].get<uint64_t>();
  m["indirect"] = in;
}

// A vis pack: direct.bin's per-pixel surface and visibility bits written as PNGs of their
// bytes (direct.bin is zstd, which a browser cannot inflate): the values the CPU relights with.
// The indirect cpca pack's files are copied as they are.
json vis_json(const MapsEval& e, const std::string& dir) {
  const PackInfo& p = *e.info.pack;
  const std::string dpath = path_join(e.dir, kDirectVisFile);
  const DirectVisibility dv = read_direct_visibility(dpath);
  if (!p.grid || p.grid->n_theta <= 0 || p.grid->n_phi <= 0)
    throw_input(e.dir, "the viewer relights vis models on lat-long grids only");
  if (dv.bits.size() != dv.count() * dv.bytes_per_pixel)
    throw_input(dpath, "inconsistent vis model");
  write_surface_png(dv, dpath, dir);
  write_bytes_png(path_join(dir, "direct-bits.png"), dv.bits.data(), dv.bits.size());
  json m;
  m["basis"] = "vis";
  m["grid"] = grid_json(*p.grid);
  m["bytes_per_pixel"] = dv.bytes_per_pixel;
  json dirs = json::array();
  for (const glm::dvec3& l : dv.grid.dirs) {  // the CPU's float directions
    const glm::vec3 f(l);
    dirs.push_back(f.x), dirs.push_back(f.y), dirs.push_back(f.z);
  }
  m["dirs"] = dirs;
  m["direct"] = {{"surface", "direct-surface.png"},
                 {"bits", "direct-bits.png"},
                 {"row_bytes", kRowBytes},
                 {"encoding", std::string(kSurfaceEncoding) +
                                  "; and direct.bin's visibility bits as stored (pixel-major, "
                                  "bytes_per_pixel a pixel): the values the CPU relights with"}};
  uint64_t loaded = fs::file_size(path_join(dir, "direct-surface.png")) +
                    fs::file_size(path_join(dir, "direct-bits.png"));
  json files = json::array({{{"name", "direct-surface.png"}}, {{"name", "direct-bits.png"}}});
  indirect_json(e, m, files, loaded);
  m["files"] = files;
  m["loaded_bytes"] = loaded;
  return m;
}

// Bytes as a file of the viewer's (written here, not copied); its size into `loaded`.
void write_viewer_file(const std::string& dir, const std::string& name, const void* b, size_t n,
                       json& files, uint64_t& loaded) {
  write_file_atomic(path_join(dir, name), std::string(static_cast<const char*>(b), n));
  files.push_back({{"name", name}});
  loaded += n;
}

const char* wrap_name(Wrap w) {
  return w == Wrap::Clamp ? "clamp" : w == Wrap::Mirror ? "mirror" : "repeat";
}

// A traced pack: the surface as vis_json's, depth (the eye ray's t, float32 bytes in a PNG) with
// the eye, the diagonal and the panorama's orientation, from which the page computes P and the
// bake's shadow-ray origins (bake/ray_origin.hpp, in double as ray_start: 4 bytes a pixel
// instead of 24 for P and o as float32); the occluder proxy (occluders.bin is meshopt-encoded)
// as plain little-endian arrays and its masks as 8-bit PNGs; the indirect cpca pack as stored.
json traced_json(const MapsEval& e, const std::string& dir) {
  const std::string dpath = path_join(e.dir, kDirectVisFile);
  const DirectVisibility dv = read_direct_visibility(dpath);
  if (!dv.traced || dv.depth.size() != dv.count()) throw_input(dpath, "not a traced model");
  write_surface_png(dv, dpath, dir);
  write_bytes_png(path_join(dir, "direct-depth.png"),
                  reinterpret_cast<const uint8_t*>(dv.depth.data()), dv.depth.size() * 4);
  json m;
  m["basis"] = "traced";
  m["direct"] = {{"surface", "direct-surface.png"},
                 {"depth", "direct-depth.png"},
                 {"row_bytes", kRowBytes},
                 {"encoding", std::string(kSurfaceEncoding) +
                                  "; and direct.bin's depth t (float32, +inf on a miss)"}};
  m["eye"] = {dv.eye.x, dv.eye.y, dv.eye.z};
  m["diagonal"] = dv.diagonal;
  json R = json::array();  // world-from-panorama, column-major (panorama.hpp)
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) R.push_back(dv.pano.orientation[c][r]);
  m["orientation"] = R;
  m["ray_start"] =
      "P = E + t V (double; V = the pixel's direction at its centre, panorama.hpp), "
      "o = P + eps N_g with eps = 1e-4f * max(t, 0.01f * diagonal) (float), both rounded to float";
  uint64_t loaded = fs::file_size(path_join(dir, "direct-surface.png")) +
                    fs::file_size(path_join(dir, "direct-depth.png"));
  json files = json::array({{{"name", "direct-surface.png"}}, {{"name", "direct-depth.png"}}});

  const std::string opath = path_join(e.dir, kOccludersFile);
  const OccluderProxy px = read_occluders(opath, dv.bake_hash);
  static_assert(sizeof(MaskedVertex) == 24, "masked vertices: p, uv, alpha as 6 floats");
  json proxy;
  proxy["triangles"] = px.triangles();
  proxy["masked_triangles"] = px.masked_triangles();
  write_viewer_file(dir, "proxy-positions.f32", px.positions.data(), px.positions.size() * 12,
                    files, loaded);
  write_viewer_file(dir, "proxy-indices.u32", px.indices.data(), px.indices.size() * 4, files,
                    loaded);
  json ranges = json::array(), materials = json::array(), masks = json::array();
  if (px.masked_triangles()) {
    // The masked triangles' indices grouped by material (as gl/traced_gl.cpp draws them).
    std::vector<uint32_t> idx;
    for (uint32_t mt = 0; mt < px.masked_materials.size(); ++mt) {
      const size_t first = idx.size();
      for (size_t t = 0; t < px.masked_triangles(); ++t)
        if (px.masked_material[t] == mt)
          for (int k = 0; k < 3; ++k) idx.push_back(px.masked_indices[t * 3 + size_t(k)]);
      if (idx.size() > first)
        ranges.push_back({{"material", mt}, {"first", first}, {"count", idx.size() - first}});
    }
    write_viewer_file(dir, "proxy-masked-vertices.f32", px.masked_vertices.data(),
                      px.masked_vertices.size() * sizeof(MaskedVertex), files, loaded);
    write_viewer_file(dir, "proxy-masked-indices.u32", idx.data(), idx.size() * 4, files, loaded);
    for (const MaskedMaterial& mm : px.masked_materials) {
      if (mm.mask >= int32_t(px.masks.size())) throw_input(opath, "a mask index out of range");
      materials.push_back({{"cutoff", mm.cutoff}, {"mask", mm.mask}});
    }
    for (size_t i = 0; i < px.masks.size(); ++i) {
      const Texture& t = px.masks[i];
      if (t.channels != 1 || t.data.size() != size_t(t.width) * size_t(t.height))
        throw_input(opath, "an occluder mask of {} channels", t.channels);
      std::vector<uint16_t> q(t.data.size());  // u8 on disk: the same bytes
      for (size_t k = 0; k < q.size(); ++k)
        q[k] = uint16_t(std::lround(std::clamp(t.data[k], 0.0f, 1.0f) * 255.0f));
      const std::string name = fmt::format("proxy-mask{:02d}.png", i);
      write_png_raw(path_join(dir, name), t.width, t.height, 1, 8, q, 6);
      files.push_back({{"name", name}});
      loaded += fs::file_size(path_join(dir, name));
      masks.push_back({{"file", name},
                       {"width", t.width},
                       {"height", t.height},
                       {"nearest", t.nearest},
                       {"wrap_s", wrap_name(t.wrap_s)},
                       {"wrap_t", wrap_name(t.wrap_t)}});
    }
  }
  proxy["positions"] = "proxy-positions.f32";
  proxy["indices"] = "proxy-indices.u32";
  proxy["masked_vertices"] = px.masked_triangles() ? json("proxy-masked-vertices.f32") : json();
  proxy["masked_indices"] = px.masked_triangles() ? json("proxy-masked-indices.u32") : json();
  proxy["ranges"] = ranges;
  proxy["materials"] = materials;
  proxy["masks"] = masks;
  proxy["encoding"] =
      "occluders.bin decoded: little-endian float32 x y z per opaque vertex, uint32 3 per "
      "triangle; masked vertices float32 x y z u v alpha, their indices grouped by material "
      "(ranges: first, count in indices); masks 8-bit grey PNGs, row 0 = v 0";
  m["proxy"] = proxy;
  m["shadow"] = {{"sun_map", gl::kSunMapSize},
                 {"cube_map", gl::kCubeMapSize},
                 {"normal_offset", gl::kShadowNormalOffset},
                 {"depth_bias", gl::kShadowDepthBias}};
  indirect_json(e, m, files, loaded);
  m["files"] = files;
  m["loaded_bytes"] = loaded;
  return m;
}

json model_json(const MapsEval& e, const std::string& id, const std::string& dir) {
  const PackInfo& p = *e.info.pack;
  json m;
  m["id"] = id;
  m["label"] = e.name;
  m["folder"] = e.label;
  m["format"] = pack_format_name(p.format);
  m["bytes"] = e.bytes;  // every byte the model needs (ModelInfo::bytes)
  m.update(e.basis == Basis::Vis      ? vis_json(e, dir)
           : e.basis == Basis::Traced ? traced_json(e, dir)
                                      : codes_json(p, ""));
  json lights = json::array();
  for (const CompareStats& s : e.lights)
    lights.push_back({{"psnr", num_or_null(s.psnr)},
                      {"srgb_psnr", num_or_null(s.srgb_psnr)},
                      {"rel_rmse", num_or_null(s.rel_rmse)}});
  m["heldout"] = lights;  // no timings: the same report data give the same viewer bytes
  return m;
}

void check_viewer_model(const MapsEval& e) {
  const PackInfo& p = *e.info.pack;
  if (e.basis == Basis::Vis || e.basis == Basis::Traced) return;  // their _json check the files
  if (e.basis == Basis::Sh && p.layout != "rgb")
    throw_input(e.dir, "the viewer reads SH packs of layout rgb, not {}", p.layout);
  if (e.basis == Basis::Cpca) {
    if (!p.cpca_codes || !p.grid) throw_input(e.dir, "cpca pack without its codes or grid");
    if (p.grid->n_theta <= 0 || p.grid->n_phi <= 0)
      throw_input(e.dir, "the viewer relights cpca models on lat-long grids only, not {}",
                  p.grid->spec);
  }
}

}  // namespace

json write_viewer_scene(const OutData& d, size_t si, const std::string& report_dir) {
  const std::string rel = fmt::format("viewer/s{}", si);
  const std::string dir = path_join(report_dir, rel);
  std::error_code ec;
  fs::remove_all(dir, ec);  // the viewer's data belong to the report: no stale model survives
  make_dirs(dir);
  json v;
  v["format"] = "panorelight viewer scene 1";
  v["scene"] = d.scene;
  v["size"] = {d.width, d.height};
  v["mapping"] = d.mapping;
  v["conventions"] = conventions_json();
  v["emissive"] = nullptr;
  json models = json::array();
  std::string emissive;
  std::vector<std::string> notes;
  const std::vector<size_t> offered = viewer_models(d);
  if (d.best_eval >= 0 &&
      std::find(offered.begin(), offered.end(), size_t(d.best_eval)) == offered.end())
    notes.push_back(fmt::format(
        "the recommended model, {} ({}), has no WebGL2 path yet: not "
        "offered here",
        d.evals[size_t(d.best_eval)].label, basis_name(d.evals[size_t(d.best_eval)].basis)));
  for (size_t i : offered) {
    const MapsEval& e = d.evals[i];
    try {
      check_viewer_model(e);
    } catch (const Error& err) {
      notes.push_back(err.what());
      continue;
    }
    const std::string id = fmt::format("m{}", models.size());
    const std::string mdir = path_join(dir, id);
    make_dirs(mdir);
    json m;
    try {
      m = model_json(e, id, mdir);
    } catch (const Error& err) {
      notes.push_back(fmt::format("{}: not in the viewer: {}", e.label, err.what()));
      fs::remove_all(mdir, ec);
      continue;
    }
    for (const json& f : m["files"]) {
      if (!f.contains("hash")) continue;  // written by vis_json, not copied
      const std::string name = f["name"];
      make_dirs(fs::path(path_join(mdir, name)).parent_path().string());
      copy_file_atomic(path_join(e.dir, name), path_join(mdir, name),
                       "a model file the viewer loads");
    }
    if (e.basis == Basis::Traced)
      notes.push_back(
          fmt::format("{}: no environments; a point light's bounces by its cpca model's basis "
                      "(pano-relight --point-model seed), not pano-glview's near-field",
                      e.label));
    m["main"] = int(i) == d.main_pack;
    m["recommended"] = int(i) == d.best_eval;
    const std::string eb =
        emissive_bytes(read_emissive(path_join(e.dir, "emissive.exr"), d.width, d.height));
    if (!eb.empty()) {
      if (emissive.empty()) {
        emissive = eb;
        write_file_atomic(path_join(dir, "emissive.f32"), eb);
      } else if (eb != emissive) {
        throw_input(e.dir, "emissive.exr differs from the scene's other models'");
      }
    }
    models.push_back(m);
  }
  if (!emissive.empty())
    v["emissive"] = {
        {"file", "emissive.f32"},
        {"encoding", "emissive.exr's values as little-endian float32 R G B, row 0 at the top"}};
  v["models"] = models;
  json lights = json::array();
  for (size_t i = 0; i < d.heldout.lights.size(); ++i) {
    json l = light_json(d.heldout.lights[i].light);
    if (l.is_null()) {
      notes.push_back(
          fmt::format("held-out light {}: a spot, rect or ranged light (not shown)", i));
      continue;
    }
    l["index"] = i;
    l["name"] = d.heldout.lights[i].name;
    l["exposure"] = 0.9 / p99_max_channel(d.heldout.truth[i], d.heldout.mask);
    const std::string kind = d.heldout.lights[i].directional() ? "light" : "point";
    const std::string truth = fmt::format("img/s{}-{}{:02d}-truth.png", si, kind, i);
    l["truth"] = fs::exists(path_join(report_dir, truth)) ? json("../../" + truth) : json(nullptr);
    lights.push_back(l);
  }
  v["lights"] = lights;
  // Point lights: the bake's intersection map and eye.
  v["eye"] = {d.manifest["eye"][0], d.manifest["eye"][1], d.manifest["eye"][2]};
  v["points"] = nullptr;
  if (d.heldout.points.width == d.width && d.heldout.points.height == d.height) {
    write_file_atomic(path_join(dir, "points.f32"),
                      points_bytes(d.heldout.points, d.heldout.bake_dir));
    v["points"] = {
        {"file", "points.f32"},
        {"encoding", "bake/points.exr's P.X P.Y P.Z A as little-endian float32, row 0 at the top"}};
  }
  const std::string fps = path_join(d.out, "bench/viewer-fps.json");
  v["fps"] = fs::exists(fps) ? json(read_json_file(fps)) : json(nullptr);
  v["notes"] = notes;
  write_json_file(path_join(dir, "viewer.json"), v);

  json s;
  s["dir"] = rel;
  s["scene"] = d.scene;
  json ms = json::array();
  for (const json& m : models)
    ms.push_back({{"label", m["label"]}, {"bytes", m["bytes"]}, {"basis", m["basis"]}});
  s["models"] = ms;
  s["fps"] = v["fps"];
  s["notes"] = notes;
  if (!models.empty())
    for (const json& m : models)
      if (m["basis"] == "sh") s["sh_k"].push_back(m["k"]);
  return s;
}

void write_viewer_page(const std::string& report_dir, const std::vector<int>& sh_ks,
                       const json& scenes) {
  const std::string vdir = path_join(report_dir, "viewer");
  make_dirs(vdir);
  json glsl;
  glsl["header"] = gl::glsl_header(gl::GlslVersion::Es300);
  glsl["light"] = gl::light_glsl();
  glsl["brdf"] = gl::brdf_glsl();
  glsl["grid"] = gl::grid_glsl();
  glsl["visibility"] = gl::grid_visibility_glsl();
  glsl["proxy_shadow"] = gl::proxy_shadow_glsl();
  glsl["proxy_caster"] = gl::proxy_caster_glsl();
  glsl["sh"] = json::object();
  for (int k : std::set<int>(sh_ks.begin(), sh_ks.end()))
    glsl["sh"][std::to_string(k)] = gl::sh_glsl(k);
  write_file_atomic(path_join(vdir, "shaders.js"),
                    "// Written by pano-report from the C++ GLSL snippets (gl/*_glsl.hpp): GLSL ES "
                    "3.00.\nconst PANO_GLSL = " +
                        glsl.dump(1) + ";\n");
  write_file_atomic(path_join(vdir, "scenes.js"),
                    "// Written by pano-report: the scenes of this report.\nconst PANO_SCENES = " +
                        scenes.dump(1) + ";\n");
  write_file_atomic(path_join(vdir, "viewer.js"), kViewer_viewer_js);
  write_file_atomic(path_join(report_dir, "viewer.html"), kViewer_viewer_html);
}

std::string viewer_section_html(const json& s, const std::string& report_dir) {
  std::string h =
      "<h3>Interactive viewer</h3>\n<p><a href=\"viewer.html?scene=" +
      s["dir"].get<std::string>().substr(std::string("viewer/s").size()) +
      "\">viewer.html</a>: drag the sun over the panorama, look around, switch models, compare "
      "with the held-out truth (WebGL2). Browsers do not let a page opened from file:// load its "
      "textures: serve this folder, <code>python3 -m http.server -d " +
      html_escape(report_dir) +
      "</code>, and open <code>http://localhost:8000/viewer.html</code>.</p>\n";
  if (s["models"].empty())
    return h +
           "<p class=\"nodata\">No u8 SH, cpca, vis or traced pack to show in the viewer.</p>\n";
  h += "<table><tr><th>model</th><th>bytes on disk</th><th>viewer frames/s</th></tr>\n";
  for (const json& m : s["models"]) {
    std::string fps = "– (run the browser test: ctest -L browser)";
    if (s["fps"].is_object() && s["fps"].contains("models"))
      for (const json& f : s["fps"]["models"])
        if (f.value("label", "") == m["label"].get<std::string>() && f["fps"].is_number())
          fps = fmt::format("{:.1f} at {}x{} ({})", f["fps"].get<double>(), f.value("width", 0),
                            f.value("height", 0), s["fps"].value("device", std::string()));
    h += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                     html_escape(m["label"].get<std::string>()), m["bytes"].get<uint64_t>(),
                     html_escape(fps));
  }
  h += "</table>\n";
  for (const json& n : s["notes"])
    h += "<p class=\"nodata\">viewer: " + html_escape(n.get<std::string>()) + "</p>\n";
  return h;
}

}  // namespace pano
