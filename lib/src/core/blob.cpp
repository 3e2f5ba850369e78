// Named typed arrays in one file (blob.hpp): zstd frames of delta-coded, byte-shuffled arrays.
#include "panorelight/core/blob.hpp"

#include <tbb/parallel_for.h>
#include <zstd.h>

#include <bit>
#include <cmath>
#include <cstring>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"

namespace pano {

static_assert(std::endian::native == std::endian::little, "blob.hpp files are little-endian");

using json = nlohmann::ordered_json;

namespace {

constexpr int kLevel = 3;                               // zstd level: 0.3 s for the attic's 100 MB
constexpr uint64_t kMaxArrayBytes = uint64_t(1) << 32;  // refused above (a frame's claim)

size_t element_size(const std::string& type) {
  return type == "u8" ? 1 : (type == "u32" || type == "f32") ? 4 : 0;
}

// The transform before compression: u32 delta-coded, 4-byte types byte-shuffled (one pass,
// each element read once from `raw`).
std::string encode(const std::string& raw, const std::string& type) {
  const size_t es = element_size(type);
  if (es == 1) return raw;
  const size_t n = raw.size() / es;
  const bool delta = type == "u32";
  std::string out(raw.size(), '\0');
  uint32_t prev = 0;
  for (size_t i = 0; i < n; ++i) {
    uint32_t x;
    std::memcpy(&x, raw.data() + i * 4, 4);
    const uint32_t v = delta ? x - prev : x;
    prev = x;
    for (size_t b = 0; b < 4; ++b) out[b * n + i] = char(v >> (8 * b) & 0xFFu);
  }
  return out;
}

// The inverse of encode into `out` (count elements of `type`; one pass, each element written
// once).
void decode(const std::string& enc, const std::string& type, void* out) {
  if (enc.empty()) return;  // an empty array: `out` may be null
  const size_t es = element_size(type);
  if (es == 1) {
    std::memcpy(out, enc.data(), enc.size());
    return;
  }
  const size_t n = enc.size() / es;
  const bool delta = type == "u32";
  uint32_t prev = 0;
  for (size_t i = 0; i < n; ++i) {
    uint32_t v = 0;
    for (size_t b = 0; b < 4; ++b) v |= uint32_t(uint8_t(enc[b * n + i])) << (8 * b);
    if (delta) v = prev += v;
    std::memcpy(static_cast<char*>(out) + i * 4, &v, 4);
  }
}

}  // namespace

void BlobWriter::add_raw(const std::string& name, const char* type, size_t count, const void* p,
                         size_t bytes, int level) {
  pending_.push_back(
      {name, type, count, std::string(static_cast<const char*>(p), bytes), level ? level : kLevel});
}
void BlobWriter::add(const std::string& name, const std::vector<uint8_t>& a, int level) {
  add_raw(name, "u8", a.size(), a.data(), a.size(), level);
}
void BlobWriter::add(const std::string& name, const std::vector<uint32_t>& a) {
  add_raw(name, "u32", a.size(), a.data(), a.size() * 4);
}
void BlobWriter::add(const std::string& name, const std::vector<float>& a) {
  add_raw(name, "f32", a.size(), a.data(), a.size() * 4);
}

uint64_t BlobWriter::write(const std::string& path, const std::string& magic,
                           const json& meta) const {
  if (magic.size() != 8) throw std::invalid_argument("blob magic must be 8 bytes");
  // Every array compressed on its own (in parallel: the frames do not depend on the split).
  std::vector<std::string> frames(pending_.size());
  tbb::parallel_for(size_t(0), pending_.size(), [&](size_t i) {
    const std::string enc = encode(pending_[i].bytes, pending_[i].type);
    std::string& f = frames[i];
    f.resize(ZSTD_compressBound(enc.size()));
    ZSTD_CCtx* z = ZSTD_createCCtx();
    if (!z) throw_io(path, "zstd: out of memory");
    ZSTD_CCtx_setParameter(z, ZSTD_c_compressionLevel, pending_[i].level);
    ZSTD_CCtx_setParameter(z, ZSTD_c_checksumFlag, 1);  // a corrupt frame fails to decode
    const size_t n = ZSTD_compress2(z, f.data(), f.size(), enc.data(), enc.size());
    ZSTD_freeCCtx(z);
    if (ZSTD_isError(n)) throw_io(path, "zstd: {}", ZSTD_getErrorName(n));
    f.resize(n);
  });
  json arrays = json::array();
  std::string data;
  for (size_t i = 0; i < pending_.size(); ++i) {
    arrays.push_back({{"name", pending_[i].name},
                      {"type", pending_[i].type},
                      {"count", pending_[i].count},
                      {"offset", data.size()},
                      {"stored", frames[i].size()}});
    data += frames[i];
  }
  // `{}` from a caller is a null json: stored as the empty object its reader requires.
  if (!meta.is_null() && !meta.is_object()) throw std::invalid_argument("blob meta: an object");
  const json m = meta.is_null() ? json::object() : meta;
  const std::string header = json{{"meta", m}, {"codec", "zstd"}, {"arrays", arrays}}.dump();
  std::string out = magic;
  const uint64_t n = header.size();
  out.append(reinterpret_cast<const char*>(&n), 8);
  out += header;
  out += data;
  write_file_atomic(path, out);
  return out.size();
}

Blob Blob::read(const std::string& path, const std::string& magic) {
  Blob b;
  b.path_ = path;
  b.bytes_ = read_file(path);
  const std::string& s = b.bytes_;
  if (s.size() < 16 || s.compare(0, 8, magic) != 0)
    throw_input(path, "not a {} file (magic '{}' expected)", magic.substr(0, 6), magic);
  uint64_t n = 0;
  std::memcpy(&n, s.data() + 8, 8);
  if (n > s.size() - 16) throw_input(path, "truncated: header of {} bytes past the end", n);
  json h = json::parse(s.begin() + 16, s.begin() + 16 + std::ptrdiff_t(n), nullptr, false);
  if (h.is_discarded() || !h.is_object() || !h.contains("meta") || !h["meta"].is_object() ||
      !h.contains("arrays") || !h["arrays"].is_array())
    throw_input(path, "header is not JSON with 'meta' and 'arrays'");
  if (!h.contains("codec") || h["codec"] != "zstd")
    throw_input(path, "header names no codec 'zstd'");
  b.meta_ = h["meta"];
  b.arrays_ = h["arrays"];
  b.data_begin_ = 16 + size_t(n);
  const size_t data = s.size() - b.data_begin_;
  for (const json& a : b.arrays_) {
    if (!a.is_object() || !a.contains("name") || !a["name"].is_string() || !a.contains("type") ||
        !a["type"].is_string() || !a.contains("count") || !a["count"].is_number_unsigned() ||
        !a.contains("offset") || !a["offset"].is_number_unsigned() || !a.contains("stored") ||
        !a["stored"].is_number_unsigned())
      throw_input(path, "an array entry lacks name, type, count, offset or stored");
    const std::string name = a["name"].get<std::string>(), t = a["type"].get<std::string>();
    const size_t es = element_size(t);
    if (es == 0) throw_input(path, "array '{}': unknown type '{}'", name, t);
    const uint64_t count = a["count"].get<uint64_t>(), off = a["offset"].get<uint64_t>(),
                   stored = a["stored"].get<uint64_t>();
    if (off > data || stored > data - off)
      throw_input(path, "truncated: array '{}' ({} bytes stored) runs past the end", name, stored);
    if (count > kMaxArrayBytes / es)
      throw_input(path, "array '{}': {} elements of {} exceed 4 GiB", name, count, t);
    const unsigned long long content =
        ZSTD_getFrameContentSize(s.data() + b.data_begin_ + off, size_t(stored));
    if (content != count * es)
      throw_input(path, "array '{}': its zstd frame does not hold {} x {}", name, count, t);
  }
  return b;
}

uint64_t Blob::decoded_bytes() const {
  uint64_t n = 0;
  for (const json& a : arrays_)
    n += a["count"].get<uint64_t>() * element_size(a["type"].get<std::string>());
  return n;
}

bool Blob::has(const std::string& name) const {
  for (const json& a : arrays_)
    if (a["name"] == name) return true;
  return false;
}

const json& Blob::entry(const std::string& name, const char* type, size_t count) const {
  for (const json& a : arrays_) {
    if (a["name"] != name) continue;
    if (a["type"] != type)
      throw_input(path_, "array '{}' is {}, expected {}", name, a["type"].get<std::string>(), type);
    if (count != SIZE_MAX && a["count"].get<uint64_t>() != count)
      throw_input(path_, "array '{}' has {} elements, expected {}", name,
                  a["count"].get<uint64_t>(), count);
    return a;
  }
  throw_input(path_, "no array '{}'", name);
}

template <class T>
std::vector<T> Blob::decoded(const json& a) const {
  std::vector<T> v(a["count"].get<uint64_t>());
  std::string enc(v.size() * sizeof(T), '\0');
  const char* frame = bytes_.data() + data_begin_ + a["offset"].get<uint64_t>();
  const size_t got =
      ZSTD_decompress(enc.data(), enc.size(), frame, size_t(a["stored"].get<uint64_t>()));
  if (ZSTD_isError(got) || got != enc.size())
    throw_input(path_, "array '{}': corrupt zstd frame ({})", a["name"].get<std::string>(),
                ZSTD_isError(got) ? ZSTD_getErrorName(got) : "short");
  decode(enc, a["type"].get<std::string>(), v.data());
  return v;
}
std::vector<uint8_t> Blob::u8(const std::string& name, size_t count) const {
  return decoded<uint8_t>(entry(name, "u8", count));
}
std::vector<uint32_t> Blob::u32(const std::string& name, size_t count) const {
  return decoded<uint32_t>(entry(name, "u32", count));
}
std::vector<float> Blob::f32(const std::string& name, size_t count) const {
  return decoded<float>(entry(name, "f32", count));
}

std::vector<float> flatten(const std::vector<glm::vec3>& a) {
  std::vector<float> f(a.size() * 3);
  for (size_t i = 0; i < a.size(); ++i)
    f[i * 3] = a[i].x, f[i * 3 + 1] = a[i].y, f[i * 3 + 2] = a[i].z;
  return f;
}

std::vector<glm::vec3> read_vec3s(const Blob& b, const std::string& name, size_t count) {
  std::vector<float> f = b.f32(name, count == SIZE_MAX ? SIZE_MAX : count * 3);
  if (f.size() % 3) throw_input(b.path(), "array '{}' is not a list of 3-vectors", name);
  std::vector<glm::vec3> v(f.size() / 3);
  for (size_t i = 0; i < v.size(); ++i) v[i] = {f[i * 3], f[i * 3 + 1], f[i * 3 + 2]};
  for (const glm::vec3& x : v)
    if (!std::isfinite(x.x) || !std::isfinite(x.y) || !std::isfinite(x.z))
      throw_input(b.path(), "array '{}' has a non-finite value", name);
  return v;
}

}  // namespace pano
