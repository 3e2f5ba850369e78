// fit.json as one struct (fit_info.hpp): its read, its write, and the method's one name.
#include "panorelight/fit/fit_info.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "panorelight/core/error.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/fit/shfit.hpp"
#include "panorelight/math/sh.hpp"

namespace fs = std::filesystem;

namespace pano {
namespace {

json finite_or_null(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? json(*v) : json(nullptr);
}

void read_grid(const json& j, const std::string& file, FitInfo& f) {
  if (const json* g = optional_field(j, "grid")) f.grid = fit_grid_from_json(*g, file);
}

void read_sh_count(const json& j, const std::string& file, FitInfo& f) {
  f.k = require_int(j, "k", file);
  if (sh_band_for_count(f.k) < 0) throw_input(file, "k = {} is not a square 1..64", f.k);
}

void read_sh(const json& j, const std::string& file, FitInfo& f) {
  ShFitStats& s = f.sh;
  s.band = sh_band_for_count(f.k);
  s.method = optional_string(j, "method", file).value_or("lsq");
  s.lambda = optional_number(j, "lambda", file).value_or(0);
  const json& w = optional_object(j, "window", file);
  s.window = optional_string(w, "kind", file).value_or("none");
  s.band_weights = optional_numbers(w, "band_weights", file);
  s.condition_number = optional_number(j, "condition_number", file);
  s.fit_condition_number = optional_number(j, "fit_condition_number", file);
  const json& g = optional_object(j, "gram_eigenvalues", file);
  s.gram_min = optional_number(g, "min", file).value_or(0);
  s.gram_max = optional_number(g, "max", file).value_or(0);
  s.ill_conditioned = optional_bool(j, "ill_conditioned", file);
  s.coefficient_rms = optional_numbers(j, "coefficient_rms", file);
  s.tile_rms = optional_number(j, "tile_rms", file).value_or(0);
  s.residual_rms = optional_number(j, "residual_rms", file).value_or(0);
  s.residual_rms_relative = optional_number(j, "residual_rms_relative", file).value_or(0);
  s.loo_rms = optional_number(j, "loo_rms", file);
  s.loo_rms_relative = optional_number(j, "loo_rms_relative", file);
}

void read_cpca_counts(const json& j, const std::string& file, FitInfo& f) {
  f.clusters = require_int(j, "clusters", file);
  f.terms = require_int(j, "terms", file);
  if (f.clusters < 1 || f.clusters > 65535)
    throw_input(file, "clusters = {} out of range 1..65535", f.clusters);
  if (f.terms < 1 || f.terms > 64) throw_input(file, "terms = {} out of range 1..64", f.terms);
}

void read_cpca(const json& j, const std::string& file, FitInfo& f) {
  CpcaFitStats& c = f.cpca;
  c.active_pixels = optional_count(j, "active_pixels", file).value_or(0);
  const json& cs = optional_object(j, "cluster_sizes", file);
  c.cluster_min = optional_count(cs, "min", file).value_or(0);
  c.cluster_max = optional_count(cs, "max", file).value_or(0);
  c.tile_rms = optional_number(j, "tile_rms", file).value_or(0);
  c.colour_residual_relative = optional_number(j, "colour_residual_relative", file);
  c.basis_residual_relative = optional_number(j, "basis_residual_relative", file);
  c.residual_rms_relative = optional_number(j, "residual_rms_relative", file);
  const json& st = optional_object(j, "stream", file);
  c.stream_cluster_grid = optional_string(st, "cluster_grid", file).value_or("");
  c.stream_rule = optional_string(st, "rule", file).value_or("");
}

}  // namespace

FitGridInfo fit_grid_from_json(const json& g, const std::string& file) {
  if (!g.is_object()) throw_input(file, "'grid' is not an object");
  FitGridInfo gi;
  gi.spec = optional_string(g, "spec", file).value_or("");
  gi.count = optional_count(g, "count", file).value_or(0);
  gi.hemisphere = optional_bool(g, "hemisphere", file);
  gi.exact_band = int(optional_number(g, "exact_band", file).value_or(0));
  gi.weights_sum = optional_number(g, "weights_sum", file).value_or(0);
  gi.n_theta = int(optional_count(g, "n_theta", file).value_or(0));
  gi.n_phi = int(optional_count(g, "n_phi", file).value_or(0));
  return gi;
}

json fit_grid_json(const FitGridInfo& g, Basis basis) {
  if (basis == Basis::Cpca || surface_basis(basis))
    return {{"spec", g.spec},
            {"count", g.count},
            {"n_theta", g.n_theta},
            {"n_phi", g.n_phi},
            {"hemisphere", g.hemisphere}};
  return {{"spec", g.spec},
          {"count", g.count},
          {"hemisphere", g.hemisphere},
          {"exact_band", g.exact_band},
          {"weights_sum", g.weights_sum}};
}

namespace {

json files_json(const FitInfo& f) {
  json r = json::object();
  for (const auto& [role, name] : f.files) r[role] = name;
  return r;
}

// The keys both fits write after their figures, in their order.
void write_identity(const FitInfo& f, json& j) {
  j["mapping"] = mapping_name(f.mapping);
  j["size"] = {f.width, f.height};
  j["eye"] = {f.eye.x, f.eye.y, f.eye.z};
  j["params"] = f.params;
  j["files"] = files_json(f);
  j["conventions"] = fit_conventions_json(f.basis);
}

json sh_to_json(const FitInfo& f) {
  const ShFitStats& s = f.sh;
  json j;
  j["format"] = "panorelight-fit";
  j["provenance"] = provenance_json(f.tool);
  j["k"] = f.k;
  j["band"] = s.band;
  j["method"] = s.method;
  j["lambda"] = s.method == "ridge" ? s.lambda : 0.0;
  j["window"] = {{"kind", s.window}, {"band_weights", s.band_weights}};
  if (f.grid) j["grid"] = fit_grid_json(*f.grid, f.basis);
  j["condition_number"] = finite_or_null(s.condition_number);
  j["gram_eigenvalues"] = {{"min", s.gram_min}, {"max", s.gram_max}};
  j["fit_condition_number"] = finite_or_null(s.fit_condition_number);
  j["ill_conditioned"] = s.ill_conditioned;
  j["coefficient_rms"] = s.coefficient_rms;
  j["tile_rms"] = s.tile_rms;
  j["residual_rms"] = s.residual_rms;
  j["residual_rms_relative"] = s.residual_rms_relative;
  j["loo_rms"] = s.loo_rms ? json(*s.loo_rms) : json(nullptr);
  j["loo_rms_relative"] = s.loo_rms_relative ? json(*s.loo_rms_relative) : json(nullptr);
  j["residual_definition"] =
      "weighted RMS sqrt(sum w_j r_j^2 / (pixels*3*sum w_j)) over grid lights; LOO r_j/(1-H_jj), "
      "H = Y P";
  j["bake_hash"] = f.bake_hash;
  j["scene_hash"] = f.scene_hash;
  j["tiles_hash"] = f.tiles_hash;
  write_identity(f, j);
  return j;
}

json cpca_to_json(const FitInfo& f) {
  const CpcaFitStats& c = f.cpca;
  json j;
  j["format"] = "panorelight-fit";
  j["provenance"] = provenance_json(f.tool);
  j["basis"] = basis_name(Basis::Cpca);
  j["clusters"] = f.clusters;
  j["terms"] = f.terms;
  j["functions_per_cluster"] = f.terms + 1;
  if (f.grid) j["grid"] = fit_grid_json(*f.grid, f.basis);
  j["active_pixels"] = c.active_pixels;
  j["cluster_sizes"] = {{"min", c.cluster_min}, {"max", c.cluster_max}};
  j["tile_rms"] = c.tile_rms;
  j["colour_residual_relative"] = finite_or_null(c.colour_residual_relative);
  j["basis_residual_relative"] = finite_or_null(c.basis_residual_relative);
  j["residual_rms_relative"] = finite_or_null(c.residual_rms_relative);
  j["residual_definition"] =
      "sqrt of the quadrature-weighted squared error over pixels, channels and grid lights "
      "relative to the same sum of T: colour factor, then the cluster functions";
  j["bake_hash"] = f.bake_hash;
  j["scene_hash"] = f.scene_hash;
  if (c.stream_cluster_grid.empty()) {
    j["tiles_hash"] = f.tiles_hash;
  } else {
    j["source"] = "stream";
    j["stream"] = {{"cluster_grid", c.stream_cluster_grid}, {"rule", c.stream_rule}};
  }
  write_identity(f, j);
  return j;
}

// The vis and traced bases (direct_vis.hpp): the indirect model's counts, the visibility grid
// (vis only).
json vis_to_json(const FitInfo& f) {
  json j;
  j["format"] = "panorelight-fit";
  j["provenance"] = provenance_json(f.tool);
  j["basis"] = basis_name(f.basis);
  if (f.clusters > 0) j["clusters"] = f.clusters, j["terms"] = f.terms;
  if (f.grid) j["grid"] = fit_grid_json(*f.grid, f.basis);
  // No indirect model (a bake without bounces): indirect and indirect_grid null, no counts.
  const bool indirect = f.clusters > 0;
  j["indirect"] = indirect ? json("indirect") : json(nullptr);
  j["indirect_grid"] = indirect ? json(f.vis_indirect_grid) : json(nullptr);
  j["bake_hash"] = f.bake_hash;
  j["scene_hash"] = f.scene_hash;
  j["source"] = "stream";
  write_identity(f, j);
  return j;
}

}  // namespace

std::pair<int, int> read_size_array(const json& j, const char* key, const std::string& file) {
  const json& sz = require(j, key, file);
  if (!sz.is_array() || sz.size() != 2 || !sz[0].is_number_integer() ||
      !sz[1].is_number_integer() || sz[0].get<int64_t>() <= 0 || sz[1].get<int64_t>() <= 0 ||
      sz[0].get<int64_t>() > (1 << 20) || sz[1].get<int64_t>() > (1 << 20))
    throw_input(file, "'{}' is not [W, H]", key);
  return {sz[0].get<int>(), sz[1].get<int>()};
}

std::string FitInfo::method_spec() const {
  if (basis != Basis::Sh) return basis_name(basis);
  if (sh.method != "ridge") return sh.method;
  FitOptions o;
  o.method = FitMethod::Ridge;
  o.lambda = sh.lambda;
  return fit_method_name(o);
}

std::optional<double> FitInfo::residual_rms_relative() const {
  if (basis == Basis::Cpca) return cpca.residual_rms_relative;
  if (surface_basis(basis)) return std::nullopt;
  return sh.residual_rms_relative;
}

FitInfo fit_info_from_json(const json& j, const std::string& file) {
  if (!j.is_object()) throw_input(file, "not a JSON object");
  FitInfo f;
  f.basis = parse_basis(optional_string(j, "basis", file).value_or("sh"), file);
  if (f.basis == Basis::Cpca || (surface_basis(f.basis) && !j.value("indirect", json()).is_null()))
    read_cpca_counts(j, file, f);
  else if (f.basis == Basis::Sh)
    read_sh_count(j, file, f);
  f.bake_hash = require_string(j, "bake_hash", file);
  try {
    f.mapping = parse_mapping(require_string(j, "mapping", file));
  } catch (const Error& e) {
    throw_input(file, "{}", e.what());
  }
  read_grid(j, file, f);
  if ((f.basis == Basis::Cpca || f.basis == Basis::Vis) && (!f.grid || f.grid->spec.empty()))
    throw_input(file, "'grid.spec' missing (the {} grid)", basis_name(f.basis));
  if (surface_basis(f.basis) && f.clusters > 0)
    f.vis_indirect_grid = require_string(j, "indirect_grid", file);
  std::tie(f.width, f.height) = read_size_array(j, "size", file);
  f.scene_hash = optional_string(j, "scene_hash", file).value_or("");
  f.tiles_hash = optional_string(j, "tiles_hash", file).value_or("");
  const std::vector<double> eye = optional_numbers(j, "eye", file);
  if (eye.size() == 3) f.eye = {eye[0], eye[1], eye[2]};
  f.params = optional_object(j, "params", file);
  for (const auto& [role, name] : optional_object(j, "files", file).items()) {
    if (!name.is_string()) throw_input(file, "files.{} is not a file name", role);
    f.files.emplace_back(role, name.get<std::string>());
  }
  f.tool = optional_string(optional_object(j, "provenance", file), "tool", file).value_or("");
  if (f.basis == Basis::Cpca)
    read_cpca(j, file, f);
  else if (f.basis == Basis::Sh)
    read_sh(j, file, f);
  return f;
}

FitInfo read_fit_info(const std::string& dir) {
  const std::string file = (fs::path(dir) / "fit.json").string();
  return fit_info_from_json(read_json_file(file), file);
}

json fit_conventions_json(Basis basis) {
  json c = conventions_json();
  if (basis == Basis::Cpca)
    c["cpca"] =
        "T_p(L) = a(p) (sum_j w_j(p) B_{c(p),j}(L) + B_{c(p),t}(L)); B between grid lights by "
        "grid_interp.hpp: bilinear in (phi, theta) on lat-long grids, planar barycentric on "
        "Fibonacci and Gauss grids; bases.exr rows [(c*(t+1)+j)*n_theta, +n_theta), n_phi "
        "columns on lat-long grids, one row of the N grid lights per function on others";
  if (basis == Basis::Vis)
    c["vis"] =
        "T_p(L) = brdf_cos(p, L) V(p, L) + cpca_indirect_p(L); V = sum over the grid taps "
        "(grid_interp.hpp) of the bake's lit bits at the grid lights; direct.bin bit l of pixel "
        "p: byte p*ceil(N/8) + l/8, bit l%8; indirect/: the cpca model of the bounces only";
  if (basis == Basis::Traced)
    c["traced"] =
        "T_p(L) = brdf_cos(p, L) V(p, L) + cpca_indirect_p(L); V = 1 when the shadow ray from "
        "the bake's origin (P = E + depth*V, offset 1e-4*max(depth, 0.01*diagonal) along Ng) "
        "toward L misses occluders.bin (alpha-masked triangles tested as the bake's), else 0; "
        "indirect/: the cpca model of the bounces only";
  return c;
}

json fit_info_to_json(const FitInfo& f) {
  if (surface_basis(f.basis)) return vis_to_json(f);
  return f.basis == Basis::Cpca ? cpca_to_json(f) : sh_to_json(f);
}

void write_fit_info(const std::string& dir, const FitInfo& f) {
  write_json_file((fs::path(dir) / "fit.json").string(), fit_info_to_json(f));
}

}  // namespace pano
