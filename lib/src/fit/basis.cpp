// The bases' names (fit/basis.hpp).
#include "panorelight/fit/basis.hpp"

#include "panorelight/core/error.hpp"

namespace pano {

Basis parse_basis(const std::string& s, const std::string& file_or_option) {
  if (s == "sh") return Basis::Sh;
  if (s == "cpca") return Basis::Cpca;
  if (s == "vis") return Basis::Vis;
  if (file_or_option.starts_with("--"))
    throw_usage("{} {}: expected sh, cpca or vis", file_or_option, s);
  throw_input(file_or_option, "unknown basis '{}' (this reader knows sh, cpca and vis)", s);
}

std::string basis_name(Basis b) {
  return b == Basis::Sh ? "sh" : b == Basis::Cpca ? "cpca" : "vis";
}

}  // namespace pano
