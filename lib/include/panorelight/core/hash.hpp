// panorelight — content hashes stamped into every output (DESIGN.md "Outputs are
// self-describing"). 64-bit FNV-1a, written as 16 lower-case hex digits. Not cryptographic:
// it identifies which inputs an artifact was made from, so mismatches can be refused.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>

namespace pano {

struct Hasher {
  uint64_t h = 0xcbf29ce484222325ull;
  void add(const void* data, size_t n);
  void add(std::string_view s) { add(s.data(), s.size()); }
  template <typename T>
  void add_pod(const T& v) {
    add(&v, sizeof(T));
  }
  std::string hex() const;
};

// Hash of a file's bytes (throws Error IO if unreadable).
std::string hash_file(const std::string& path);
std::string hash_bytes(std::string_view bytes);

}  // namespace pano
