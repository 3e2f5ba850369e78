// Option values parsed one way for every tool (parse.hpp).
#include "panorelight/core/parse.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "panorelight/core/error.hpp"

namespace pano {

glm::dvec3 parse_vec3(const std::string& s) {
  glm::dvec3 v(0);
  size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    size_t end = s.find(',', start);
    if ((i < 2) != (end != std::string::npos))
      throw_usage("invalid vector '{}': expected x,y,z", s);
    std::string part = s.substr(start, end == std::string::npos ? std::string::npos : end - start);
    char* stop = nullptr;
    errno = 0;
    double x = std::strtod(part.c_str(), &stop);
    if (part.empty() || std::isspace(static_cast<unsigned char>(part[0])) ||
        stop != part.c_str() + part.size() || errno == ERANGE || !std::isfinite(x))
      throw_usage("invalid vector '{}': component {} '{}' is not a finite number", s, i + 1, part);
    v[i] = x;
    start = end + 1;
  }
  return v;
}

void parse_wxh(const std::string& s, int& w, int& h, const std::string& what, int max_side,
               const std::string& example) {
  const size_t x = s.find('x');
  const size_t max_digits = std::to_string(max_side).size();
  auto num = [&](const std::string& t) {
    if (t.empty() || t.size() > max_digits ||
        t.find_first_not_of("0123456789") != std::string::npos)
      throw_usage("bad {} '{}': expected WxH, e.g. {}", what, s, example);
    const int v = std::stoi(t);
    if (v < 1 || v > max_side)
      throw_usage("bad {} '{}': each side must be 1..{}", what, s, max_side);
    return v;
  };
  if (x == std::string::npos) throw_usage("bad {} '{}': expected WxH, e.g. {}", what, s, example);
  w = num(s.substr(0, x));
  h = num(s.substr(x + 1));
}

void parse_tile_size(const std::string& s, int& w, int& h) {
  parse_wxh(s, w, h, "--tile", 4096, "16x16");
}

}  // namespace pano
