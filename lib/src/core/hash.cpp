// FNV-1a 64 content hashes (hash.hpp).
#include "panorelight/core/hash.hpp"

#include <fmt/format.h>

#include <fstream>
#include <vector>

#include "panorelight/core/error.hpp"

namespace pano {

void Hasher::add(const void* data, size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  uint64_t x = h;
  for (size_t i = 0; i < n; ++i) {
    x ^= p[i];
    x *= 0x100000001b3ull;
  }
  h = x;
}

std::string Hasher::hex() const {
  return fmt::format("{:016x}", h);
}

std::string hash_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw_io(path, "cannot open for reading");
  Hasher hs;
  std::vector<char> buf(1 << 20);
  while (f) {
    f.read(buf.data(), std::streamsize(buf.size()));
    hs.add(buf.data(), size_t(f.gcount()));
  }
  return hs.hex();
}

std::string hash_bytes(std::string_view bytes) {
  Hasher hs;
  hs.add(bytes);
  return hs.hex();
}

}  // namespace pano
