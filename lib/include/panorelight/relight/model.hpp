// panorelight — a relightable model of any basis, as the CPU relighters use it (DESIGN.md
// "Bases"): SH maps (shmap.hpp, relight.hpp) or clustered PCA (cpca.hpp). load_model reads
// OUT/fit or OUT/pack and picks the basis from fit.json / pack.json ("basis"; absent = sh,
// the seed's files). Every model relights
//   directional light from unit L0: I(p) = T̃_p(L0)·colour·intensity
//   point light at S:               I(p) = T̃_p(L̂(p))·colour·scale_toward(L(p)), L(p) = S − P(p)
//                                   (P from the intersection map; miss pixels or |L| ≤ 1e-6: 0)
//   environment E(ω):               I(p) = (1/π) ∫ E(ω) T̃_p(ω) dω
// where T̃_p is the model's reconstruction of the tile T_p; emissive is added once per image
// (RelightAccum::to_image). Results are the same bytes at any thread count.
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "panorelight/math/envmap.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/math/panorama.hpp"
#include "panorelight/relight/model_info.hpp"
#include "panorelight/relight/relight.hpp"

namespace pano {

class ProxyShadows;

struct CpcaModel;
struct DirectVisibility;
struct OccluderProxy;
struct ShMaps;
struct VisModel;

class RelightModel {
 public:
  virtual ~RelightModel() = default;
  virtual Basis basis() const = 0;
  // One line for reports: "sh k = 16", "cpca 256 clusters x 8 terms".
  virtual std::string describe() const = 0;
  virtual void add_directional(const Light& light, RelightAccum& acc) const = 0;
  virtual void add_point(const PointMap& points, const Light& light, RelightAccum& acc) const = 0;
  // Adds the environment times `intensity`; returns what it computed, for relight.json
  // (SH: the coefficients E_ic).
  virtual nlohmann::ordered_json add_environment(const EnvImage& env, double intensity,
                                                 RelightAccum& acc) const = 0;
  // A model whose direct light is traced (the traced basis) adds `light`'s direct light alone
  // and returns true, so that a point light's bounces can come from the near-field model
  // (model_util.hpp add_light); the others add nothing and return false.
  virtual bool add_direct_traced(const Light& light, RelightAccum& acc) const {
    (void)light, (void)acc;
    return false;
  }
  // Such a model's occluder proxy, which also shadows the near-field model's cache samples for
  // its point lights' bounces (pointlight.hpp add_indirect); null for the others.
  virtual const ProxyShadows* proxy_shadows() const { return nullptr; }
  // Bytes the relighter holds for the model (for --max-memory).
  virtual uint64_t memory_bytes() const = 0;

  int width = 0, height = 0;
  PanoramaSpec pano;
  std::vector<float> emissive;  // W·H·3
  std::string bake_hash;
  std::string source;  // "fit" or "pack:<format>"
  ModelInfo info;      // its fit.json or pack.json (load_model; empty for in-memory models)
};

// The basis recorded in OUT/pack/pack.json or OUT/fit/fit.json (Sh when it names none, or
// when neither file exists: the SH readers then report what is missing).
Basis model_basis(const std::string& dir);
// Loads OUT/fit or OUT/pack of any basis. Throws Error BadInput/IO naming the file.
std::unique_ptr<RelightModel> load_model(const std::string& dir);
std::unique_ptr<RelightModel> make_model(ShMaps maps);
std::unique_ptr<RelightModel> make_model(CpcaModel model);
// A vis fit or pack (direct_vis.hpp): direct.bin and the indirect/ cpca model.
std::unique_ptr<RelightModel> load_vis_model(const std::string& dir);
std::unique_ptr<RelightModel> make_model(VisModel model);  // vis_model.hpp's parts
// A vis or traced model in memory: its direct part, the indirect model (null: none) and, for a
// traced one (direct.traced), its occluder proxy.
std::unique_ptr<RelightModel> make_model(DirectVisibility direct,
                                         std::unique_ptr<RelightModel> indirect,
                                         const OccluderProxy* proxy = nullptr);

}  // namespace pano
