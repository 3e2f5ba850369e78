// Conventions, provenance and checked JSON access (metadata.hpp).
#include "panorelight/core/metadata.hpp"

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"

namespace pano {

json conventions_json() {
  return json{
      {"world_frame", "glTF: right-handed, +Y up, metres; node transforms applied"},
      {"pixel_centres", "+0.5; row 0 at the top"},
      {"equirect",
       "phi = 2pi(x+0.5)/W - pi, e = pi/2 - pi(y+0.5)/H, "
       "V = (sin phi cos e, sin e, -cos phi cos e)"},
      {"cylindrical",
       "phi = 2pi(x+0.5)/W - pi, h = (H/2 - (y+0.5)) 2pi/W, "
       "V = normalize(sin phi, h, -cos phi)"},
      {"light_vector", "unit vector from the surface point toward the light"},
      {"directional_unit",
       "intensity 1 white on a white Lambertian surface facing it = 1 "
       "(irradiance pi, radiance = pi f_r cos)"},
      {"point_falloff", "1/|S-P|^2 default; 'inverse' = 1/|S-P| (seed C0/|L|); 'none'"},
      {"colour", "linear Rec.709 in EXR; sRGB only in PNG previews"},
      {"sh",
       "real orthonormal, Condon-Shortley phase, i = l(l+1)+m, k = (L+1)^2, "
       "polar axis world +Z, phi = atan2(y, x)"},
      {"tile",
       "T_p(L) = pixel p under a unit directional light from L; "
       "C_i(p) = integral T_p(L) Y_i(L) dL; emissive excluded"},
      {"cubemap",
       "OpenEXR envmap=cube: faces +X,-X,+Y,-Y,+Z,-Z stacked vertically; "
       "texel i at 2i/(s-1)-1 (ImfEnvmap)"},
  };
}

json provenance_json(const std::string& tool) {
  return json{{"tool", tool}, {"version", PANO_VERSION}};
}

void check_json_depth(std::string_view text, const std::string& file) {
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;  // the escaped character cannot end the string
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth)
        throw_input(file, "JSON nested deeper than the limit of {} levels (at byte {})",
                    kMaxJsonDepth, i);
    } else if (c == ']' || c == '}') {
      --depth;  // unbalanced brackets are the parser's to report
    }
  }
}

json parse_json(std::string_view text, const std::string& file) {
  check_json_depth(text, file);
  try {
    return json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e999 (fuzz_artifacts)
    throw_input(file, "invalid JSON: {}", e.what());
  }
}

json read_json_file(const std::string& path) {
  return parse_json(read_file(path), path);
}

void write_json_file(const std::string& path, const json& j) {
  write_file_atomic(path, j.dump(2) + "\n");
}

const json& require(const json& j, const char* key, const std::string& file) {
  if (!j.is_object() || !j.contains(key)) throw_input(file, "missing '{}'", key);
  return j.at(key);
}

double require_number(const json& j, const char* key, const std::string& file) {
  const json& v = require(j, key, file);
  if (!v.is_number()) throw_input(file, "'{}' is not a number", key);
  return v.get<double>();
}

int require_int(const json& j, const char* key, const std::string& file) {
  const json& v = require(j, key, file);
  if (!v.is_number_integer()) throw_input(file, "'{}' is not an integer", key);
  return v.get<int>();
}

std::string require_string(const json& j, const char* key, const std::string& file) {
  const json& v = require(j, key, file);
  if (!v.is_string()) throw_input(file, "'{}' is not a string", key);
  return v.get<std::string>();
}

// Optional fields: absent or null → nullopt; present with another type → Error BadInput.
const json* optional_field(const json& j, const char* key) {
  auto it = j.find(key);
  return it == j.end() || it->is_null() ? nullptr : &*it;
}

std::optional<double> optional_number(const json& j, const char* key, const std::string& file) {
  const json* v = optional_field(j, key);
  if (!v) return std::nullopt;
  if (!v->is_number()) throw_input(file, "'{}' is not a number", key);
  return v->get<double>();
}

std::optional<std::string> optional_string(const json& j, const char* key,
                                           const std::string& file) {
  const json* v = optional_field(j, key);
  if (!v) return std::nullopt;
  if (!v->is_string()) throw_input(file, "'{}' is not a string", key);
  return v->get<std::string>();
}

std::optional<uint64_t> optional_count(const json& j, const char* key, const std::string& file) {
  const json* v = optional_field(j, key);
  if (!v) return std::nullopt;
  if (!v->is_number_integer() || v->get<int64_t>() < 0)
    throw_input(file, "'{}' is not a count", key);
  return v->get<uint64_t>();
}

bool optional_bool(const json& j, const char* key, const std::string& file) {
  const json* v = optional_field(j, key);
  if (!v) return false;
  if (!v->is_boolean()) throw_input(file, "'{}' is not true or false", key);
  return v->get<bool>();
}

std::vector<double> optional_numbers(const json& j, const char* key, const std::string& file) {
  std::vector<double> r;
  const json* v = optional_field(j, key);
  if (!v) return r;
  if (!v->is_array()) throw_input(file, "'{}' is not an array of numbers", key);
  for (const json& x : *v) {
    if (!x.is_number()) throw_input(file, "'{}' is not an array of numbers", key);
    r.push_back(x.get<double>());
  }
  return r;
}

const json& optional_object(const json& j, const char* key, const std::string& file) {
  static const json empty = json::object();
  const json* v = optional_field(j, key);
  if (!v) return empty;
  if (!v->is_object()) throw_input(file, "'{}' is not an object", key);
  return *v;
}

}  // namespace pano
