// panorelight — replaying a bake: the Baker (bake.hpp) of a finished bake folder rebuilt from
// its manifest, so a later stage can render any grid light again instead of reading it from
// ref/ or a tile store (the streamed fit of dense grids, cpca.hpp fit_cpca_stream; the floor
// of a bake without tiles, floor.hpp).
//
// The scene is loaded from the manifest's scene_file (as pano-bake was given it: relative to
// the working directory, as Makefile.assets runs every stage from the same one) and must have
// the manifest's scene_hash; the eye, panorama (mapping, size, orientation) and the global
// illumination options (params.gi) are the bake's. Every render is a pure function of those
// and the light (bake.hpp "Determinism"), so a replayed light has the bytes pano-bake would
// have computed for it — in float: ref/NNNN.exr stores the same values rounded to half.
#pragma once
#include <memory>
#include <string>

#include "panorelight/bake/bake.hpp"
#include "panorelight/bake/manifest.hpp"
#include "panorelight/scene/scene.hpp"

namespace pano {

struct BakeReplay {
  std::string bake_dir;
  BakeManifest manifest;
  std::unique_ptr<Scene> scene;  // kept alive for the Baker's tracer and GI operators
  std::unique_ptr<Baker> baker;
  // Renders grid light `index` (a directional light of colour 1, intensity 1 from
  // manifest.grid.dirs[index]) into rgb (W·H·3 floats); returns the shadow rays traced.
  uint64_t render_grid_light(size_t index, float* rgb) const;
};

// GiOptions from a manifest's params.gi (GiOptions::to_json); a missing entry is bounces 0.
// Throws Error BadInput naming `file` for a malformed one.
GiOptions gi_options_from_json(const nlohmann::ordered_json& params, const std::string& file);

// Rebuilds the Baker of `bake_dir`. Throws Error BadInput naming the manifest when the scene
// file is missing or its content hash is not the bake's (the scene changed since the bake),
// IO when it cannot be read.
BakeReplay replay_bake(const std::string& bake_dir);

}  // namespace pano
