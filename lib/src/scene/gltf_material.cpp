// panorelight — glTF materials, samplers and texture images.
//
// Materials: pbrMetallicRoughness (factors, textures, texCoord 0/1), normalTexture (scale),
// emissive (factor, texture, KHR_materials_emissive_strength), KHR_materials_specular,
// KHR_materials_ior, alphaMode/alphaCutoff, doubleSided, KHR_texture_transform on every
// texture reference (offset, rotation, scale, texCoord override; see TextureRef). Images are
// decoded by OpenImageIO from the bytes tinygltf handed over (never by tinygltf); base colour,
// emissive and specular colour textures are sRGB-decoded to linear (RGB only, alpha stays linear),
// all others are kept as stored. Two-channel (grey + alpha) images become RGBA.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <zlib.h>

#include <cmath>
#include <cstring>
#include <map>

#include "../io/image_oiio.hpp"
#include "gltf_internal.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/io/image.hpp"

namespace pano::gltf {
namespace {

// A file-name extension for OpenImageIO: from the magic bytes, else the hint (a MIME type
// or the image's URI).
std::string sniff_extension(const std::vector<unsigned char>& b, const std::string& hint) {
  auto starts = [&](std::initializer_list<unsigned char> sig) {
    if (b.size() < sig.size()) return false;
    size_t i = 0;
    for (unsigned char c : sig)
      if (b[i++] != c) return false;
    return true;
  };
  if (starts({0x89, 'P', 'N', 'G'})) return "png";
  if (starts({0xFF, 0xD8, 0xFF})) return "jpg";
  if (hint == "image/png") return "png";
  if (hint == "image/jpeg") return "jpg";
  if (hint == "image/webp") return "webp";
  auto dot = hint.rfind('.');
  if (dot != std::string::npos && hint.find('/', dot) == std::string::npos)
    return hint.substr(dot + 1);
  return "png";
}

uint32_t be32(const unsigned char* p) {
  return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | uint32_t(p[3]);
}

// Checks a PNG's chunk framing and CRCs before libpng sees it: libpng reports a truncated or
// damaged file on stderr as well as to OpenImageIO, which would break the tools' one-line error.
void check_png(const std::vector<unsigned char>& b, const std::string& label,
               const std::string& file) {
  size_t at = 8;
  while (true) {
    if (at + 12 > b.size())
      throw_input(file, "{}: truncated PNG ({} bytes, cut inside a chunk header at byte {})", label,
                  b.size(), at);
    uint64_t len = be32(&b[at]);
    if (at + 12 + len > b.size())
      throw_input(file, "{}: truncated PNG ({} bytes, a chunk of {} bytes at byte {} is cut off)",
                  label, b.size(), len, at);
    uLong crc = crc32(0L, &b[at + 4], uInt(len + 4));
    if (crc != be32(&b[at + 8 + len]))
      throw_input(file, "{}: corrupt PNG (CRC mismatch in the chunk at byte {})", label, at);
    bool end = std::memcmp(&b[at + 4], "IEND", 4) == 0;
    at += 12 + len;
    if (end) return;
  }
}

std::string one_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  for (size_t i = 0; (i = s.find('\n', i)) != std::string::npos;) s.replace(i, 1, "; ");
  return s;
}

struct Loader {
  const LoadedModel& lm;
  Scene& scene;
  const std::string& file;
  uint64_t max_texels;
  std::map<int, Texture> decoded;                // image index -> stored values
  std::map<std::pair<int, bool>, int> textures;  // (glTF texture, sRGB) -> Scene::textures

  const Texture& image(int img) {
    auto it = decoded.find(img);
    if (it != decoded.end()) return it->second;
    const auto& im = lm.model.images[size_t(img)];
    std::string label =
        im.uri.empty() ? fmt::format("image {}", img) : fmt::format("image {} ('{}')", img, im.uri);
    auto raw = lm.raw_images.find(img);
    if (raw == lm.raw_images.end() || raw->second.empty())
      throw_input(file, "{}: file not found in the scene folder or empty", label);
    Texture t = decode_image(raw->second, label, im.mimeType.empty() ? im.uri : im.mimeType, file,
                             max_texels);
    return decoded.emplace(img, std::move(t)).first->second;
  }

  Wrap wrap(int mode, int sampler, const char* which) {
    switch (mode) {
      case TINYGLTF_TEXTURE_WRAP_REPEAT:
        return Wrap::Repeat;
      case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE:
        return Wrap::Clamp;
      case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT:
        return Wrap::Mirror;
      default:
        throw_input(file, "sampler {}: {} {} invalid", sampler, which, mode);
    }
  }

  int texture(int tex, bool srgb, const std::string& what) {
    if (tex < 0 || size_t(tex) >= lm.model.textures.size())
      throw_input(file, "{}: texture {} out of range ({} textures)", what, tex,
                  lm.model.textures.size());
    auto key = std::make_pair(tex, srgb);
    if (auto it = textures.find(key); it != textures.end()) return it->second;
    const auto& t = lm.model.textures[size_t(tex)];
    if (t.source < 0 || size_t(t.source) >= lm.model.images.size())
      throw_input(file, "texture {}: source image {} missing or out of range ({} images)", tex,
                  t.source, lm.model.images.size());
    Wrap ws = Wrap::Repeat, wt = Wrap::Repeat;
    bool nearest = false;
    if (t.sampler >= 0) {
      if (size_t(t.sampler) >= lm.model.samplers.size())
        throw_input(file, "texture {}: sampler {} out of range ({} samplers)", tex, t.sampler,
                    lm.model.samplers.size());
      const auto& s = lm.model.samplers[size_t(t.sampler)];
      ws = wrap(s.wrapS, t.sampler, "wrapS");
      wt = wrap(s.wrapT, t.sampler, "wrapT");
      if (s.magFilter != -1 && s.magFilter != TINYGLTF_TEXTURE_FILTER_NEAREST &&
          s.magFilter != TINYGLTF_TEXTURE_FILTER_LINEAR)
        throw_input(file, "sampler {}: magFilter {} invalid", t.sampler, s.magFilter);
      nearest = s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST;
    }
    Texture out = image(t.source);
    if (srgb) {
      int nc = std::min(out.channels, 3);
      for (size_t i = 0; i < out.data.size(); i += size_t(out.channels))
        for (int c = 0; c < nc; ++c)
          out.data[i + size_t(c)] = srgb_to_linear(out.data[i + size_t(c)]);
    }
    out.wrap_s = ws;
    out.wrap_t = wt;
    out.nearest = nearest;
    scene.textures.push_back(std::move(out));
    int idx = int(scene.textures.size() - 1);
    textures.emplace(key, idx);
    return idx;
  }

  // A texture reference; `transform` is its textureInfo's KHR_texture_transform object (or
  // null when it has none).
  TextureRef ref(int tex, int texcoord, const tinygltf::Value* transform, bool srgb,
                 const std::string& what) {
    TextureRef r;
    if (tex < 0) return r;
    if (transform) texture_transform(*transform, &r, &texcoord, what + " KHR_texture_transform");
    if (texcoord != 0 && texcoord != 1)
      throw_input(file, "{}: texCoord {} not supported (0 or 1)", what, texcoord);
    r.texture = texture(tex, srgb, what);
    r.texcoord = texcoord;
    return r;
  }

  template <class Info>
  TextureRef ref(const Info& info, bool srgb, const std::string& what) {
    auto it = info.extensions.find("KHR_texture_transform");
    return ref(info.index, info.texCoord, it == info.extensions.end() ? nullptr : &it->second, srgb,
               what);
  }

  TextureRef ref(const tinygltf::Value& info, bool srgb, const std::string& what) {
    if (!info.IsObject()) return {};
    const auto& idx = info.Get("index");
    if (!idx.IsInt()) throw_input(file, "{}: texture index missing", what);
    const auto& tc = info.Get("texCoord");
    const auto& ext = info.Get("extensions");
    const bool has = ext.IsObject() && ext.Has("KHR_texture_transform");
    return ref(idx.GetNumberAsInt(), tc.IsInt() ? tc.GetNumberAsInt() : 0,
               has ? &ext.Get("KHR_texture_transform") : nullptr, srgb, what);
  }

  // KHR_texture_transform: u' = offset + R·(scale ⊙ uv), R = [cos sin; −sin cos] (TextureRef).
  void texture_transform(const tinygltf::Value& t, TextureRef* r, int* texcoord,
                         const std::string& what) {
    if (!t.IsObject()) throw_input(file, "{}: not an object", what);
    auto pair = [&](const char* key, glm::vec2 dflt) {
      if (!t.Has(key)) return dflt;
      const auto& v = t.Get(key);
      if (!v.IsArray() || v.ArrayLen() != 2 || !v.Get(0).IsNumber() || !v.Get(1).IsNumber())
        throw_input(file, "{}: {} needs 2 numbers", what, key);
      return glm::vec2(number(v.Get(0).GetNumberAsDouble(), what + " " + key),
                       number(v.Get(1).GetNumberAsDouble(), what + " " + key));
    };
    const glm::vec2 offset = pair("offset", {0, 0}), scale = pair("scale", {1, 1});
    const float rotation = ext_number(t, "rotation", 0.0f, what);
    if (t.Has("texCoord")) {
      if (!t.Get("texCoord").IsInt()) throw_input(file, "{}: texCoord is not an integer", what);
      *texcoord = t.Get("texCoord").GetNumberAsInt();
    }
    const double c = std::cos(double(rotation)), s = std::sin(double(rotation));
    r->row_u = glm::vec3(float(c * scale.x), float(s * scale.y), offset.x);
    r->row_v = glm::vec3(float(-s * scale.x), float(c * scale.y), offset.y);
  }

  float number(double v, const std::string& what) {
    if (!std::isfinite(v)) throw_input(file, "{}: not a finite number", what);
    return float(v);
  }

  float ext_number(const tinygltf::Value& ext, const char* key, float def,
                   const std::string& what) {
    if (!ext.IsObject() || !ext.Has(key)) return def;
    const auto& v = ext.Get(key);
    if (!v.IsNumber()) throw_input(file, "{}: {} is not a number", what, key);
    return number(v.GetNumberAsDouble(), what + " " + key);
  }

  Material material(const tinygltf::Material& g, int index) {
    const std::string what = fmt::format("material {}", index);
    Material m;
    m.name = g.name;
    const auto& pbr = g.pbrMetallicRoughness;
    if (pbr.baseColorFactor.size() != 4)
      throw_input(file, "{}: baseColorFactor needs 4 values", what);
    for (int c = 0; c < 4; ++c)
      m.base_color_factor[c] = number(pbr.baseColorFactor[size_t(c)], what + " baseColorFactor");
    m.base_color_texture = ref(pbr.baseColorTexture, true, what + " baseColorTexture");
    m.metallic_factor = number(pbr.metallicFactor, what + " metallicFactor");
    m.roughness_factor = number(pbr.roughnessFactor, what + " roughnessFactor");
    m.metallic_roughness_texture =
        ref(pbr.metallicRoughnessTexture, false, what + " metallicRoughnessTexture");
    m.normal_texture = ref(g.normalTexture, false, what + " normalTexture");
    m.normal_scale = number(g.normalTexture.scale, what + " normalTexture scale");
    if (g.emissiveFactor.size() != 3) throw_input(file, "{}: emissiveFactor needs 3 values", what);
    for (int c = 0; c < 3; ++c)
      m.emissive_factor[c] = number(g.emissiveFactor[size_t(c)], what + " emissiveFactor");
    m.emissive_texture = ref(g.emissiveTexture, true, what + " emissiveTexture");
    if (auto it = g.extensions.find("KHR_materials_emissive_strength"); it != g.extensions.end())
      m.emissive_strength = ext_number(it->second, "emissiveStrength", 1.0f, what);
    if (auto it = g.extensions.find("KHR_materials_specular"); it != g.extensions.end()) {
      const auto& e = it->second;
      m.specular_factor = ext_number(e, "specularFactor", 1.0f, what);
      m.specular_texture = ref(e.Get("specularTexture"), false, what + " specularTexture");
      const auto& scf = e.Get("specularColorFactor");
      if (scf.IsArray()) {
        if (scf.ArrayLen() != 3) throw_input(file, "{}: specularColorFactor needs 3 values", what);
        for (int c = 0; c < 3; ++c) {
          if (!scf.Get(c).IsNumber())
            throw_input(file, "{}: specularColorFactor is not numeric", what);
          m.specular_color_factor[c] =
              number(scf.Get(c).GetNumberAsDouble(), what + " specularColorFactor");
        }
      }
      m.specular_color_texture =
          ref(e.Get("specularColorTexture"), true, what + " specularColorTexture");
    }
    if (auto it = g.extensions.find("KHR_materials_ior"); it != g.extensions.end()) {
      m.ior = ext_number(it->second, "ior", 1.5f, what);
      if (m.ior != 0.0f && m.ior < 1.0f) throw_input(file, "{}: ior {} below 1", what, m.ior);
    }
    if (g.alphaMode == "OPAQUE" || g.alphaMode.empty())
      m.alpha_mode = AlphaMode::Opaque;
    else if (g.alphaMode == "MASK")
      m.alpha_mode = AlphaMode::Mask;
    else if (g.alphaMode == "BLEND")
      m.alpha_mode = AlphaMode::Blend;
    else
      throw_input(file, "{}: alphaMode '{}' invalid", what, g.alphaMode);
    m.alpha_cutoff = number(g.alphaCutoff, what + " alphaCutoff");
    m.double_sided = g.doubleSided;
    return m;
  }
};

}  // namespace

Texture decode_image(const std::vector<unsigned char>& bytes, const std::string& label,
                     const std::string& hint, const std::string& file, uint64_t max_texels) {
  OIIO::Filesystem::IOMemReader mem(bytes.data(), bytes.size());
  std::string ext = sniff_extension(bytes, hint);
  if (ext == "png") check_png(bytes, label, file);
  std::string name = "texture." + ext;
  oiio::check_exr_bytes(bytes.data(), bytes.size(), file, label + ": ");  // before OpenEXR
  auto in = OIIO::ImageInput::open(name, nullptr, &mem);
  if (!in) {
    std::string e = OIIO::geterror();
    throw_input(file, "{}: cannot decode ({} bytes): {}", label, bytes.size(),
                e.empty() ? "unknown format" : one_line(e));
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
    throw_input(file, "{}: empty image", label);
  if (uint64_t(spec.width) * uint64_t(spec.height) > max_texels)
    throw_input(file, "{}: {}x{} exceeds the limit of {} texels", label, spec.width, spec.height,
                max_texels);
  oiio::check_declared_size(*in, bytes.size(), file, label + ": ");
  std::vector<float> px = oiio::read_pixels(*in, file, label + ": ");
  if (in->has_error())
    throw_input(file, "{}: corrupt or truncated image: {}", label, one_line(in->geterror()));
  Texture t;
  t.width = spec.width;
  t.height = spec.height;
  int src = spec.nchannels;
  t.channels = src == 2 ? 4 : std::min(src, 4);
  size_t np = size_t(t.width) * size_t(t.height);
  t.data.resize(np * size_t(t.channels));
  for (size_t i = 0; i < np; ++i) {
    const float* s = &px[i * size_t(src)];
    float* d = &t.data[i * size_t(t.channels)];
    if (src == 2) {
      d[0] = d[1] = d[2] = s[0];
      d[3] = s[1];
    } else {
      for (int c = 0; c < t.channels; ++c) d[c] = s[c];
    }
  }
  for (float v : t.data)
    if (!std::isfinite(v)) throw_input(file, "{}: non-finite texel values", label);
  return t;
}

void load_materials(const LoadedModel& lm, Scene& scene, const std::string& file,
                    uint64_t max_texels) {
  Loader l{lm, scene, file, max_texels, {}, {}};
  for (size_t i = 0; i < lm.model.materials.size(); ++i)
    scene.materials.push_back(l.material(lm.model.materials[i], int(i)));
}

}  // namespace pano::gltf
