// Helpers over RelightModel (model_util.hpp).
#include "panorelight/relight/model_util.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"

namespace fs = std::filesystem;

namespace pano {

void add_light(const RelightModel& model, const PointMap* points, const Light& light,
               RelightAccum& acc, const PointLightRelighter* nearfield) {
  if (light.type == LightType::Directional) {
    model.add_directional(light, acc);
    return;
  }
  if (nearfield) {
    nearfield->add(light, acc);
    return;
  }
  if (!points) throw_usage("a point light needs the intersection map (points.exr)");
  model.add_point(*points, light, acc);
}

uint64_t model_bytes(const std::string& dir, const nlohmann::ordered_json& meta) {
  const bool pack = meta.is_object() && meta.contains("size_on_disk");
  if (pack) {
    if (!meta["size_on_disk"].is_number_unsigned())
      throw_input(path_join(dir, "pack.json"), "'size_on_disk' is not a byte count");
    return meta["size_on_disk"].get<uint64_t>();
  }
  const std::string fj = path_join(dir, "fit.json");
  if (!meta.is_object() || !meta.contains("files") || !meta["files"].is_object())
    throw_input(fj, "no 'files' object: cannot size the model");
  uint64_t total = 0;
  for (const auto& [role, name] : meta["files"].items()) {
    if (role == "emissive" || role == "points") continue;
    if (!name.is_string()) throw_input(fj, "files.{} is not a file name", role);
    const std::string p = path_join(dir, name.get<std::string>());
    if (!fs::exists(p)) throw_input(p, "listed in fit.json but missing");
    total += fs::file_size(p);
  }
  return total;
}

std::string model_label(const nlohmann::ordered_json& meta) {
  const std::string basis = meta.value("basis", std::string("sh"));
  const std::string format =
      meta.contains("size_on_disk") ? meta.value("format", std::string("?")) : "float";
  if (basis == "cpca")
    return fmt::format("cpca {}x{} {}", meta.value("clusters", 0), meta.value("terms", 0), format);
  return fmt::format("{} k={} {}", basis, meta.value("k", 0), format);
}

}  // namespace pano
