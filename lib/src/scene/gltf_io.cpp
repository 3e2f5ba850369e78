// panorelight — reading a .gltf/.glb with tinygltf, confined to the scene's folder.
//
// Before tinygltf sees the file, a pre-pass over the JSON (nlohmann) checks what tinygltf
// would trust: .glb header and chunk lengths, every buffer/image URI (percent-decoded; data
// URIs must be valid base64; external ones must be relative and stay inside the scene's
// folder, symlinks resolved), and every bufferView against its buffer's byteLength (tinygltf
// reads image bufferViews unchecked). tinygltf then loads with file-system callbacks that
// refuse anything outside the folder (its "." fallback included) and hash every file read,
// and with an image loader that keeps the encoded bytes (decoded later by OpenImageIO).
#include <nlohmann/json.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "gltf_internal.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/metadata.hpp"

namespace fs = std::filesystem;

namespace pano::gltf {
namespace {

struct FsContext {
  std::string file;    // the scene file (for messages)
  fs::path dir;        // canonical scene folder
  std::string prefix;  // dir + "/"
  Hasher* hasher = nullptr;
  std::string refusal;   // first URI refused by the callbacks
  std::string io_error;  // first unreadable file
  std::string io_file;
  std::map<int, std::vector<unsigned char>>* images = nullptr;
};

bool inside(const fs::path& dir, const fs::path& p) {
  fs::path rel = p.lexically_relative(dir);
  if (rel.empty()) return false;
  auto first = *rel.begin();
  return first != ".." && !rel.is_absolute();
}

std::string percent_decode(const std::string& s, bool* ok) {
  std::string out;
  *ok = true;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') {
      out += s[i];
      continue;
    }
    if (i + 2 >= s.size() || !std::isxdigit(static_cast<unsigned char>(s[i + 1])) ||
        !std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      *ok = false;
      return out;
    }
    out += char(std::stoi(s.substr(i + 1, 2), nullptr, 16));
    i += 2;
  }
  return out;
}

bool valid_base64(const std::string& s) {
  if (s.empty() || s.size() % 4 != 0) return false;
  size_t pad = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    char c = s[i];
    bool alnum = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9');
    if (c == '=') {
      ++pad;
      continue;
    }
    if (pad > 0 || !(alnum || c == '+' || c == '/')) return false;
  }
  return pad <= 2;
}

// Checks one buffer/image URI; `what` is e.g. "buffer 0".
// `required`: the file must exist (buffers; images are checked when a material uses them).
void check_uri(const FsContext& ctx, const std::string& what, const std::string& uri,
               bool required) {
  if (uri.rfind("data:", 0) == 0) {
    auto comma = uri.find(',');
    if (comma == std::string::npos || comma < 12 || uri.compare(comma - 7, 7, ";base64") != 0)
      throw_input(ctx.file, "{}: data URI is not base64-encoded", what);
    if (!valid_base64(uri.substr(comma + 1)))
      throw_input(ctx.file, "{}: data URI holds invalid base64", what);
    return;
  }
  if (uri.empty()) throw_input(ctx.file, "{}: empty uri", what);
  bool ok = true;
  std::string dec = percent_decode(uri, &ok);
  if (!ok) throw_input(ctx.file, "{}: uri '{}' has an invalid percent escape", what, uri);
  if (dec.find('\0') != std::string::npos)
    throw_input(ctx.file, "{}: uri '{}' contains a NUL byte", what, uri);
  if (dec[0] == '/' || dec[0] == '\\' ||
      (dec.size() > 1 && dec[1] == ':' && std::isalpha(static_cast<unsigned char>(dec[0]))))
    throw_input(ctx.file, "{}: uri '{}' is an absolute path (must be relative to the scene folder)",
                what, uri);
  auto colon = dec.find(':'), slash = dec.find('/');
  if (colon != std::string::npos && (slash == std::string::npos || colon < slash))
    throw_input(ctx.file,
                "{}: uri '{}' is not a relative file path (only data: URIs and "
                "files in the scene folder are read)",
                what, uri);
  fs::path p = (ctx.dir / dec).lexically_normal();
  if (!inside(ctx.dir, p))
    throw_input(ctx.file, "{}: uri '{}' resolves outside the scene folder", what, uri);
  std::error_code ec;
  if (fs::exists(p, ec)) {
    fs::path c = fs::canonical(p, ec);
    if (ec || !inside(ctx.dir, c))
      throw_input(ctx.file, "{}: uri '{}' resolves outside the scene folder (via a symlink)", what,
                  uri);
  } else if (required) {
    throw_input(ctx.file, "{}: file '{}' not found in the scene folder", what, uri);
  }
}

}  // namespace

bool supported_required_extension(const std::string& e) {
  return e == "KHR_materials_emissive_strength" || e == "KHR_materials_specular" ||
         e == "KHR_materials_ior" || e == "KHR_texture_transform" || e == "KHR_mesh_quantization" ||
         e == "KHR_lights_punctual";
}

namespace {

const nlohmann::json* member(const nlohmann::json& o, const char* key) {
  if (!o.is_object()) return nullptr;
  auto it = o.find(key);
  return it == o.end() ? nullptr : &*it;
}

bool as_uint(const nlohmann::json* v, uint64_t* out) {
  if (!v || !v->is_number_unsigned()) return false;
  *out = v->get<uint64_t>();
  return true;
}

// The JSON pre-pass: URIs and bufferView ranges (declared byteLengths; tinygltf checks that
// the buffers' data has exactly that length).
void prepass(const FsContext& ctx, const nlohmann::json& j) {
  if (!j.is_object()) throw_input(ctx.file, "glTF JSON root is not an object");
  if (auto* req = member(j, "extensionsRequired"); req && req->is_array())
    for (const auto& e : *req)
      if (!e.is_string() || !supported_required_extension(e.get<std::string>()))
        throw_input(ctx.file, "the file requires extension {}, which panorelight does not support",
                    e.dump());
  std::vector<uint64_t> buffer_len;
  if (auto* bufs = member(j, "buffers"); bufs && bufs->is_array()) {
    for (size_t i = 0; i < bufs->size(); ++i) {
      const auto& b = (*bufs)[i];
      uint64_t len = 0;
      if (!as_uint(member(b, "byteLength"), &len))
        throw_input(ctx.file, "buffer {}: missing or invalid byteLength", i);
      buffer_len.push_back(len);
      if (auto* u = member(b, "uri")) {
        if (!u->is_string()) throw_input(ctx.file, "buffer {}: uri is not a string", i);
        check_uri(ctx, fmt::format("buffer {}", i), u->get<std::string>(), true);
      }
    }
  }
  size_t nviews = 0;
  if (auto* views = member(j, "bufferViews"); views && views->is_array()) {
    nviews = views->size();
    for (size_t i = 0; i < views->size(); ++i) {
      const auto& v = (*views)[i];
      uint64_t buf = 0, off = 0, len = 0;
      if (!as_uint(member(v, "buffer"), &buf) || buf >= buffer_len.size())
        throw_input(ctx.file, "bufferView {}: buffer missing or out of range ({} buffers)", i,
                    buffer_len.size());
      if (member(v, "byteOffset") && !as_uint(member(v, "byteOffset"), &off))
        throw_input(ctx.file, "bufferView {}: invalid byteOffset", i);
      if (!as_uint(member(v, "byteLength"), &len))
        throw_input(ctx.file, "bufferView {}: missing or invalid byteLength", i);
      if (off > buffer_len[buf] || len > buffer_len[buf] - off)
        throw_input(
            ctx.file,
            "bufferView {}: byteOffset {} + byteLength {} exceeds buffer {} (byteLength {})", i,
            off, len, buf, buffer_len[buf]);
    }
  }
  if (auto* imgs = member(j, "images"); imgs && imgs->is_array()) {
    for (size_t i = 0; i < imgs->size(); ++i) {
      const auto& im = (*imgs)[i];
      if (auto* u = member(im, "uri")) {
        if (!u->is_string()) throw_input(ctx.file, "image {}: uri is not a string", i);
        check_uri(ctx, fmt::format("image {}", i), u->get<std::string>(), false);
      }
      if (auto* bv = member(im, "bufferView")) {
        uint64_t v = 0;
        if (!as_uint(bv, &v) || v >= nviews)
          throw_input(ctx.file, "image {}: bufferView out of range ({} bufferViews)", i, nviews);
      }
    }
  }
}

uint32_t le32(const std::string& b, size_t at) {
  uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;  // x86-64: little-endian, as .glb
}

// Validates the .glb container and returns its JSON chunk.
std::string glb_json(const std::string& file, const std::string& b) {
  if (b.size() < 20)
    throw_input(file, "truncated .glb: {} bytes, the header and JSON chunk header need 20",
                b.size());
  if (b.compare(0, 4, "glTF") != 0) throw_input(file, "not a .glb file (bad magic)");
  uint32_t version = le32(b, 4), length = le32(b, 8), json_len = le32(b, 12);
  if (version != 2) throw_input(file, ".glb version {} (only 2 is supported)", version);
  if (length > b.size())
    throw_input(file, "truncated .glb: header declares {} bytes, file has {}", length, b.size());
  if (le32(b, 16) != 0x4E4F534Au) throw_input(file, ".glb: first chunk is not JSON");
  if (uint64_t(json_len) + 20 > length)
    throw_input(file, "truncated .glb chunk: JSON chunk of {} bytes exceeds the file ({} bytes)",
                json_len, length);
  uint64_t at = 20 + uint64_t(json_len);
  if (at < length) {
    if (at + 8 > length)
      throw_input(file, "truncated .glb chunk: BIN chunk header cut off at byte {}", length);
    uint32_t bin_len = le32(b, at);
    if (at + 8 + bin_len > length)
      throw_input(file, "truncated .glb chunk: BIN chunk of {} bytes exceeds the file ({} bytes)",
                  bin_len, length);
  }
  return b.substr(20, json_len);
}

bool cb_file_exists(const std::string& abs, void* ud) {
  auto* ctx = static_cast<FsContext*>(ud);
  // tinygltf tries "<basedir>/<uri>" and then "./<uri>": only the first is allowed.
  if (abs.rfind(ctx->prefix, 0) != 0) return false;
  std::error_code ec;
  fs::path p = fs::path(abs).lexically_normal();
  fs::path c = fs::canonical(p, ec);
  if (ec) return false;
  if (!inside(ctx->dir, p) || !inside(ctx->dir, c)) {
    if (ctx->refusal.empty())
      ctx->refusal =
          fmt::format("uri '{}' resolves outside the scene folder", abs.substr(ctx->prefix.size()));
    return false;
  }
  return fs::is_regular_file(c, ec);
}

std::string cb_expand(const std::string& p, void*) {
  return p;
}

bool cb_read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* ud) {
  auto* ctx = static_cast<FsContext*>(ud);
  std::ifstream f(path, std::ios::binary);
  if (f) out->assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  if (!f && !f.eof()) {
    if (ctx->io_error.empty()) {
      ctx->io_error = fmt::format("cannot read '{}': {}", path, std::strerror(errno));
      ctx->io_file = path;
    }
    if (err) *err += "cannot read " + path;
    return false;
  }
  ctx->hasher->add(out->data(), out->size());
  return true;
}

bool cb_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing is disabled";
  return false;
}

bool cb_image(tinygltf::Image* image, const int index, std::string*, std::string*, int, int,
              const unsigned char* bytes, int size, void* ud) {
  auto* ctx = static_cast<FsContext*>(ud);
  (*ctx->images)[index].assign(bytes, bytes + size);
  image->width = image->height = -1;  // decoded later
  return true;
}

std::string first_lines(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  for (auto& c : s)
    if (c == '\n') c = ';';
  return s.empty() ? "tinygltf could not load the file" : s;
}

}  // namespace

LoadedModel read_gltf(const std::string& path) {
  std::string bytes = read_file(path);  // Error IO when unreadable
  if (bytes.empty()) throw_input(path, "empty file (0 bytes): not a glTF scene");
  std::error_code ec;
  fs::path dir = fs::canonical(fs::absolute(fs::path(path)).parent_path(), ec);
  if (ec) throw_io(path, "cannot resolve the scene folder: {}", ec.message());

  LoadedModel lm;
  Hasher h;
  h.add(bytes);
  FsContext ctx;
  ctx.file = path;
  ctx.dir = dir;
  ctx.prefix = dir.string() == "/" ? "/" : dir.string() + "/";
  ctx.hasher = &h;
  ctx.images = &lm.raw_images;

  std::string ext = fs::path(path).extension().string();
  for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  bool binary = bytes.compare(0, 4, "glTF") == 0 || ext == ".glb";
  std::string json_text = binary ? glb_json(path, bytes) : bytes;
  check_json_depth(json_text, path);  // before nlohmann and tinygltf recurse through it
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::exception& e) {
    throw_input(path, "not valid glTF JSON: {}", e.what());
  }
  check_schema(j, path, lm.warnings);  // types first: prepass and tinygltf trust them
  prepass(ctx, j);

  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks(
      tinygltf::FsCallbacks{&cb_file_exists, &cb_expand, &cb_read, &cb_write, &ctx});
  loader.SetImageLoader(&cb_image, &ctx);
  loader.SetPreserveImageChannels(true);
  std::string err, warn;
  bool ok = false;
  if (bytes.size() > std::numeric_limits<unsigned int>::max())
    throw_input(path, "file too large ({} bytes)", bytes.size());
  try {
    if (binary)
      ok = loader.LoadBinaryFromMemory(&lm.model, &err, &warn,
                                       reinterpret_cast<const unsigned char*>(bytes.data()),
                                       static_cast<unsigned int>(bytes.size()), dir.string());
    else
      ok = loader.LoadASCIIFromString(&lm.model, &err, &warn, bytes.data(),
                                      static_cast<unsigned int>(bytes.size()), dir.string());
  } catch (const std::exception& e) {  // e.g. std::out_of_range from a vector::at inside
    throw_input(path, "tinygltf failed: {}", e.what());
  }
  if (!ctx.io_error.empty()) throw_io(ctx.io_file, "{}", ctx.io_error);
  if (!ctx.refusal.empty()) throw_input(path, "{}", ctx.refusal);
  if (!ok) throw_input(path, "{}", first_lines(err));
  lm.source_hash = h.hex();
  return lm;
}

}  // namespace pano::gltf
