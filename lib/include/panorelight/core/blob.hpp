// panorelight — a file of named, typed arrays with a JSON header, for the binary artifacts that
// are not images (the point-light model, pointlight.hpp). Layout (all integers little-endian;
// the build refuses a big-endian target):
//   bytes 0..7    magic: 8 bytes naming the artifact (e.g. "PANOPL02")
//   bytes 8..15   n = header length (uint64)
//   n bytes       JSON: {"meta": {...}, "codec": "zstd", "arrays": [{"name", "type":
//                 "u8"|"u32"|"f32", "count", "offset", "stored"}, ...]}
//   data          the arrays, each one zstd frame (level 3 unless the writer asks for another,
//                 with its content checksum) of
//                 `stored` bytes at its offset (bytes from the start of the data) holding its
//                 count elements after a lossless transform: u32 arrays delta-coded (x_i − x_{i−1}
//                 mod 2^32, x_{−1} = 0: index lists and row starts become small numbers), then
//                 4-byte types byte-shuffled (every element's byte 0, then every byte 1, ...: a
//                 float's sign and exponent bytes repeat); u8 arrays as they are. The attic's
//                 point-light model: 99.9 MB raw, 25.3 MB stored; the values read back are the
//                 bytes written.
// The reader checks the magic, that every array's frame lies inside the file and holds exactly
// count elements (at most 4 GiB each), and the type and length the caller asks for; every
// failure is Error BadInput naming the file.
#pragma once
#include <nlohmann/json.hpp>

#include <glm/vec3.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace pano {

class BlobWriter {
 public:
  // `level`: the zstd level of this array's frame (0: the default, 3); the reader needs none.
  void add(const std::string& name, const std::vector<uint8_t>& a, int level = 0);
  void add(const std::string& name, const std::vector<uint32_t>& a);
  void add(const std::string& name, const std::vector<float>& a);
  // Writes magic + header + data atomically (AtomicFile). Returns the bytes written.
  uint64_t write(const std::string& path, const std::string& magic,
                 const nlohmann::ordered_json& meta) const;

 private:
  void add_raw(const std::string& name, const char* type, size_t count, const void* p, size_t bytes,
               int level = 0);
  struct Array {
    std::string name;
    const char* type;
    size_t count;
    std::string bytes;  // the raw little-endian elements
    int level;          // zstd level
  };
  std::vector<Array> pending_;
};

class Blob {
 public:
  // Throws Error IO (missing, unreadable) or BadInput (wrong magic, truncated, bad header).
  static Blob read(const std::string& path, const std::string& magic);
  const nlohmann::ordered_json& meta() const { return meta_; }
  bool has(const std::string& name) const;
  // The bytes every array takes decoded (count x element size, summed): what reading them all
  // allocates.
  uint64_t decoded_bytes() const;
  // The array `name` of `count` elements (any length when count is SIZE_MAX).
  std::vector<uint8_t> u8(const std::string& name, size_t count = SIZE_MAX) const;
  std::vector<uint32_t> u32(const std::string& name, size_t count = SIZE_MAX) const;
  std::vector<float> f32(const std::string& name, size_t count = SIZE_MAX) const;
  const std::string& path() const { return path_; }

 private:
  const nlohmann::ordered_json& entry(const std::string& name, const char* type,
                                      size_t count) const;
  // Decompresses and decodes array entry `a` (Error BadInput naming the file when corrupt).
  template <class T>
  std::vector<T> decoded(const nlohmann::ordered_json& a) const;
  std::string path_, bytes_;
  size_t data_begin_ = 0;
  nlohmann::ordered_json meta_, arrays_;
};

// 3-vectors as the flat float arrays a blob stores (x, y, z per element), and back: the array
// `name` of `count` vectors (any number when SIZE_MAX), every value finite (else Error BadInput
// naming the file).
std::vector<float> flatten(const std::vector<glm::vec3>& a);
std::vector<glm::vec3> read_vec3s(const Blob& b, const std::string& name, size_t count);

}  // namespace pano
