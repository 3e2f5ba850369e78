// panorelight — pointlight.bin: what the near-field point-light model (relight/pointlight.hpp)
// needs of each pixel and, with bounces, the bake's global-illumination operators. Written by
// pano-bake beside points.exr; the fits and pano-pack carry it into their folders unchanged.
//
// pointlight.bin (blob.hpp, magic "PANOPL02": zstd-compressed arrays, lossless; the
// attic's 25 MB instead of 100 MB raw): the per-pixel arrays and, with
// bounces, the operator's arrays ("gi.*"); meta names the bake_hash, size, eye and counts.
// pano-bake writes it beside points.exr; the fit and pano-pack carry it into their folders.
#pragma once
#include <nlohmann/json.hpp>

#include <glm/vec3.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "panorelight/bake/indirect_operator.hpp"
#include "panorelight/shade/brdf.hpp"

namespace pano {

struct PrimaryData;
class IndirectLight;
class RayTracer;

inline constexpr const char* kPointLightFile = "pointlight.bin";

struct PointLightMaps {
  int width = 0, height = 0;
  std::string bake_hash;
  glm::dvec3 eye{0};
  std::vector<uint8_t> hit;            // 1 hit, 0 miss
  std::vector<glm::vec3> pos, origin;  // P and the shadow-ray origin
  std::vector<glm::vec3> n, ng, v;     // shading normal, geometric normal, toward the eye
  std::vector<BrdfParams> brdf;
  std::optional<IndirectOperator> indirect;  // with bounces
  // Per cache light sample (indirect->ls_org): 1 where the eye does not see it (an occluder
  // the panorama's own surface cannot show: drawn into the shadow map as a box of half-size
  // 0.2 cells).
  std::vector<uint8_t> ls_hidden;
  size_t count() const { return size_t(width) * size_t(height); }
};

// `tracer` finds the cache samples hidden from the eye (occlusion rays from E).
PointLightMaps make_pointlight_maps(const PrimaryData& d, const IndirectLight* gi,
                                    const RayTracer& tracer, const std::string& bake_hash);
// Writes pointlight.bin atomically; `meta` (provenance, conventions) is stored with the counts.
// Returns the bytes written.
// Carries from_dir/pointlight.bin into to_dir (a hard link where it can) when there is one;
// returns whether there was.
bool carry_pointlight(const std::string& from_dir, const std::string& to_dir);
uint64_t write_pointlight(const std::string& path, const PointLightMaps& m,
                          nlohmann::ordered_json meta);
// Throws Error IO (missing) or BadInput naming the file (wrong magic, sizes, indices).
PointLightMaps read_pointlight(const std::string& path);
}  // namespace pano
