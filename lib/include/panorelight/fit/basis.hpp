// panorelight — the bases a fit produces and every later stage reads (fit.json and pack.json
// "basis", relight.json params.basis): SH maps (shmap.hpp), clustered PCA (cpca.hpp) and the
// vis basis (direct_vis.hpp: visibility bits + a cpca indirect model).
#pragma once
#include <string>

namespace pano {

enum class Basis { Sh, Cpca, Vis };
// "sh" | "cpca" | "vis". Throws Error Usage when `file_or_option` is an option ("--basis"),
// else Error BadInput naming the file.
Basis parse_basis(const std::string& s, const std::string& file_or_option);
std::string basis_name(Basis b);

}  // namespace pano
