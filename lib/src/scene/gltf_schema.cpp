// panorelight — the glTF 2.0 core schema's types, checked on the JSON before tinygltf reads it.
//
// tinygltf replaces a value of the wrong JSON type by the property's default (a
// pbrMetallicRoughness given as an array loads as absent, a texture index of -1 as "no
// texture"), so a broken file would bake as something it does not say. This walk follows the
// glTF 2.0 core schema (https://github.com/KhronosGroup/glTF/tree/main/specification/2.0/schema),
// one table below, and refuses what the Khronos glTF-Validator reports as a schema error:
// a wrong JSON type, a missing required property, an index that is not an integer ≥ 0 (or is
// beyond 2^31 - 1, what tinygltf stores), a number outside its range, an array of the wrong
// length, a duplicate in a list of nodes or extension names, an asset.version that is not
// "2.<minor>". Each refusal names the property by its JSON path, e.g.
// "materials[0].pbrMetallicRoughness: expected an object, got an array".
//
// What the validator only warns about is a Scene warning, not a refusal: a property the core
// schema does not define (ignored), an enum value it does not list (tinygltf and the loader
// check the ones they use and refuse those they cannot render). An empty array where the
// schema asks for at least one item (an error for the validator) is a warning too: it means
// the same as an absent one. Extension objects are only checked to be objects; the extensions
// the loader implements check their own contents. `extras` may hold any JSON value. Integers
// written as floats (1.0) are refused: tinygltf would read them as absent.
//
// The walk follows the schema, not the document, so its recursion depth is the schema's.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <set>

#include "gltf_internal.hpp"
#include "panorelight/core/error.hpp"

namespace pano::gltf {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr size_t kNoMax = std::numeric_limits<size_t>::max();
constexpr size_t kMaxWarnings = 20;  // then one line counting the rest

enum class Kind { Any, Object, Array, Map, Index, Integer, Number, String, Boolean, Version };

struct ObjectSpec;

// What one JSON value must be.
struct Spec {
  Kind kind = Kind::Any;
  double lo = -kInf, hi = kInf;  // Integer, Number: bounds (inclusive unless lo_open)
  bool lo_open = false;
  int64_t multiple_of = 0;                   // Integer
  std::vector<int64_t> ints;                 // Integer: the values glTF lists (others: a warning)
  std::vector<std::string> strings;          // String: the values glTF lists (others: a warning)
  std::shared_ptr<const Spec> item;          // Array and Map items
  size_t min_items = 0, max_items = kNoMax;  // Array (min 1: empty is a warning)
  bool unique = false;                       // Array: duplicates refused
  const ObjectSpec* object = nullptr;        // Object
};

struct Property {
  std::string name;
  Spec spec;
  bool required = false;
};

// An object's properties; "extensions" (an object of objects) and "extras" (any value) are
// allowed on every object, as in the schema's glTFProperty.
struct ObjectSpec {
  std::vector<Property> props;
};

Spec index() {
  Spec s;
  s.kind = Kind::Index;
  return s;
}
Spec integer(double lo, double hi = kInf) {
  Spec s;
  s.kind = Kind::Integer;
  s.lo = lo;
  s.hi = hi;
  return s;
}
Spec int_enum(std::vector<int64_t> values) {
  Spec s;
  s.kind = Kind::Integer;
  s.ints = std::move(values);
  return s;
}
Spec number(double lo = -kInf, double hi = kInf) {
  Spec s;
  s.kind = Kind::Number;
  s.lo = lo;
  s.hi = hi;
  return s;
}
Spec positive() {
  Spec s = number(0);
  s.lo_open = true;
  return s;
}
Spec string() {
  Spec s;
  s.kind = Kind::String;
  return s;
}
Spec str_enum(std::vector<std::string> values) {
  Spec s = string();
  s.strings = std::move(values);
  return s;
}
Spec boolean() {
  Spec s;
  s.kind = Kind::Boolean;
  return s;
}
Spec version() {
  Spec s;
  s.kind = Kind::Version;
  return s;
}
Spec object(const ObjectSpec& o) {
  Spec s;
  s.kind = Kind::Object;
  s.object = &o;
  return s;
}
Spec array(Spec item, size_t min_items = 1, size_t max_items = kNoMax) {
  Spec s;
  s.kind = Kind::Array;
  s.item = std::make_shared<const Spec>(std::move(item));
  s.min_items = min_items;
  s.max_items = max_items;
  return s;
}
Spec unique_array(Spec item) {
  Spec s = array(std::move(item));
  s.unique = true;
  return s;
}
Spec map(Spec item) {
  Spec s;
  s.kind = Kind::Map;
  s.item = std::make_shared<const Spec>(std::move(item));
  return s;
}

// A top-level element (glTFChildOfRootProperty): its properties and a name.
ObjectSpec child_of_root(std::vector<Property> props) {
  props.push_back({"name", string()});
  return ObjectSpec{std::move(props)};
}

const std::vector<int64_t> kComponentTypes{5120, 5121, 5122, 5123, 5125, 5126};

// The glTF 2.0 core schema: member order is dependency order.
struct Schema {
  ObjectSpec asset{{{"copyright", string()},
                    {"generator", string()},
                    {"version", version(), true},
                    {"minVersion", version()}}};
  ObjectSpec sparse_indices{{{"bufferView", index(), true},
                             {"byteOffset", integer(0)},
                             {"componentType", int_enum({5121, 5123, 5125}), true}}};
  ObjectSpec sparse_values{{{"bufferView", index(), true}, {"byteOffset", integer(0)}}};
  ObjectSpec sparse{{{"count", integer(1), true},
                     {"indices", object(sparse_indices), true},
                     {"values", object(sparse_values), true}}};
  ObjectSpec accessor = child_of_root(
      {{"bufferView", index()},
       {"byteOffset", integer(0)},
       {"componentType", int_enum(kComponentTypes), true},
       {"normalized", boolean()},
       {"count", integer(1), true},
       {"type", str_enum({"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"}), true},
       {"max", array(number(), 1, 16)},
       {"min", array(number(), 1, 16)},
       {"sparse", object(sparse)}});
  ObjectSpec channel_target{
      {{"node", index()},
       {"path", str_enum({"translation", "rotation", "scale", "weights"}), true}}};
  ObjectSpec channel{{{"sampler", index(), true}, {"target", object(channel_target), true}}};
  ObjectSpec animation_sampler{{{"input", index(), true},
                                {"interpolation", str_enum({"LINEAR", "STEP", "CUBICSPLINE"})},
                                {"output", index(), true}}};
  ObjectSpec animation = child_of_root({{"channels", array(object(channel)), true},
                                        {"samplers", array(object(animation_sampler)), true}});
  ObjectSpec buffer = child_of_root({{"uri", string()}, {"byteLength", integer(1), true}});
  ObjectSpec buffer_view = child_of_root([] {
    Spec stride = integer(4, 252);
    stride.multiple_of = 4;
    return std::vector<Property>{{"buffer", index(), true},
                                 {"byteOffset", integer(0)},
                                 {"byteLength", integer(1), true},
                                 {"byteStride", stride},
                                 {"target", int_enum({34962, 34963})}};
  }());
  ObjectSpec orthographic{{{"xmag", number(), true},
                           {"ymag", number(), true},
                           {"zfar", positive(), true},
                           {"znear", number(0), true}}};
  ObjectSpec perspective{{{"aspectRatio", positive()},
                          {"yfov", positive(), true},
                          {"zfar", positive()},
                          {"znear", positive(), true}}};
  ObjectSpec camera = child_of_root({{"orthographic", object(orthographic)},
                                     {"perspective", object(perspective)},
                                     {"type", str_enum({"perspective", "orthographic"}), true}});
  ObjectSpec image = child_of_root({{"uri", string()},
                                    {"mimeType", str_enum({"image/jpeg", "image/png"})},
                                    {"bufferView", index()}});
  ObjectSpec texture_info{{{"index", index(), true}, {"texCoord", integer(0)}}};
  ObjectSpec normal_texture_info{
      {{"index", index(), true}, {"texCoord", integer(0)}, {"scale", number()}}};
  ObjectSpec occlusion_texture_info{
      {{"index", index(), true}, {"texCoord", integer(0)}, {"strength", number(0, 1)}}};
  ObjectSpec pbr{{{"baseColorFactor", array(number(0, 1), 4, 4)},
                  {"baseColorTexture", object(texture_info)},
                  {"metallicFactor", number(0, 1)},
                  {"roughnessFactor", number(0, 1)},
                  {"metallicRoughnessTexture", object(texture_info)}}};
  ObjectSpec material = child_of_root({{"pbrMetallicRoughness", object(pbr)},
                                       {"normalTexture", object(normal_texture_info)},
                                       {"occlusionTexture", object(occlusion_texture_info)},
                                       {"emissiveTexture", object(texture_info)},
                                       {"emissiveFactor", array(number(0, 1), 3, 3)},
                                       {"alphaMode", str_enum({"OPAQUE", "MASK", "BLEND"})},
                                       {"alphaCutoff", number(0)},
                                       {"doubleSided", boolean()}});
  ObjectSpec primitive{{{"attributes", map(index()), true},
                        {"indices", index()},
                        {"material", index()},
                        {"mode", integer(0, 6)},
                        {"targets", array(map(index()))}}};
  ObjectSpec mesh =
      child_of_root({{"primitives", array(object(primitive)), true}, {"weights", array(number())}});
  ObjectSpec node = child_of_root({{"camera", index()},
                                   {"children", unique_array(index())},
                                   {"skin", index()},
                                   {"matrix", array(number(), 16, 16)},
                                   {"mesh", index()},
                                   {"rotation", array(number(-1, 1), 4, 4)},
                                   {"scale", array(number(), 3, 3)},
                                   {"translation", array(number(), 3, 3)},
                                   {"weights", array(number())}});
  ObjectSpec sampler = child_of_root({{"magFilter", int_enum({9728, 9729})},
                                      {"minFilter", int_enum({9728, 9729, 9984, 9985, 9986, 9987})},
                                      {"wrapS", int_enum({33071, 33648, 10497})},
                                      {"wrapT", int_enum({33071, 33648, 10497})}});
  ObjectSpec scene = child_of_root({{"nodes", unique_array(index())}});
  ObjectSpec skin = child_of_root({{"inverseBindMatrices", index()},
                                   {"skeleton", index()},
                                   {"joints", unique_array(index()), true}});
  ObjectSpec texture = child_of_root({{"sampler", index()}, {"source", index()}});
  ObjectSpec root{{{"extensionsUsed", unique_array(string())},
                   {"extensionsRequired", unique_array(string())},
                   {"accessors", array(object(accessor))},
                   {"animations", array(object(animation))},
                   {"asset", object(asset), true},
                   {"buffers", array(object(buffer))},
                   {"bufferViews", array(object(buffer_view))},
                   {"cameras", array(object(camera))},
                   {"images", array(object(image))},
                   {"materials", array(object(material))},
                   {"meshes", array(object(mesh))},
                   {"nodes", array(object(node))},
                   {"samplers", array(object(sampler))},
                   {"scene", index()},
                   {"scenes", array(object(scene))},
                   {"skins", array(object(skin))},
                   {"textures", array(object(texture))}}};
};

const Schema& schema() {
  static const Schema s;
  return s;
}

std::string join(const std::string& path, const std::string& name) {
  return path.empty() ? name : path + "." + name;
}

// "an integer in [0, 6]", "a number > 0", "an array of 16 numbers" ...
std::string bounds(const Spec& s) {
  auto num = [](double x) { return fmt::format("{}", x); };
  if (s.lo > -kInf && s.hi < kInf) return fmt::format(" in [{}, {}]", num(s.lo), num(s.hi));
  if (s.lo > -kInf) return fmt::format(" {} {}", s.lo_open ? ">" : "≥", num(s.lo));
  if (s.hi < kInf) return fmt::format(" ≤ {}", num(s.hi));
  return "";
}

std::string expected(const Spec& s, bool plural = false) {
  switch (s.kind) {
    case Kind::Object:
    case Kind::Map:
      return plural ? "objects" : "an object";
    case Kind::Array:
      return plural ? "arrays" : "an array";
    case Kind::Index:
      return plural ? "integers ≥ 0" : "an integer ≥ 0";
    case Kind::Integer:
      return (plural ? "integers" : "an integer") + bounds(s) +
             (s.multiple_of ? fmt::format(" and a multiple of {}", s.multiple_of) : "");
    case Kind::Number:
      return (plural ? "numbers" : "a number") + bounds(s);
    case Kind::String:
      return plural ? "strings" : "a string";
    case Kind::Boolean:
      return plural ? "booleans" : "a boolean (true or false)";
    case Kind::Version:
      return "a version string \"<major>.<minor>\"";
    case Kind::Any:
      break;
  }
  return "any value";
}

std::string array_expected(const Spec& s) {
  std::string items = expected(*s.item, true);
  if (s.min_items == s.max_items) return fmt::format("an array of {} {}", s.min_items, items);
  if (s.max_items != kNoMax)
    return fmt::format("an array of {} to {} {}", s.min_items, s.max_items, items);
  return fmt::format("an array of {}", items);
}

std::string got(const nlohmann::json& v) {
  if (v.is_object()) return "an object";
  if (v.is_array()) return "an array";
  std::string d = v.dump();
  if (d.size() > 40) d = d.substr(0, 37) + "...";
  if (v.is_number_float() && d.find_first_of(".eE") == std::string::npos) d += ".0";
  return d;
}

class Checker {
 public:
  Checker(const std::string& file, std::vector<std::string>& warnings)
      : file_(file), warnings_(warnings) {}

  void value(const nlohmann::json& v, const Spec& s, const std::string& path) {
    switch (s.kind) {
      case Kind::Any:
        return;
      case Kind::Object:
        if (!v.is_object()) type_error(v, s, path);
        return object(v, *s.object, path);
      case Kind::Map:
        if (!v.is_object()) type_error(v, s, path);
        if (v.empty()) empty(path, "object");
        for (const auto& [key, item] : v.items()) value(item, *s.item, join(path, key));
        return;
      case Kind::Array:
        return array(v, s, path);
      case Kind::Index:
        if (!v.is_number_unsigned() ||
            v.get<uint64_t>() > uint64_t(std::numeric_limits<int>::max()))
          type_error(v, s, path, v.is_number_unsigned() ? " (beyond 2^31 - 1)" : "");
        return;
      case Kind::Integer:
        return integer(v, s, path);
      case Kind::Number:
        if (!v.is_number()) type_error(v, s, path);
        if (double x = v.get<double>(); x < s.lo || x > s.hi || (s.lo_open && x == s.lo))
          type_error(v, s, path);
        return;
      case Kind::String:
        if (!v.is_string()) type_error(v, s, path);
        if (!s.strings.empty() &&
            std::find(s.strings.begin(), s.strings.end(), v.get<std::string>()) == s.strings.end())
          warn("{}: value {} is not one glTF 2.0 defines", path, got(v));
        return;
      case Kind::Boolean:
        if (!v.is_boolean()) type_error(v, s, path);
        return;
      case Kind::Version:
        return version(v, s, path);
    }
  }

  void finish() {
    if (dropped_ > 0)
      warnings_.push_back(fmt::format("... and {} more glTF schema warnings", dropped_));
  }

 private:
  void object(const nlohmann::json& v, const ObjectSpec& o, const std::string& path) {
    for (const Property& p : o.props) {
      auto it = v.find(p.name);
      if (it == v.end()) {
        if (p.required)
          throw_input(file_, "{}: missing (a required property in glTF 2.0)", join(path, p.name));
        continue;
      }
      value(*it, p.spec, join(path, p.name));
    }
    for (const auto& kv : v.items()) {  // not a structured binding: clang 14 cannot capture one
      const std::string& key = kv.key();
      const nlohmann::json& item = kv.value();
      if (key == "extensions") {
        extensions(item, join(path, key));
      } else if (key != "extras" &&
                 std::none_of(o.props.begin(), o.props.end(),
                              [&](const Property& p) { return p.name == key; })) {
        warn("{}: property not defined by glTF 2.0 (ignored)", join(path, key));
      }
    }
  }

  void extensions(const nlohmann::json& v, const std::string& path) {
    if (!v.is_object())
      throw_input(file_, "{}: expected an object (of extension objects), got {}", path, got(v));
    for (const auto& [name, ext] : v.items())
      if (!ext.is_object())
        throw_input(file_, "{}: expected an object, got {}", join(path, name), got(ext));
  }

  void array(const nlohmann::json& v, const Spec& s, const std::string& path) {
    if (!v.is_array())
      throw_input(file_, "{}: expected {}, got {}", path, array_expected(s), got(v));
    if (v.empty() && s.min_items == 1) return empty(path, "array");
    if (v.size() < s.min_items || v.size() > s.max_items)
      throw_input(file_, "{}: expected {}, got {} item{}", path, array_expected(s), v.size(),
                  v.size() == 1 ? "" : "s");
    for (size_t i = 0; i < v.size(); ++i) value(v[i], *s.item, fmt::format("{}[{}]", path, i));
    if (s.unique) {
      std::set<std::string> seen;
      for (size_t i = 0; i < v.size(); ++i)
        if (!seen.insert(v[i].dump()).second)
          throw_input(file_, "{}[{}]: {} is listed twice (glTF 2.0 requires unique items)", path, i,
                      got(v[i]));
    }
  }

  void integer(const nlohmann::json& v, const Spec& s, const std::string& path) {
    if (!v.is_number_integer()) type_error(v, s, path);
    double x = v.is_number_unsigned() ? double(v.get<uint64_t>()) : double(v.get<int64_t>());
    if (x < s.lo || x > s.hi) type_error(v, s, path);
    if (s.multiple_of && v.get<int64_t>() % s.multiple_of != 0) type_error(v, s, path);
    if (!s.ints.empty() &&
        std::none_of(s.ints.begin(), s.ints.end(), [&](int64_t e) { return v == e; }))
      warn("{}: value {} is not one glTF 2.0 defines", path, got(v));
  }

  void version(const nlohmann::json& v, const Spec& s, const std::string& path) {
    if (!v.is_string()) type_error(v, s, path);
    const std::string t = v.get<std::string>();
    auto dot = t.find('.');
    auto digits = [&](size_t from, size_t to) {
      return to > from && std::all_of(t.begin() + long(from), t.begin() + long(to),
                                      [](char c) { return c >= '0' && c <= '9'; });
    };
    if (dot == std::string::npos || !digits(0, dot) || !digits(dot + 1, t.size()))
      type_error(v, s, path);
    if (t.substr(0, dot) != "2")
      throw_input(file_, "{}: glTF {} (only glTF 2.x is read)", path, got(v));
  }

  void empty(const std::string& path, const char* what) {
    warn("{}: empty {} (glTF 2.0 requires at least one item; read as absent)", path, what);
  }

  [[noreturn]] void type_error(const nlohmann::json& v, const Spec& s, const std::string& path,
                               const char* note = "") {
    throw_input(file_, "{}: expected {}, got {}{}", path, expected(s), got(v), note);
  }

  template <typename... A>
  void warn(fmt::format_string<A...> f, A&&... a) {
    if (warnings_.size() - first_ >= kMaxWarnings) {
      ++dropped_;
      return;
    }
    warnings_.push_back(fmt::format(f, std::forward<A>(a)...));
  }

  const std::string& file_;
  std::vector<std::string>& warnings_;
  size_t first_ = warnings_.size();
  size_t dropped_ = 0;
};

}  // namespace

void check_schema(const nlohmann::json& j, const std::string& file,
                  std::vector<std::string>& warnings) {
  if (!j.is_object()) throw_input(file, "glTF JSON root is not an object, got {}", got(j));
  Checker c(file, warnings);
  c.value(j, object(schema().root), "");
  c.finish();
}

}  // namespace pano::gltf
