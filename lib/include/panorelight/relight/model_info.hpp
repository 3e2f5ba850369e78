// panorelight — what a relighter and the report know of a model from its sidecar: OUT/fit's
// fit.json (fit_info.hpp) or OUT/pack's pack.json (pack_info.hpp), typed.
//   bytes   the bytes the model needs on disk, from its sidecar, never from folder names: a
//           pack's size_on_disk (every file of the model; the emissive and intersection maps
//           travel beside it as extra_files and are not counted), a fit's files except
//           emissive and points (the float coefficient and basis files), sized on disk;
//   label   one short name for charts and tables: "sh k=16 u8", "cpca 1024x2 u8",
//           "sh k=16 float" (a fit).
#pragma once
#include <cstdint>
#include <optional>
#include <string>

#include "panorelight/fit/fit_info.hpp"
#include "panorelight/pack/pack_info.hpp"

namespace pano {

struct ModelInfo {
  std::optional<FitInfo> fit;    // a fit folder
  std::optional<PackInfo> pack;  // a pack folder

  bool is_pack() const { return pack.has_value(); }
  Basis basis() const;
  int k() const;               // sh; 0 for other bases
  int clusters() const;        // cpca; 0 otherwise
  int terms() const;           // cpca; 0 otherwise
  std::string format() const;  // pack format, or "float" for a fit
  std::string label() const;
  // `dir`: the model's folder (a fit's files are sized there). Throws Error BadInput naming
  // the file when a listed file is missing.
  uint64_t bytes(const std::string& dir) const;
};

// Reads DIR/pack.json when present, else DIR/fit.json. Throws Error IO when neither exists,
// BadInput when the sidecar is malformed.
ModelInfo read_model_info(const std::string& dir);

}  // namespace pano
