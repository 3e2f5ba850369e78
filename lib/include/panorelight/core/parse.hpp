// panorelight — the option values every tool parses the same way: a vector x,y,z and a size
// WxH. Each throws Error Usage (exit 1) naming the value; no whitespace, no partial parses.
#pragma once
#include <glm/vec3.hpp>
#include <string>

namespace pano {

// Parses "x,y,z" (three finite numbers, strtod syntax); throws Error Usage.
glm::dvec3 parse_vec3(const std::string& s);

// Parses "WxH" (decimal digits, each side 1..max_side); throws Error Usage
// "bad <what> '<s>': expected WxH, e.g. <example>" or "...: each side must be 1..<max_side>".
void parse_wxh(const std::string& s, int& w, int& h, const std::string& what, int max_side,
               const std::string& example);

// A tile store's tile size (pano-rebin --tile, pano-bake --tile): "16x16", 1..4096 each.
void parse_tile_size(const std::string& s, int& w, int& h);

}  // namespace pano
