// pano-scenegen — glTF writer (gltf_writer.hpp).
#include "gltf_writer.hpp"

#include <cstring>
#include <filesystem>
#include <limits>
#include <set>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"

namespace scenegen {

namespace fs = std::filesystem;

namespace {
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;
constexpr int kFloat = 5126, kUShort = 5123, kUInt = 5125;

void pad4(std::string& s, char c) {
  while (s.size() % 4) s.push_back(c);
}

void put_u32(std::string& s, uint32_t v) {
  char b[4];
  std::memcpy(b, &v, 4);  // little-endian host (x86-64)
  s.append(b, 4);
}
}  // namespace

GltfWriter::GltfWriter(std::string path) : path_(std::move(path)) {
  fs::path p(path_);
  std::string ext = p.extension().string();
  if (ext == ".glb")
    glb_ = true;
  else if (ext != ".gltf")
    pano::throw_usage("output '{}' must end in .gltf or .glb", path_);
  stem_ = p.stem().string();
  dir_ = p.parent_path().string();
}

int GltfWriter::add_view(const void* data, size_t bytes, int target) {
  pad4(bin_, '\0');
  json v{{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", bytes}};
  if (target) v["target"] = target;
  bin_.append(static_cast<const char*>(data), bytes);
  doc_["bufferViews"].push_back(v);
  return int(doc_["bufferViews"].size() - 1);
}

int GltfWriter::add_texture(const Texture8& t, bool nearest) {
  std::string png = encode_png(t);
  json image{{"name", t.name}};
  if (glb_) {
    image["bufferView"] = add_view(png.data(), png.size(), 0);
    image["mimeType"] = "image/png";
  } else {
    std::string uri = "textures/" + stem_ + "_" + t.name + ".png";
    image["uri"] = uri;
    image_files_.emplace_back(uri, std::move(png));
  }
  doc_["images"].push_back(image);
  int filter = nearest ? 9728 : 9729;  // NEAREST : LINEAR
  doc_["samplers"].push_back(json{{"magFilter", filter},
                                  {"minFilter", nearest ? 9728 : 9987},  // LINEAR_MIPMAP_LINEAR
                                  {"wrapS", 10497},
                                  {"wrapT", 10497}});
  int img = int(doc_["images"].size() - 1);
  doc_["textures"].push_back(json{{"sampler", int(doc_["samplers"].size() - 1)}, {"source", img}});
  return int(doc_["textures"].size() - 1);
}

int GltfWriter::add_material(json material) {
  doc_["materials"].push_back(std::move(material));
  return int(doc_["materials"].size() - 1);
}

int GltfWriter::add_mesh(const std::string& name,
                         const std::vector<std::pair<const Mesh*, int>>& prims) {
  json mesh{{"name", name}, {"primitives", json::array()}};
  for (const auto& [m, mat] : prims) {
    if (!m || m->empty()) continue;
    const size_t nv = m->vertex_count();
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (const auto& p : m->positions) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    auto accessor = [&](int view, int ctype, size_t count, const char* type) {
      doc_["accessors"].push_back(
          json{{"bufferView", view}, {"componentType", ctype}, {"count", count}, {"type", type}});
      return int(doc_["accessors"].size() - 1);
    };
    int pos = accessor(add_view(m->positions.data(), nv * 12, kArrayBuffer), kFloat, nv, "VEC3");
    doc_["accessors"][pos]["min"] = {lo.x, lo.y, lo.z};
    doc_["accessors"][pos]["max"] = {hi.x, hi.y, hi.z};
    int nrm = accessor(add_view(m->normals.data(), nv * 12, kArrayBuffer), kFloat, nv, "VEC3");
    int uv = accessor(add_view(m->uvs.data(), nv * 8, kArrayBuffer), kFloat, nv, "VEC2");
    int idx;
    if (nv < 65536) {
      std::vector<uint16_t> s(m->indices.begin(), m->indices.end());
      idx = accessor(add_view(s.data(), s.size() * 2, kElementArrayBuffer), kUShort, s.size(),
                     "SCALAR");
    } else {
      idx = accessor(add_view(m->indices.data(), m->indices.size() * 4, kElementArrayBuffer), kUInt,
                     m->indices.size(), "SCALAR");
    }
    json prim{{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}, {"TEXCOORD_0", uv}}},
              {"indices", idx},
              {"mode", 4}};
    if (mat >= 0) prim["material"] = mat;
    mesh["primitives"].push_back(prim);
    triangles_ += m->triangle_count();
  }
  doc_["meshes"].push_back(mesh);
  return int(doc_["meshes"].size() - 1);
}

int GltfWriter::add_node(json node, bool root) {
  doc_["nodes"].push_back(std::move(node));
  int i = int(doc_["nodes"].size() - 1);
  if (root) roots_.push_back(i);
  return i;
}

int GltfWriter::add_camera_node(const std::string& name, glm::dvec3 p) {
  doc_["cameras"].push_back(json{
      {"name", name},
      {"type", "perspective"},
      {"perspective", {{"aspectRatio", 2.0}, {"yfov", 1.0}, {"znear", 0.01}, {"zfar", 1000.0}}}});
  return add_node(json{{"name", name},
                       {"camera", int(doc_["cameras"].size() - 1)},
                       {"translation", {p.x, p.y, p.z}}});
}

void GltfWriter::write() {
  // Assemble the document in a fixed key order.
  json out;
  json asset{{"version", "2.0"},
             {"generator", std::string("pano-scenegen (panorelight) ") + PANO_VERSION}};
  if (!extras_.empty()) asset["extras"] = extras_;
  out["asset"] = asset;
  std::set<std::string> used;
  if (doc_.contains("materials"))
    for (const auto& m : doc_["materials"])
      if (m.contains("extensions"))
        for (auto it = m["extensions"].begin(); it != m["extensions"].end(); ++it)
          used.insert(it.key());
  if (!used.empty())
    out["extensionsUsed"] = json(std::vector<std::string>(used.begin(), used.end()));
  out["scene"] = 0;
  out["scenes"] = json::array({json{{"name", stem_}, {"nodes", roots_}}});
  for (const char* k : {"nodes", "cameras", "meshes", "materials", "textures", "images", "samplers",
                        "accessors", "bufferViews"})
    if (doc_.contains(k)) out[k] = doc_[k];
  pad4(bin_, '\0');
  json buffer{{"byteLength", bin_.size()}};
  if (!glb_) buffer["uri"] = stem_ + ".bin";
  out["buffers"] = json::array({buffer});

  if (!glb_) {
    if (!image_files_.empty()) pano::make_dirs((fs::path(dir_) / "textures").string());
    for (const auto& [uri, bytes] : image_files_)
      pano::write_file_atomic((fs::path(dir_) / uri).string(), bytes);
    pano::write_file_atomic((fs::path(dir_) / (stem_ + ".bin")).string(), bin_);
    pano::write_file_atomic(path_, out.dump(2) + "\n");
    return;
  }
  // GLB: 12-byte header, JSON chunk (space padded), BIN chunk (zero padded).
  std::string js = out.dump();
  pad4(js, ' ');
  std::string glb;
  put_u32(glb, 0x46546C67);  // "glTF"
  put_u32(glb, 2);
  put_u32(glb, uint32_t(12 + 8 + js.size() + 8 + bin_.size()));
  put_u32(glb, uint32_t(js.size()));
  put_u32(glb, 0x4E4F534A);  // "JSON"
  glb += js;
  put_u32(glb, uint32_t(bin_.size()));
  put_u32(glb, 0x004E4942);  // "BIN\0"
  glb += bin_;
  pano::write_file_atomic(path_, glb);
}

}  // namespace scenegen
