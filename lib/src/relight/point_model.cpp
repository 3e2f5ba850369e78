// The point-light model of a model folder (pointlight.hpp load_point_model): which one a relight
// uses, and the checks that the file belongs to the model.
#include <filesystem>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/relight/pointlight.hpp"

namespace pano {

PointModel parse_point_model(const std::string& s) {
  if (s == "auto") return PointModel::Auto;
  if (s == "nearfield") return PointModel::Nearfield;
  if (s == "seed") return PointModel::Seed;
  throw_usage("--point-model {}: expected auto, nearfield or seed", s);
}

std::string point_model_name(PointModel m) {
  return m == PointModel::Auto ? "auto" : m == PointModel::Nearfield ? "nearfield" : "seed";
}

DirectionalModel parse_directional_model(const std::string& s) {
  if (s == "basis") return DirectionalModel::Basis;
  if (s == "nearfield") return DirectionalModel::Nearfield;
  throw_usage("--directional-model {}: expected basis or nearfield", s);
}

std::string directional_model_name(DirectionalModel m) {
  return m == DirectionalModel::Basis ? "basis" : "nearfield";
}

std::optional<PointLightMaps> load_point_model(const std::string& dir, PointModel point_model,
                                               bool point_lights, const std::string& bake_hash,
                                               int width, int height) {
  const std::string pl = path_join(dir, kPointLightFile);
  std::error_code ec;
  const bool want =
      point_model == PointModel::Nearfield ||
      (point_model == PointModel::Auto && point_lights && std::filesystem::exists(pl, ec));
  if (!want) return std::nullopt;
  PointLightMaps m = read_pointlight(pl);
  if (m.bake_hash != bake_hash)
    throw_input(pl, "from bake {}, the model is from bake {}", m.bake_hash, bake_hash);
  if (m.width != width || m.height != height)
    throw_input(pl, "size {}x{}, the model is {}x{}", m.width, m.height, width, height);
  return m;
}

}  // namespace pano
