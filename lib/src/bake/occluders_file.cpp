// occluders.bin (bake/occluders.hpp): the occluder proxy written and read, its vertex and index
// buffers through meshoptimizer's codecs inside a blob (core/blob.hpp).
#include <meshoptimizer.h>

#include <cmath>

#include "panorelight/bake/occluders.hpp"
#include "panorelight/core/blob.hpp"
#include "panorelight/core/error.hpp"

namespace pano {

using json = nlohmann::ordered_json;

namespace {

constexpr const char* kMagic = "PANOOC01";
constexpr size_t kMaxCount = size_t(1) << 28;  // vertices or indices of one mesh

std::vector<uint8_t> encode_vertices(const void* v, size_t count, size_t size) {
  std::vector<uint8_t> out(meshopt_encodeVertexBufferBound(count, size));
  out.resize(meshopt_encodeVertexBuffer(out.data(), out.size(), v, count, size));
  return out;
}

std::vector<uint8_t> encode_indices(const std::vector<uint32_t>& idx, size_t vertices) {
  std::vector<uint8_t> out(meshopt_encodeIndexBufferBound(idx.size(), vertices));
  out.resize(meshopt_encodeIndexBuffer(out.data(), out.size(), idx.data(), idx.size()));
  return out;
}

const char* wrap_name(Wrap w) {
  return w == Wrap::Repeat ? "repeat" : w == Wrap::Clamp ? "clamp" : "mirror";
}
Wrap parse_wrap(const json& j, const std::string& path) {
  const std::string s = j.is_string() ? j.get<std::string>() : "";
  if (s == "repeat") return Wrap::Repeat;
  if (s == "clamp") return Wrap::Clamp;
  if (s == "mirror") return Wrap::Mirror;
  throw_input(path, "mask wrap '{}' (repeat, clamp or mirror)", s);
}

size_t count_of(const json& meta, const char* key, const std::string& path) {
  const json& c = meta.at("counts");
  if (!c.contains(key) || !c[key].is_number_unsigned() || c[key].get<uint64_t>() > kMaxCount)
    throw_input(path, "counts.{} missing or out of range", key);
  return c[key].get<size_t>();
}

template <class T>
std::vector<T> decode_vertices(const Blob& b, const char* name, size_t count,
                               const std::string& path) {
  std::vector<T> out(count);
  const std::vector<uint8_t> enc = b.u8(name);
  if (count > 0 &&
      meshopt_decodeVertexBuffer(out.data(), count, sizeof(T), enc.data(), enc.size()) != 0)
    throw_input(path, "{}: not a meshopt vertex buffer of {} vertices", name, count);
  return out;
}

std::vector<uint32_t> decode_indices(const Blob& b, const char* name, size_t count, size_t vertices,
                                     const std::string& path) {
  if (count % 3 != 0) throw_input(path, "{}: {} indices is not whole triangles", name, count);
  std::vector<uint32_t> out(count);
  const std::vector<uint8_t> enc = b.u8(name);
  if (count > 0 && meshopt_decodeIndexBuffer(out.data(), count, enc.data(), enc.size()) != 0)
    throw_input(path, "{}: not a meshopt index buffer of {} indices", name, count);
  for (size_t i = 0; i < count; ++i)
    if (out[i] >= vertices)
      throw_input(path, "{}: index {} is {}, there are {} vertices", name, i, out[i], vertices);
  return out;
}

bool finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

uint64_t write_occluders(const std::string& path, const OccluderProxy& p, json meta) {
  BlobWriter w;
  w.add("opaque.vertices",
        encode_vertices(p.positions.data(), p.positions.size(), sizeof(glm::vec3)));
  w.add("opaque.indices", encode_indices(p.indices, p.positions.size()));
  w.add("masked.vertices",
        encode_vertices(p.masked_vertices.data(), p.masked_vertices.size(), sizeof(MaskedVertex)));
  w.add("masked.indices", encode_indices(p.masked_indices, p.masked_vertices.size()));
  w.add("masked.material", p.masked_material);
  json materials = json::array(), masks = json::array();
  for (const MaskedMaterial& m : p.masked_materials)
    materials.push_back({{"cutoff", m.cutoff}, {"mask", m.mask}});
  for (size_t i = 0; i < p.masks.size(); ++i) {
    const Texture& t = p.masks[i];
    std::vector<uint8_t> texels(t.data.size());
    for (size_t k = 0; k < texels.size(); ++k)
      texels[k] = uint8_t(std::lround(std::clamp(t.data[k], 0.0f, 1.0f) * 255.0f));
    w.add("mask." + std::to_string(i), texels);
    masks.push_back({{"width", t.width},
                     {"height", t.height},
                     {"wrap_s", wrap_name(t.wrap_s)},
                     {"wrap_t", wrap_name(t.wrap_t)},
                     {"nearest", t.nearest}});
  }
  meta["format"] = "panorelight-occluders";
  meta["bake_hash"] = p.bake_hash;
  meta["target_error_m"] = p.target_error_m;
  meta["error_m"] = p.error_m;
  meta["simplify_scale"] = p.simplify_scale;
  meta["error_relative"] = p.simplify_scale > 0 ? p.error_m / p.simplify_scale : 0.0;
  meta["source_triangles"] = p.source_triangles;
  meta["counts"] = {{"vertices", p.positions.size()},
                    {"indices", p.indices.size()},
                    {"masked_vertices", p.masked_vertices.size()},
                    {"masked_indices", p.masked_indices.size()}};
  meta["masked_materials"] = materials;
  meta["masks"] = masks;
  meta["codec"] = fmt::format("meshopt vertex and index codecs (meshoptimizer {}), then zstd",
                              MESHOPTIMIZER_VERSION);
  return w.write(path, kMagic, meta);
}

OccluderProxy read_occluders(const std::string& path) {
  const Blob b = Blob::read(path, kMagic);
  const json& meta = b.meta();
  OccluderProxy p;
  try {
    if (meta.at("format") != "panorelight-occluders") throw_input(path, "not an occluder proxy");
    p.bake_hash = meta.at("bake_hash").get<std::string>();
    p.target_error_m = meta.at("target_error_m").get<double>();
    p.error_m = meta.at("error_m").get<double>();
    p.simplify_scale = meta.at("simplify_scale").get<double>();
    p.source_triangles = meta.at("source_triangles").get<uint64_t>();
    const size_t nv = count_of(meta, "vertices", path), ni = count_of(meta, "indices", path);
    const size_t mv = count_of(meta, "masked_vertices", path),
                 mi = count_of(meta, "masked_indices", path);
    p.positions = decode_vertices<glm::vec3>(b, "opaque.vertices", nv, path);
    for (size_t i = 0; i < nv; ++i)
      if (!finite(p.positions[i])) throw_input(path, "opaque vertex {} is not finite", i);
    p.indices = decode_indices(b, "opaque.indices", ni, nv, path);
    p.masked_vertices = decode_vertices<MaskedVertex>(b, "masked.vertices", mv, path);
    for (size_t i = 0; i < mv; ++i) {
      const MaskedVertex& v = p.masked_vertices[i];
      if (!finite(v.p) || !std::isfinite(v.uv.x) || !std::isfinite(v.uv.y) ||
          !std::isfinite(v.alpha))
        throw_input(path, "masked vertex {} is not finite", i);
    }
    p.masked_indices = decode_indices(b, "masked.indices", mi, mv, path);
    for (const json& m : meta.at("masks")) {
      Texture t;
      t.channels = 1;
      t.width = m.at("width").get<int>();
      t.height = m.at("height").get<int>();
      if (t.width < 1 || t.height < 1 || t.width > kMaxMaskSize || t.height > kMaxMaskSize)
        throw_input(path, "mask {}: size {}x{} (1..{} a side)", p.masks.size(), t.width, t.height,
                    kMaxMaskSize);
      t.wrap_s = parse_wrap(m.at("wrap_s"), path);
      t.wrap_t = parse_wrap(m.at("wrap_t"), path);
      t.nearest = m.at("nearest").get<bool>();
      const std::vector<uint8_t> texels =
          b.u8("mask." + std::to_string(p.masks.size()), size_t(t.width) * size_t(t.height));
      t.data.resize(texels.size());
      for (size_t k = 0; k < texels.size(); ++k) t.data[k] = float(texels[k]) / 255.0f;
      p.masks.push_back(std::move(t));
    }
    for (const json& m : meta.at("masked_materials")) {
      MaskedMaterial mm;
      mm.cutoff = m.at("cutoff").get<float>();
      mm.mask = m.at("mask").get<int32_t>();
      if (!std::isfinite(mm.cutoff) || mm.cutoff < 0.0f || mm.cutoff > 1.0f)
        throw_input(path, "masked material {}: cutoff {}", p.masked_materials.size(), mm.cutoff);
      if (mm.mask < -1 || mm.mask >= int32_t(p.masks.size()))
        throw_input(path, "masked material {}: mask {} of {}", p.masked_materials.size(), mm.mask,
                    p.masks.size());
      p.masked_materials.push_back(mm);
    }
    p.masked_material = b.u32("masked.material", mi / 3);
    for (size_t t = 0; t < p.masked_material.size(); ++t)
      if (p.masked_material[t] >= p.masked_materials.size())
        throw_input(path, "masked triangle {}: material {} of {}", t, p.masked_material[t],
                    p.masked_materials.size());
  } catch (const json::exception& ex) {
    throw_input(path, "occluder proxy meta: {}", ex.what());
  }
  return p;
}

OccluderProxy read_occluders(const std::string& path, const std::string& bake_hash) {
  OccluderProxy p = read_occluders(path);
  if (p.bake_hash != bake_hash)
    throw_input(path, "from bake {}, the panorama is from bake {}", p.bake_hash, bake_hash);
  return p;
}

}  // namespace pano
