// Named typed arrays in one file (blob.hpp).
#include "panorelight/core/blob.hpp"

#include <bit>
#include <cstring>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"

namespace pano {

static_assert(std::endian::native == std::endian::little, "blob.hpp files are little-endian");

using json = nlohmann::ordered_json;

void BlobWriter::add_raw(const std::string& name, const char* type, size_t count, const void* p,
                         size_t bytes) {
  while (data_.size() % 8) data_.push_back('\0');
  arrays_.push_back({{"name", name}, {"type", type}, {"count", count}, {"offset", data_.size()}});
  data_.append(static_cast<const char*>(p), bytes);
}
void BlobWriter::add(const std::string& name, const std::vector<uint8_t>& a) {
  add_raw(name, "u8", a.size(), a.data(), a.size());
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
  const std::string header = json{{"meta", meta}, {"arrays", arrays_}}.dump();
  std::string out = magic;
  const uint64_t n = header.size();
  out.append(reinterpret_cast<const char*>(&n), 8);
  out += header;
  out += data_;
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
  b.meta_ = h["meta"];
  b.arrays_ = h["arrays"];
  b.data_begin_ = 16 + size_t(n);
  const size_t data = s.size() - b.data_begin_;
  for (const json& a : b.arrays_) {
    if (!a.is_object() || !a.contains("name") || !a["name"].is_string() || !a.contains("type") ||
        !a["type"].is_string() || !a.contains("count") || !a["count"].is_number_unsigned() ||
        !a.contains("offset") || !a["offset"].is_number_unsigned())
      throw_input(path, "an array entry lacks name, type, count or offset");
    const std::string t = a["type"].get<std::string>();
    const size_t es = t == "u8" ? 1 : (t == "u32" || t == "f32") ? 4 : 0;
    if (es == 0)
      throw_input(path, "array '{}': unknown type '{}'", a["name"].get<std::string>(), t);
    const uint64_t count = a["count"].get<uint64_t>(), off = a["offset"].get<uint64_t>();
    if (off > data || count > (data - off) / es)
      throw_input(path, "truncated: array '{}' ({} x {}) runs past the end",
                  a["name"].get<std::string>(), count, t);
  }
  return b;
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
static std::vector<T> copy_out(const std::string& bytes, size_t begin, const json& a) {
  std::vector<T> v(a["count"].get<uint64_t>());
  if (!v.empty())
    std::memcpy(v.data(), bytes.data() + begin + a["offset"].get<uint64_t>(), v.size() * sizeof(T));
  return v;
}
std::vector<uint8_t> Blob::u8(const std::string& name, size_t count) const {
  return copy_out<uint8_t>(bytes_, data_begin_, entry(name, "u8", count));
}
std::vector<uint32_t> Blob::u32(const std::string& name, size_t count) const {
  return copy_out<uint32_t>(bytes_, data_begin_, entry(name, "u32", count));
}
std::vector<float> Blob::f32(const std::string& name, size_t count) const {
  return copy_out<float>(bytes_, data_begin_, entry(name, "f32", count));
}

}  // namespace pano
