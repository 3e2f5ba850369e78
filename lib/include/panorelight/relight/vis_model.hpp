// panorelight — a vis or traced model (direct_vis.hpp) as read from OUT/fit or OUT/pack, in the
// parts both relighters use: the CPU's (model.hpp make_model, vis_relight.cpp) and the GL
// relighter's (gl/vis_gl.hpp for the direct light, gl/cpca_gl.hpp for the indirect model).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "panorelight/bake/occluders.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/fit/direct_vis.hpp"
#include "panorelight/math/panorama.hpp"

namespace pano {

struct VisModel {
  DirectVisibility direct;
  std::optional<CpcaModel> indirect;   // the bounces' cpca model; none for a bake without bounces
  std::optional<OccluderProxy> proxy;  // the traced basis's occluders.bin (vis: none)
  std::vector<float> emissive;         // W·H·3 (the top folder's emissive.exr)
  PanoramaSpec pano;                   // mapping and size from the sidecar
  std::string source;                  // "fit" or "pack:<format>"
  int width() const { return direct.width; }
  int height() const { return direct.height; }
};

// Reads a vis or traced fit or pack: direct.bin, indirect/ (and occluders.bin) checked against the
// sidecar (files listed and, in a pack, their hashes; bake hash and size of every part). Throws
// Error BadInput/IO naming the file.
VisModel load_vis(const std::string& dir);

}  // namespace pano
