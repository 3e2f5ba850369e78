// panorelight — small helpers over RelightModel (model.hpp) shared by pano-relight and
// pano-report, so neither re-derives them:
//   add_light     one light of a list into an accumulator: add_directional for a directional
//                 light; for a point or spot light the near-field model (pointlight.hpp) when
//                 given, else the model's add_point (the seed's tile lookup, with the
//                 intersection map);
//   model_bytes   the bytes a model needs on disk, read from its metadata, never from folder
//                 names: a pack's pack.json "size_on_disk" (every file of the model; the
//                 emissive and intersection maps travel beside it as extra_files and are not
//                 counted), a fit's fit.json "files" except "emissive" and "points" (the
//                 float coefficient and basis files);
//   model_label   one short name for charts and tables, from fit.json / pack.json:
//                 "sh k=16 u8", "cpca 1024x2 u8", "sh k=16 float" (a fit).
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

#include "panorelight/relight/model.hpp"
#include "panorelight/relight/pointlight.hpp"

namespace pano {

// Throws Error Usage for a point light with neither model (`points` and `nearfield` null).
void add_light(const RelightModel& model, const PointMap* points, const Light& light,
               RelightAccum& acc, const PointLightRelighter* nearfield = nullptr);

// `dir`: the model's folder (fit files are sized there); `meta`: its fit.json or pack.json.
// Throws Error BadInput naming the file when a listed file is missing or size_on_disk absent.
uint64_t model_bytes(const std::string& dir, const nlohmann::ordered_json& meta);

// "<basis> <size> <format>": sh "k=<k>", cpca "<clusters>x<terms>"; format: pack.json
// "format", "float" for a fit.
std::string model_label(const nlohmann::ordered_json& meta);

}  // namespace pano
