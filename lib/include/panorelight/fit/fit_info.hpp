// panorelight — fit.json, the fit stage's sidecar (DESIGN.md "Files between stages"), as one
// struct with its read and write. Both fits (SH: shfit.hpp; clustered PCA: cpca.hpp) fill a
// FitInfo and write it with write_fit_info; every reader (the relighters, pano-pack, the
// report, the tools) reads its fields, never fit.json's keys.
//
// On read, the identity of the model is required: SH "k" (absent "basis" = sh, the seed's
// files), or cpca "basis", "clusters", "terms" and "grid.spec"; and "bake_hash", "mapping",
// "size" [W, H]. Everything else is what every fit writes, optional on read (a hand-made
// fit.json of the identity alone is a valid SH fit). A present field of the wrong type is
// Error BadInput naming the file.
//
// On write, the keys come in the order the fits have always written them, so fit.json is the
// same bytes as before this struct existed; the run times (`seconds*`) are returned, never
// written (same inputs, same bytes).
#pragma once
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "panorelight/fit/basis.hpp"
#include "panorelight/math/panorama.hpp"

namespace pano {

// fit.json "grid": the light grid the fit saw.
struct FitGridInfo {
  std::string spec;  // "latlong:16x32" (lightgrid.hpp)
  size_t count = 0;
  bool hemisphere = false;
  int exact_band = 0;          // sh: the band the grid's quadrature integrates exactly
  double weights_sum = 0;      // sh: Σ w_j (4π on a full sphere)
  int n_theta = 0, n_phi = 0;  // cpca: the lat-long grid's rings and directions per ring
  bool operator==(const FitGridInfo&) const = default;
};

// The SH fit's figures (shfit.hpp fit_tile_store).
struct ShFitStats {
  int band = 0;
  std::string method = "lsq";   // fit.json "method": quadrature, lsq, ridge (λ apart)
  double lambda = 0;            // ridge λ; 0 otherwise
  std::string window = "none";  // window_name()
  std::vector<double> band_weights;
  std::optional<double> condition_number, fit_condition_number;  // null when not finite
  double gram_min = 0, gram_max = 0;
  bool ill_conditioned = false;
  std::vector<double> coefficient_rms;  // per coefficient
  double tile_rms = 0, residual_rms = 0, residual_rms_relative = 0;
  std::optional<double> loo_rms, loo_rms_relative;  // leave-one-out; null when undefined
};

// The clustered-PCA fit's figures (cpca.hpp fit_cpca, fit_cpca_stream).
struct CpcaFitStats {
  size_t active_pixels = 0, cluster_min = 0, cluster_max = 0;
  double tile_rms = 0;
  std::optional<double> colour_residual_relative, basis_residual_relative, residual_rms_relative;
  // The streamed fit of a bake folder ("source": "stream"): its cluster grid and rule;
  // empty for a fit of a tile store (which has tiles_hash instead).
  std::string stream_cluster_grid, stream_rule;
};

struct FitInfo {
  Basis basis = Basis::Sh;      // basis.hpp
  int k = 0;                    // sh
  int clusters = 0, terms = 0;  // cpca: t terms, t + 1 functions per cluster
  std::string bake_hash, scene_hash, tiles_hash;
  Mapping mapping = Mapping::Equirect;
  int width = 0, height = 0;
  glm::dvec3 eye{0.0};
  std::optional<FitGridInfo> grid;
  nlohmann::ordered_json params = nlohmann::ordered_json::object();  // every option used
  // Role → file name in the fit folder: sh {shmaps, emissive, points}; cpca {pixels, bases,
  // emissive, points}. The model's own files are all but emissive and points.
  std::vector<std::pair<std::string, std::string>> files;
  std::string tool;  // provenance
  ShFitStats sh;
  CpcaFitStats cpca;
  std::string vis_indirect_grid;  // vis: the grid of its indirect cpca model
  // Returned by the fit, not written.
  double seconds = 0, seconds_cluster = 0, seconds_dense = 0, seconds_dense_render = 0;

  // One name for the method: "quadrature", "lsq", "ridge:0.01" (fit_method_name's rule), or
  // the basis name for a data-adaptive basis.
  std::string method_spec() const;
  // The whole model's relative residual over the grid lights, when the fit recorded it.
  std::optional<double> residual_rms_relative() const;
};

// Parses fit.json's content (`file` names it in errors).
FitInfo fit_info_from_json(const nlohmann::ordered_json& j, const std::string& file);
// Reads DIR/fit.json. Throws Error IO when missing, BadInput when malformed.
FitInfo read_fit_info(const std::string& dir);
// fit.json's content, in the fits' key order, with the conventions (conventions_json, and for
// cpca its model's formula) and provenance {tool, version}.
nlohmann::ordered_json fit_info_to_json(const FitInfo& f);
// The conventions a fit of `basis` stamps into fit.json and its images: conventions_json(),
// and for cpca the model's formula ("cpca").
nlohmann::ordered_json fit_conventions_json(Basis basis);
// fit.json's "grid" object as a fit of `basis` writes it (and its packs copy it): cpca and vis
// {spec, count, n_theta, n_phi, hemisphere}, sh {spec, count, hemisphere, exact_band,
// weights_sum}.
nlohmann::ordered_json fit_grid_json(const FitGridInfo& g, Basis basis);
// Parses a "grid" object (every key optional; `file` names it in errors).
FitGridInfo fit_grid_from_json(const nlohmann::ordered_json& g, const std::string& file);
// Writes DIR/fit.json atomically (write it last: it marks the fit complete).
void write_fit_info(const std::string& dir, const FitInfo& f);

// Parses a [W, H] array of positive integers at `key` of `j`; throws Error BadInput
// "'<key>' is not [W, H]" naming `file`. Shared by the fit and pack sidecars.
std::pair<int, int> read_size_array(const nlohmann::ordered_json& j, const char* key,
                                    const std::string& file);

}  // namespace pano
