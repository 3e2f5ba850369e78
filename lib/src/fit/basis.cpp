// The bases' names (fit/basis.hpp).
#include "panorelight/fit/basis.hpp"

#include "panorelight/core/error.hpp"

namespace pano {

Basis parse_basis(const std::string& s, const std::string& file_or_option) {
  if (s == "sh") return Basis::Sh;
  if (s == "cpca") return Basis::Cpca;
  if (s == "vis") return Basis::Vis;
  if (s == "traced") return Basis::Traced;
  if (file_or_option.starts_with("--"))
    throw_usage("{} {}: expected sh, cpca, vis or traced", file_or_option, s);
  throw_input(file_or_option, "unknown basis '{}' (this reader knows sh, cpca, vis and traced)", s);
}

std::string basis_name(Basis b) {
  switch (b) {
    case Basis::Sh:
      return "sh";
    case Basis::Cpca:
      return "cpca";
    case Basis::Vis:
      return "vis";
    case Basis::Traced:
      return "traced";
  }
  return "sh";
}

}  // namespace pano
