// The vis basis's direct part and its fit and pack (direct_vis.hpp).
#include "panorelight/fit/direct_vis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>

#include "panorelight/bake/bake.hpp"
#include "panorelight/bake/bake_replay.hpp"
#include "panorelight/bake/manifest.hpp"
#include "panorelight/bake/occluders.hpp"
#include "panorelight/bake/pointlight_file.hpp"
#include "panorelight/core/blob.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/core/progress.hpp"
#include "panorelight/io/image.hpp"

namespace fs = std::filesystem;

namespace pano {
namespace {

using json = nlohmann::ordered_json;

constexpr const char* kMagic = "PANOVS01";
constexpr size_t kBlock = 1024;  // pixels per parallel block (a multiple of 16)

// Octahedral encoding of a unit vector, 16 bits a coordinate (x low, y high).
uint32_t oct16(const glm::vec3& n) {
  const float s = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
  if (!(s > 0.0f)) return 0x80008000u;
  float x = n.x / s, y = n.y / s;
  if (n.z < 0.0f) {
    const float ox = x;
    x = (1.0f - std::abs(y)) * (ox >= 0.0f ? 1.0f : -1.0f);
    y = (1.0f - std::abs(ox)) * (y >= 0.0f ? 1.0f : -1.0f);
  }
  auto q = [](float v) {
    return uint32_t(std::lround((std::clamp(v, -1.0f, 1.0f) + 1.0f) * 32767.5f));
  };
  return q(x) | (q(y) << 16);
}

glm::vec3 unoct16(uint32_t c) {
  const float x = float(c & 0xFFFFu) / 32767.5f - 1.0f, y = float(c >> 16) / 32767.5f - 1.0f;
  glm::vec3 n(x, y, 1.0f - std::abs(x) - std::abs(y));
  if (n.z < 0.0f) {
    const float ox = n.x;
    n.x = (1.0f - std::abs(n.y)) * (ox >= 0.0f ? 1.0f : -1.0f);
    n.y = (1.0f - std::abs(ox)) * (n.y >= 0.0f ? 1.0f : -1.0f);
  }
  return glm::normalize(n);
}

// The view direction the bake gives pixel p (bake_render.cpp: −(float) pixel_direction).
std::vector<glm::vec3> view_directions(const PanoramaSpec& pano, const std::vector<uint8_t>& hit) {
  std::vector<glm::vec3> v(hit.size(), glm::vec3(0.0f));
  parallel_blocks(v.size(), kBlock, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i)
      if (hit[i])
        v[i] = -glm::vec3(
            pano.pixel_direction(int(i % size_t(pano.width)), int(i / size_t(pano.width))));
  });
  return v;
}

// The surface of the primary pass (hit, normals, BRDF, view directions); no grid.
DirectVisibility surface_of(const PrimaryData& d, const std::string& bake_hash) {
  DirectVisibility v;
  v.width = d.pano.width;
  v.height = d.pano.height;
  v.bake_hash = bake_hash;
  v.pano = d.pano;
  const size_t P = d.count;
  v.hit = d.hit;
  v.brdf = d.brdf;
  v.n.assign(P, glm::vec3(0.0f));
  v.ng = v.n;
  for (size_t p = 0; p < P; ++p) {
    if (!d.hit[p]) continue;
    v.n[p] = {d.nx[p], d.ny[p], d.nz[p]};
    v.ng[p] = {d.gx[p], d.gy[p], d.gz[p]};
  }
  v.v = view_directions(v.pano, v.hit);
  return v;
}

}  // namespace

DirectVisibility direct_surface(const Baker& baker, const std::string& bake_hash) {
  DirectVisibility v = surface_of(baker.primary(), bake_hash);
  v.traced = true;
  v.depth = baker.primary().depth;
  v.eye = baker.primary().eye;
  v.diagonal = float(baker.tracer().diagonal());
  return v;
}

DirectVisibility trace_direct_visibility(const Baker& baker, const LightGrid& grid,
                                         const std::string& bake_hash, Progress* bar) {
  const PrimaryData& d = baker.primary();
  DirectVisibility v = surface_of(d, bake_hash);
  v.grid = grid;
  const size_t P = d.count, N = grid.size(), B = (N + 7) / 8;
  v.bytes_per_pixel = B;
  v.bits.assign(P * B, 0);
  if (bar) bar->set_total((P + kBlock - 1) / kBlock, "pixel blocks");
  // Each block of pixels under every light in turn (the packets of one light are coherent);
  // a bit depends on its pixel and light only: the same bytes at any thread count.
  parallel_blocks(P, kBlock, [&](size_t b, size_t e) {
    std::vector<uint8_t> lit(e - b);
    for (size_t l = 0; l < N; ++l) {
      Light light;
      light.type = LightType::Directional;
      light.direction = grid.dirs[l];
      baker.lit_range(light, b, e, lit.data());
      for (size_t p = b; p < e; ++p)
        if (lit[p - b]) v.bits[p * B + l / 8] |= uint8_t(1u << (l % 8));
    }
    if (bar) bar->advance();
  });
  if (bar) bar->finish();
  return v;
}

uint64_t write_direct_visibility(const std::string& path, const DirectVisibility& d,
                                 const std::string& tool, bool quantised) {
  BlobWriter w;
  w.add("hit", d.hit);
  if (quantised) {
    std::vector<uint32_t> n(d.n.size()), ng(d.ng.size());
    for (size_t i = 0; i < n.size(); ++i) n[i] = oct16(d.n[i]), ng[i] = oct16(d.ng[i]);
    w.add("n.oct16", n);
    w.add("ng.oct16", ng);
  } else {
    w.add("n", flatten(d.n));
    w.add("ng", flatten(d.ng));
  }
  std::vector<glm::vec3> base(d.brdf.size()), f0(d.brdf.size());
  std::vector<float> spec(d.brdf.size()), metal(d.brdf.size()), a2(d.brdf.size());
  for (size_t i = 0; i < d.brdf.size(); ++i) {
    base[i] = d.brdf[i].base_color, f0[i] = d.brdf[i].f0;
    spec[i] = d.brdf[i].specular, metal[i] = d.brdf[i].metallic, a2[i] = d.brdf[i].alpha2;
  }
  if (quantised) {
    std::vector<uint8_t> q(base.size() * 3);
    for (size_t i = 0; i < base.size(); ++i)
      for (int c = 0; c < 3; ++c)
        q[i * 3 + size_t(c)] = uint8_t(std::lround(linear_to_srgb(base[i][c]) * 255.0f));
    w.add("brdf.base_color.srgb8", q);
  } else {
    w.add("brdf.base_color", flatten(base));
  }
  w.add("brdf.f0", flatten(f0));
  w.add("brdf.specular", spec);
  w.add("brdf.metallic", metal);
  w.add("brdf.alpha2", a2);
  // Most of a dense grid's bytes: zstd level 9 (attic, latlong:64x128: 5.21 MB at level 3 in
  // 0.34 s, 4.17 MB at 9 in 1.5 s, 4.06 MB at 15 in 7.4 s, one thread).
  if (d.traced)
    w.add("depth", d.depth);
  else
    w.add("bits", d.bits, 9);
  nlohmann::ordered_json meta = {
      {"format", "panorelight-direct-visibility"},
      {"provenance", provenance_json(tool)},
      {"bake_hash", d.bake_hash},
      {"width", d.width},
      {"height", d.height},
      {"mapping", mapping_name(d.pano.mapping)},
      {"orientation", orientation_to_json(d.pano.orientation)},
      {"grid", d.traced ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(d.grid.spec())},
      {"quantised", quantised ? "normals oct16, base colour sRGB 8-bit" : "none (float)"}};
  if (d.traced) {
    meta["visibility"] =
        "traced at relight time against occluders.bin from the bake's shadow-ray origin "
        "(bake/ray_origin.hpp): P = E + depth*V (double), o = P + 1e-4*max(depth, "
        "0.01*diagonal)*Ng";
    meta["eye"] = {d.eye.x, d.eye.y, d.eye.z};
    meta["diagonal"] = d.diagonal;
    meta["depth"] = "f32 per pixel: the eye ray's distance |P - E| (+inf on a miss)";
  } else {
    meta["bits"] =
        "pixel-major, ceil(N/8) bytes per pixel; light l of pixel p: bit l%8 of byte "
        "p*ceil(N/8) + l/8; 1 = lit in the bake (N.L > 0, Ng.L > 0, shadow ray free)";
  }
  return w.write(path, kMagic, meta);
}

DirectVisibility read_direct_visibility(const std::string& path) {
  const Blob b = Blob::read(path, kMagic);
  const auto& meta = b.meta();
  DirectVisibility d;
  std::string spec;
  try {
    d.width = meta.at("width").get<int>();
    d.height = meta.at("height").get<int>();
    d.bake_hash = meta.at("bake_hash").get<std::string>();
    d.traced = meta.at("grid").is_null();
    if (d.traced) {
      const auto& e = meta.at("eye");
      if (!e.is_array() || e.size() != 3) throw_input(path, "meta 'eye' is not [x, y, z]");
      d.eye = {e[0].get<double>(), e[1].get<double>(), e[2].get<double>()};
      d.diagonal = meta.at("diagonal").get<float>();
    } else {
      spec = meta.at("grid").get<std::string>();
    }
    d.pano.mapping = parse_mapping(meta.at("mapping").get<std::string>());
    d.pano.orientation = orientation_from_json(meta.at("orientation"), path);
  } catch (const nlohmann::json::exception& ex) {
    throw_input(path,
                "meta lacks width, height, bake_hash, mapping, orientation, grid or (traced) eye "
                "and diagonal ({})",
                ex.what());
  } catch (const Error& e) {
    if (e.code() != Exit::Usage) throw;
    throw_input(path, "{}", e.what());
  }
  if (const std::string r = rotation_problem(d.pano.orientation); !r.empty())
    throw_input(path, "orientation: {}", r);
  if (d.width <= 0 || d.height <= 0 || int64_t(d.width) * d.height > (int64_t(1) << 30))
    throw_input(path, "size {}x{} out of range", d.width, d.height);
  if (d.traced) {
    if (!std::isfinite(d.eye.x) || !std::isfinite(d.eye.y) || !std::isfinite(d.eye.z) ||
        !(d.diagonal > 0.0f) || !std::isfinite(d.diagonal))
      throw_input(path, "eye or diagonal not finite (diagonal > 0)");
  } else {
    try {
      d.grid = make_grid(spec);
    } catch (const Error& e) {
      throw_input(path, "grid: {}", e.what());
    }
  }
  const size_t P = d.count();
  d.bytes_per_pixel = (d.grid.size() + 7) / 8;
  d.pano.width = d.width;
  d.pano.height = d.height;
  d.hit = b.u8("hit", P);
  if (b.has("n.oct16")) {
    const auto n = b.u32("n.oct16", P), ng = b.u32("ng.oct16", P);
    d.n.resize(P), d.ng.resize(P);
    for (size_t i = 0; i < P; ++i) d.n[i] = unoct16(n[i]), d.ng[i] = unoct16(ng[i]);
  } else {
    d.n = read_vec3s(b, "n", P);
    d.ng = read_vec3s(b, "ng", P);
  }
  d.v = view_directions(d.pano, d.hit);
  std::vector<glm::vec3> base;
  if (b.has("brdf.base_color.srgb8")) {
    const auto q = b.u8("brdf.base_color.srgb8", P * 3);
    base.resize(P);
    for (size_t i = 0; i < P; ++i)
      for (int c = 0; c < 3; ++c) base[i][c] = srgb_to_linear(float(q[i * 3 + size_t(c)]) / 255.0f);
  } else {
    base = read_vec3s(b, "brdf.base_color", P);
  }
  const auto f0 = read_vec3s(b, "brdf.f0", P);
  const auto spec_w = b.f32("brdf.specular", P), metal = b.f32("brdf.metallic", P),
             a2 = b.f32("brdf.alpha2", P);
  d.brdf.resize(P);
  for (size_t i = 0; i < P; ++i) {
    if (!std::isfinite(spec_w[i]) || !std::isfinite(metal[i]) || !(a2[i] > 0.0f) ||
        !std::isfinite(a2[i]))
      throw_input(path, "pixel {}: BRDF parameters out of range", i);
    d.brdf[i] = {base[i], f0[i], spec_w[i], metal[i], a2[i]};
  }
  if (!d.traced) {
    d.bits = b.u8("bits", P * d.bytes_per_pixel);
    return d;
  }
  d.depth = b.f32("depth", P);
  for (size_t i = 0; i < P; ++i)
    if (d.hit[i] ? !(d.depth[i] > 0.0f) || !std::isfinite(d.depth[i])
                 : d.depth[i] != std::numeric_limits<float>::infinity())
      throw_input(path, "pixel {}: depth {} (a hit needs a finite t > 0, a miss +inf)", i,
                  d.depth[i]);
  return d;
}

FitInfo fit_vis(const std::string& bake_dir, const std::string& out_dir, const VisOptions& opt,
                const std::string& tool, Progress* bar) {
  const auto t0 = std::chrono::steady_clock::now();
  const BakeManifest bake = read_manifest(bake_dir);
  LightGrid vg;
  if (opt.traced && !opt.vis_grid.empty())
    throw_usage("--vis-grid applies to the vis basis only (traced traces the occluder proxy)");
  try {
    vg = opt.vis_grid.empty() ? bake.grid : make_grid(opt.vis_grid);
  } catch (const Error& e) {
    throw_usage("--vis-grid: {}", e.what());
  }
  const Basis basis = opt.traced ? Basis::Traced : Basis::Vis;
  // The traced basis needs the bake's occluder proxy: checked before anything is written.
  const std::string occ_src = path_join(bake_dir, kOccludersFile);
  json proxy = nullptr;
  if (opt.traced) {
    const OccluderProxy op = read_occluders(occ_src, bake.bake_hash);
    proxy = {{"file", kOccludersFile},
             {"triangles", op.triangles()},
             {"masked_triangles", op.masked_triangles()},
             {"source_triangles", op.source_triangles},
             {"error_m", op.error_m}};
  }
  make_dirs(out_dir);
  check_writable_dir(out_dir);
  fs::remove(fs::path(out_dir) / "fit.json");  // an old fit.json must not outlive a failed run
  // The bake replayed once, for both parts.
  BakeReplay rp = replay_bake(bake_dir);
  // 1. The bounces, fitted on their own grid (a complete cpca fit folder); a bake without
  //    bounces has no indirect light and no indirect model.
  const bool bounces = rp.baker->indirect() != nullptr;
  const std::string ind = path_join(out_dir, kVisIndirectDir);
  fs::remove_all(ind);
  FitInfo fi_ind;
  if (bounces) {
    CpcaOptions co = opt.indirect;
    co.fit_grid = opt.indirect_grid;
    co.indirect_only = true;
    fi_ind = fit_cpca_stream(bake_dir, ind, co, tool, bar, &rp);
  }
  // 2. The visibility of the visibility grid (the lit test: the render part plays no role), or
  //    (traced) the surface only, and the proxy its relighters trace.
  const DirectVisibility d = opt.traced
                                 ? direct_surface(*rp.baker, bake.bake_hash)
                                 : trace_direct_visibility(*rp.baker, vg, bake.bake_hash, bar);
  write_direct_visibility(path_join(out_dir, kDirectVisFile), d, tool);
  if (opt.traced)
    copy_file_atomic(occ_src, path_join(out_dir, kOccludersFile), "the traced basis traces it");
  for (const char* name : {"emissive.exr", "points.exr"})
    copy_file_atomic(path_join(bake_dir, name), path_join(out_dir, name),
                     "needed to make the fit self-contained");
  carry_pointlight(bake_dir, out_dir);

  FitInfo fi;
  fi.basis = basis;
  fi.tool = tool;
  fi.clusters = fi_ind.clusters;
  fi.terms = fi_ind.terms;
  if (!opt.traced) {
    const auto [np, nt] = cpca_function_image(vg);
    fi.grid = FitGridInfo{vg.spec(), vg.size(), vg.hemisphere(), 0, 0.0, nt, np};
  }
  fi.vis_indirect_grid = bounces ? fi_ind.grid->spec : "";
  fi.bake_hash = bake.bake_hash;
  fi.scene_hash = bake.scene_hash;
  fi.mapping = bake.pano.mapping;
  fi.width = bake.pano.width;
  fi.height = bake.pano.height;
  fi.eye = bake.eye;
  fi.params = {{"basis", basis_name(basis)},
               {"vis_grid", opt.traced ? json(nullptr) : json(vg.spec())},
               {"occluders", proxy},
               {"indirect_grid", bounces ? json(fi.vis_indirect_grid) : json(nullptr)},
               {"indirect", bounces ? json(fi_ind.params) : json(nullptr)},
               {"bake", bake_dir}};
  fi.files = {{"direct", kDirectVisFile}};
  if (opt.traced) fi.files.emplace_back("occluders", kOccludersFile);
  if (bounces) {
    fi.files.emplace_back("indirect_pixels", std::string(kVisIndirectDir) + "/cpca.exr");
    fi.files.emplace_back("indirect_bases", std::string(kVisIndirectDir) + "/bases.exr");
  }
  fi.files.emplace_back("emissive", "emissive.exr");
  fi.files.emplace_back("points", "points.exr");
  write_fit_info(out_dir, fi);  // last: the fit is complete
  fi.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fi.seconds_cluster = fi_ind.seconds;  // the indirect fit
  return fi;
}

}  // namespace pano
