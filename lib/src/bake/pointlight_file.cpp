// pointlight.bin (bake/pointlight_file.hpp): the near-field point-light model's per-pixel
// surface and GI operators, built from the bake's primary pass, written, read and carried.
#include "panorelight/bake/pointlight_file.hpp"

#include <filesystem>

#include "panorelight/bake/bake.hpp"
#include "panorelight/bake/gi.hpp"
#include "panorelight/bake/raytrace.hpp"
#include "panorelight/core/blob.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/parallel.hpp"

namespace pano {

using json = nlohmann::ordered_json;

namespace {

constexpr const char* kMagic = "PANOPL02";

void add_csr(BlobWriter& w, const std::string& name, const CsrOperator& o) {
  w.add(name + ".start", o.start);
  w.add(name + ".idx", o.idx);
  w.add(name + ".w", o.w);
}
CsrOperator read_csr(const Blob& b, const std::string& name) {
  CsrOperator o;
  o.start = b.u32(name + ".start");
  o.idx = b.u32(name + ".idx");
  o.w = b.f32(name + ".w", o.idx.size());
  return o;
}

}  // namespace

PointLightMaps make_pointlight_maps(const PrimaryData& d, const IndirectLight* gi,
                                    const RayTracer& tracer, const std::string& bake_hash) {
  PointLightMaps m;
  m.width = d.pano.width;
  m.height = d.pano.height;
  m.bake_hash = bake_hash;
  m.eye = d.eye;
  const size_t P = d.count;
  m.hit = d.hit;
  m.pos.resize(P), m.origin.resize(P), m.n.resize(P), m.ng.resize(P), m.v.resize(P);
  m.brdf = d.brdf;
  for (size_t p = 0; p < P; ++p) {
    if (!d.hit[p]) continue;  // miss pixels keep zeros (their P is not finite)
    m.pos[p] = {d.px[p], d.py[p], d.pz[p]};
    m.origin[p] = {d.ox[p], d.oy[p], d.oz[p]};
    m.n[p] = {d.nx[p], d.ny[p], d.nz[p]};
    m.ng[p] = {d.gx[p], d.gy[p], d.gz[p]};
    m.v[p] = {d.vx[p], d.vy[p], d.vz[p]};
  }
  if (gi) {
    m.indirect = gi->op();
    const auto& ls = m.indirect->ls_org;
    m.ls_hidden.assign(ls.size(), 0);
    const glm::vec3 e(d.eye);
    parallel_blocks(ls.size(), 4096, [&](size_t b, size_t en) {
      for (size_t j = b; j < en; ++j) {
        const glm::vec3 to = ls[j] - e;
        const float dist = glm::length(to);
        if (!(dist > 0.0f)) continue;
        m.ls_hidden[j] = tracer.occluded(e, to / dist, 0.0f, dist * (1.0f - 1e-4f)) ? 1 : 0;
      }
    });
  }
  return m;
}

bool carry_pointlight(const std::string& from_dir, const std::string& to_dir) {
  const std::string from = path_join(from_dir, kPointLightFile);
  std::error_code ec;
  if (!std::filesystem::exists(from, ec)) return false;
  link_or_copy_atomic(from, path_join(to_dir, kPointLightFile), "the point-light model");
  return true;
}

uint64_t write_pointlight(const std::string& path, const PointLightMaps& m, json meta) {
  BlobWriter w;
  w.add("hit", m.hit);
  w.add("pos", flatten(m.pos));
  w.add("origin", flatten(m.origin));
  w.add("n", flatten(m.n));
  w.add("ng", flatten(m.ng));
  w.add("v", flatten(m.v));
  std::vector<glm::vec3> base(m.brdf.size()), f0(m.brdf.size());
  std::vector<float> spec(m.brdf.size()), metal(m.brdf.size()), a2(m.brdf.size());
  for (size_t i = 0; i < m.brdf.size(); ++i) {
    base[i] = m.brdf[i].base_color, f0[i] = m.brdf[i].f0;
    spec[i] = m.brdf[i].specular, metal[i] = m.brdf[i].metallic, a2[i] = m.brdf[i].alpha2;
  }
  w.add("brdf.base_color", flatten(base));
  w.add("brdf.f0", flatten(f0));
  w.add("brdf.specular", spec);
  w.add("brdf.metallic", metal);
  w.add("brdf.alpha2", a2);
  meta["format"] = "panorelight-pointlight";
  meta["bake_hash"] = m.bake_hash;
  meta["width"] = m.width;
  meta["height"] = m.height;
  meta["eye"] = {m.eye.x, m.eye.y, m.eye.z};
  meta["model"] =
      "near-field point light: direct BRDF x ID shadow cube map from the panorama "
      "surface + the bake's GI operators (pointlight.hpp)";
  if (const auto& g = m.indirect) {
    w.add("gi.org", flatten(g->org));
    w.add("gi.n", flatten(g->n));
    w.add("gi.ng", flatten(g->ng));
    w.add("gi.rho", flatten(g->rho));
    w.add("gi.ls_org", flatten(g->ls_org));
    w.add("gi.ls_n", flatten(g->ls_n));
    w.add("gi.ls_ng", flatten(g->ls_ng));
    w.add("gi.cell_first", g->cell_first);
    w.add("gi.ls_hidden", m.ls_hidden);
    add_csr(w, "gi.t", g->transport);
    add_csr(w, "gi.g", g->gather);
    for (size_t l = 0; l < g->levels.size(); ++l)
      add_csr(w, fmt::format("gi.level{}", l), g->levels[l]);
    add_csr(w, "gi.w", g->interp);
    w.add("gi.sample_pixel", g->sample_pixel);
    w.add("gi.pixel_rho", flatten(g->pixel_rho));
    meta["gi"] = {{"bounces", g->bounces},
                  {"cell", g->cell},
                  {"levels", g->levels.size()},
                  {"cache_points", g->org.size()},
                  {"samples", g->sample_pixel.size()}};
  } else {
    meta["gi"] = nullptr;
  }
  return w.write(path, kMagic, meta);
}

PointLightMaps read_pointlight(const std::string& path) {
  const Blob b = Blob::read(path, kMagic);
  const json& meta = b.meta();
  PointLightMaps m;
  try {
    m.width = meta.at("width").get<int>();
    m.height = meta.at("height").get<int>();
    m.bake_hash = meta.at("bake_hash").get<std::string>();
    const auto& e = meta.at("eye");
    m.eye = {e.at(0).get<double>(), e.at(1).get<double>(), e.at(2).get<double>()};
  } catch (const json::exception& ex) {
    throw_input(path, "meta lacks width, height, bake_hash or eye ({})", ex.what());
  }
  if (m.width <= 0 || m.height <= 0 || int64_t(m.width) * m.height > (int64_t(1) << 30))
    throw_input(path, "size {}x{} out of range", m.width, m.height);
  const size_t P = m.count();
  m.hit = b.u8("hit", P);
  m.pos = read_vec3s(b, "pos", P);
  m.origin = read_vec3s(b, "origin", P);
  m.n = read_vec3s(b, "n", P);
  m.ng = read_vec3s(b, "ng", P);
  m.v = read_vec3s(b, "v", P);
  const auto base = read_vec3s(b, "brdf.base_color", P), f0 = read_vec3s(b, "brdf.f0", P);
  const auto spec = b.f32("brdf.specular", P), metal = b.f32("brdf.metallic", P),
             a2 = b.f32("brdf.alpha2", P);
  m.brdf.resize(P);
  for (size_t i = 0; i < P; ++i) {
    if (!std::isfinite(spec[i]) || !std::isfinite(metal[i]) || !(a2[i] > 0.0f) ||
        !std::isfinite(a2[i]))
      throw_input(path, "pixel {}: BRDF parameters out of range", i);
    m.brdf[i] = {base[i], f0[i], spec[i], metal[i], a2[i]};
  }
  if (meta.contains("gi") && meta["gi"].is_object()) {
    IndirectOperator g;
    try {
      g.bounces = meta["gi"].at("bounces").get<int>();
      g.cell = meta["gi"].at("cell").get<double>();
      const size_t levels = meta["gi"].at("levels").get<size_t>();
      if (levels > 16) throw_input(path, "gi: {} denoise levels", levels);
      for (size_t l = 0; l < levels; ++l)
        g.levels.push_back(read_csr(b, fmt::format("gi.level{}", l)));
    } catch (const json::exception& ex) {
      throw_input(path, "gi meta lacks bounces, cell or levels ({})", ex.what());
    }
    g.width = m.width;
    g.height = m.height;
    g.org = read_vec3s(b, "gi.org", SIZE_MAX);
    g.n = read_vec3s(b, "gi.n", g.org.size());
    g.ng = read_vec3s(b, "gi.ng", g.org.size());
    g.rho = read_vec3s(b, "gi.rho", g.org.size());
    g.ls_org = read_vec3s(b, "gi.ls_org", SIZE_MAX);
    g.ls_n = read_vec3s(b, "gi.ls_n", g.ls_org.size());
    g.ls_ng = read_vec3s(b, "gi.ls_ng", g.ls_org.size());
    g.cell_first = b.u32("gi.cell_first", g.org.size() + 1);
    m.ls_hidden = b.u8("gi.ls_hidden", g.ls_org.size());
    g.transport = read_csr(b, "gi.t");
    g.gather = read_csr(b, "gi.g");
    g.interp = read_csr(b, "gi.w");
    g.sample_pixel = b.u32("gi.sample_pixel");
    g.pixel_rho = read_vec3s(b, "gi.pixel_rho", P);
    if (const std::string e = g.check(); !e.empty()) throw_input(path, "gi operator: {}", e);
    g.plan();
    if (!(g.cell > 0.0) || !std::isfinite(g.cell)) throw_input(path, "gi: cell size {}", g.cell);
    m.indirect = std::move(g);
  }
  return m;
}

}  // namespace pano
