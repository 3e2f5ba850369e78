// panorelight — the bases a fit produces and every later stage reads (fit.json and pack.json
// "basis", relight.json params.basis): SH maps (shmap.hpp), clustered PCA (cpca.hpp), the vis
// basis (direct_vis.hpp: visibility bits + a cpca indirect model) and the traced basis (the same
// surface, its direct light's visibility traced against the occluder proxy at relight time, +
// the cpca indirect model).
#pragma once
#include <string>

namespace pano {

enum class Basis { Sh, Cpca, Vis, Traced };
// The bases whose direct light is computed from the stored surface (direct.bin: BRDF inputs per
// pixel) and whose bounces are a cpca model in indirect/: vis and traced.
inline bool surface_basis(Basis b) {
  return b == Basis::Vis || b == Basis::Traced;
}
// "sh" | "cpca" | "vis" | "traced". Throws Error Usage when `file_or_option` is an option
// ("--basis"), else Error BadInput naming the file.
Basis parse_basis(const std::string& s, const std::string& file_or_option);
std::string basis_name(Basis b);

}  // namespace pano
