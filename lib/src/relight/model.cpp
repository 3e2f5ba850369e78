// Relightable models of any basis (model.hpp): the dispatch on fit.json / pack.json and the
// SH adapter over relight.hpp's kernels.
#include "panorelight/relight/model.hpp"

#include <filesystem>

#include "panorelight/core/error.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/fit/shmap.hpp"

namespace fs = std::filesystem;

namespace pano {
namespace {

class ShRelightModel : public RelightModel {
 public:
  explicit ShRelightModel(ShMaps maps) : k_(maps.k), blocked_(block_shmaps(maps)) {
    width = maps.width;
    height = maps.height;
    pano = maps.pano;
    emissive = std::move(maps.emissive);
    bake_hash = maps.bake_hash;
    source = maps.source;
  }
  Basis basis() const override { return Basis::Sh; }
  std::string describe() const override { return fmt::format("sh k = {}", k_); }
  uint64_t memory_bytes() const override { return blocked_.bytes(); }
  void add_directional(const Light& light, RelightAccum& acc) const override {
    std::vector<float> w = directional_weights(light, k_);
    relight_weights(blocked_, w.data(), acc);
  }
  void add_point(const PointMap& points, const Light& light, RelightAccum& acc) const override {
    relight_point(blocked_, points, light, acc);
  }
  nlohmann::ordered_json add_environment(const EnvImage& env, double intensity,
                                         RelightAccum& acc) const override {
    EnvCoeffs e = project_env(env, k_);
    std::vector<float> w = env_weights(e);
    if (intensity != 1.0)
      for (float& x : w) x = float(double(x) * intensity);
    relight_weights(blocked_, w.data(), acc);
    return {{"projection", "SH"}, {"E", e.e}};
  }

 private:
  int k_;
  BlockedShMaps blocked_;
};

}  // namespace

Basis model_basis(const std::string& dir) {
  std::error_code ec;
  if (!fs::exists(fs::path(dir) / "pack.json", ec) && !fs::exists(fs::path(dir) / "fit.json", ec))
    return Basis::Sh;  // neither: the SH readers report what is missing, as they always have
  return read_model_info(dir).basis();
}

std::unique_ptr<RelightModel> make_model(ShMaps maps) {
  return std::make_unique<ShRelightModel>(std::move(maps));
}

std::unique_ptr<RelightModel> load_model(const std::string& dir) {
  std::unique_ptr<RelightModel> m;
  const Basis basis = model_basis(dir);
  if (basis == Basis::Cpca) {
    m = make_model(load_cpca_model(dir));
  } else if (surface_basis(basis)) {
    m = load_vis_model(dir);
  } else {
    m = make_model(load_shmaps(dir));
  }
  m->info = read_model_info(dir);  // after the loaders, which name what is missing
  return m;
}

}  // namespace pano
