// panorelight — a file of named, typed arrays with a JSON header, for the binary artifacts that
// are not images (the point-light model, pointlight.hpp). Layout (all integers little-endian;
// the build refuses a big-endian target):
//   bytes 0..7    magic: 8 bytes naming the artifact (e.g. "PANOPL01")
//   bytes 8..15   n = header length (uint64)
//   n bytes       JSON: {"meta": {...}, "arrays": [{"name", "type": "u8"|"u32"|"f32", "count",
//                 "offset"}, ...]}
//   data          the arrays, each at its offset (bytes from the start of the data, 8-aligned)
// The reader checks the magic, that every array lies inside the file, and the type and length
// the caller asks for; every failure is Error BadInput naming the file.
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace pano {

class BlobWriter {
 public:
  void add(const std::string& name, const std::vector<uint8_t>& a);
  void add(const std::string& name, const std::vector<uint32_t>& a);
  void add(const std::string& name, const std::vector<float>& a);
  // Writes magic + header + data atomically (AtomicFile). Returns the bytes written.
  uint64_t write(const std::string& path, const std::string& magic,
                 const nlohmann::ordered_json& meta) const;

 private:
  void add_raw(const std::string& name, const char* type, size_t count, const void* p,
               size_t bytes);
  nlohmann::ordered_json arrays_ = nlohmann::ordered_json::array();
  std::string data_;
};

class Blob {
 public:
  // Throws Error IO (missing, unreadable) or BadInput (wrong magic, truncated, bad header).
  static Blob read(const std::string& path, const std::string& magic);
  const nlohmann::ordered_json& meta() const { return meta_; }
  bool has(const std::string& name) const;
  // The array `name` of `count` elements (any length when count is SIZE_MAX).
  std::vector<uint8_t> u8(const std::string& name, size_t count = SIZE_MAX) const;
  std::vector<uint32_t> u32(const std::string& name, size_t count = SIZE_MAX) const;
  std::vector<float> f32(const std::string& name, size_t count = SIZE_MAX) const;
  const std::string& path() const { return path_; }

 private:
  const nlohmann::ordered_json& entry(const std::string& name, const char* type,
                                      size_t count) const;
  std::string path_, bytes_;
  size_t data_begin_ = 0;
  nlohmann::ordered_json meta_, arrays_;
};

}  // namespace pano
