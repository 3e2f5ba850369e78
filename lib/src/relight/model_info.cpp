// A model's sidecar, typed (model_info.hpp).
#include "panorelight/relight/model_info.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"

namespace fs = std::filesystem;

namespace pano {

Basis ModelInfo::basis() const {
  return pack ? pack->basis : fit ? fit->basis : Basis::Sh;
}

int ModelInfo::k() const {
  return pack ? pack->k : fit ? fit->k : 0;
}

int ModelInfo::clusters() const {
  return pack ? pack->clusters : fit ? fit->clusters : 0;
}

int ModelInfo::terms() const {
  return pack ? pack->terms : fit ? fit->terms : 0;
}

std::string ModelInfo::format() const {
  return pack ? pack_format_name(pack->format) : "float";
}

std::string ModelInfo::label() const {
  if (basis() == Basis::Cpca) return fmt::format("cpca {}x{} {}", clusters(), terms(), format());
  if (basis() == Basis::Traced) {
    if (clusters() == 0) return fmt::format("traced {}", format());
    return fmt::format("traced + cpca {}x{} {}", clusters(), terms(), format());
  }
  if (basis() == Basis::Vis) {
    const std::string grid = pack ? pack->grid_spec() : fit->grid->spec;
    if (clusters() == 0) return fmt::format("vis {} {}", grid, format());
    return fmt::format("vis {} + cpca {}x{} {}", grid, clusters(), terms(), format());
  }
  return fmt::format("{} k={} {}", basis_name(basis()), k(), format());
}

uint64_t ModelInfo::bytes(const std::string& dir) const {
  if (pack) return pack->size_on_disk;
  const std::string fj = path_join(dir, "fit.json");
  if (!fit || fit->files.empty()) throw_input(fj, "no 'files' object: cannot size the model");
  uint64_t total = 0;
  for (const auto& [role, name] : fit->files) {
    if (role == "emissive" || role == "points") continue;
    const std::string p = path_join(dir, name);
    if (!fs::exists(p)) throw_input(p, "listed in fit.json but missing");
    total += fs::file_size(p);
  }
  return total;
}

ModelInfo read_model_info(const std::string& dir) {
  ModelInfo m;
  if (fs::exists(fs::path(dir) / "pack.json"))
    m.pack = read_pack_info(dir);
  else if (fs::exists(fs::path(dir) / "fit.json"))
    m.fit = read_fit_info(dir);
  else
    throw_io(dir, "neither pack.json nor fit.json: not a model folder");
  return m;
}

}  // namespace pano
