// The pixel-major tile store (tiles.hpp): tiles.bin (64-byte header + tile blocks of IEEE half
// RGB samples) and tiles.json. Samples are converted with F16C (round to nearest even), which
// x86-64-v3 guarantees.
#include "panorelight/tiles/tiles.hpp"

#include <fcntl.h>
#include <immintrin.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/metadata.hpp"

namespace fs = std::filesystem;

namespace pano {

// ---- layout -------------------------------------------------------------------------------

void TileLayout::tile_rect(size_t t, int& x0, int& y0, int& w, int& h) const {
  int tx = int(t % size_t(tiles_x())), ty = int(t / size_t(tiles_x()));
  x0 = tx * tile_w;
  y0 = ty * tile_h;
  w = std::min(tile_w, width - x0);
  h = std::min(tile_h, height - y0);
}

size_t TileLayout::tile_pixels(size_t t) const {
  int x0, y0, w, h;
  tile_rect(t, x0, y0, w, h);
  return size_t(w) * size_t(h);
}

uint64_t TileLayout::tile_offset(size_t t) const {
  // Only the last tile row and column can be short, so every tile row before ty is full
  // height and every tile before tx in its row is full width.
  int x0, y0, w, h;
  tile_rect(t, x0, y0, w, h);
  uint64_t pixels_before = uint64_t(y0) * uint64_t(width) + uint64_t(x0) * uint64_t(h);
  return kHeaderBytes + pixels_before * lights * 3 * kSampleBytes;
}

uint64_t TileLayout::tile_bytes(size_t t) const {
  return uint64_t(tile_pixels(t)) * lights * 3 * kSampleBytes;
}

uint64_t TileLayout::total_bytes() const {
  return kHeaderBytes + uint64_t(width) * uint64_t(height) * lights * 3 * kSampleBytes;
}

namespace {

struct Header {
  char magic[8];
  uint32_t version;
  uint32_t header_bytes;
  int32_t width, height, tile_w, tile_h;
  uint64_t lights;
  char bake_hash[16];
  char pad[8];
};
static_assert(sizeof(Header) == TileLayout::kHeaderBytes);

std::string errno_text() {
  return std::strerror(errno);
}

void validate_layout(const TileLayout& l, const std::string& file) {
  if (l.width <= 0 || l.height <= 0 || l.width > 16384 || l.height > 16384)
    throw_input(file, "tile store: bad panorama size {}x{}", l.width, l.height);
  if (l.tile_w <= 0 || l.tile_h <= 0 || l.tile_w > 4096 || l.tile_h > 4096)
    throw_input(file, "tile store: bad tile size {}x{}", l.tile_w, l.tile_h);
  if (l.lights == 0 || l.lights > (1u << 24))
    throw_input(file, "tile store: bad light count {}", l.lights);
}

void pwrite_all(int fd, const void* data, size_t n, uint64_t off, const std::string& file) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    ssize_t w = ::pwrite(fd, p, n, off_t(off));
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw_io(file, "write failed: {}", errno_text());
    p += w;
    n -= size_t(w);
    off += uint64_t(w);
  }
}

void pread_all(int fd, void* data, size_t n, uint64_t off, const std::string& file) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    ssize_t r = ::pread(fd, p, n, off_t(off));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw_io(file, "read failed: {}", errno_text());
    if (r == 0) throw_input(file, "truncated tile store");
    p += r;
    n -= size_t(r);
    off += uint64_t(r);
  }
}

}  // namespace

void floats_to_half(const float* in, uint16_t* out, size_t n) {
  size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    __m128i h = _mm256_cvtps_ph(_mm256_loadu_ps(in + i), _MM_FROUND_TO_NEAREST_INT);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i), h);
  }
  for (; i < n; ++i) out[i] = _cvtss_sh(in[i], _MM_FROUND_TO_NEAREST_INT);
}

void half_to_floats(const uint16_t* in, float* out, size_t n) {
  size_t i = 0;
  for (; i + 8 <= n; i += 8)
    _mm256_storeu_ps(out + i,
                     _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i))));
  for (; i < n; ++i) out[i] = _cvtsh_ss(in[i]);
}

// ---- writer -------------------------------------------------------------------------------

struct TileStoreWriter::Impl {
  std::string dir, tool;
  TileLayout layout;
  BakeManifest bake;
  std::string bake_dir;
  json params = json::object();
  std::unique_ptr<AtomicFile> bin;
  int fd = -1;
  bool committed = false;
};

TileStoreWriter::TileStoreWriter(const std::string& dir, const TileLayout& layout,
                                 const BakeManifest& bake, const std::string& tool)
    : impl_(new Impl) {
  std::unique_ptr<Impl> guard(impl_);
  impl_->dir = dir;
  impl_->tool = tool;
  impl_->layout = layout;
  impl_->bake = bake;
  validate_layout(layout, dir);
  if (bake.grid.size() != layout.lights)
    throw_input(dir, "tile store: {} lights in the layout, {} in the grid", layout.lights,
                bake.grid.size());
  if (bake.bake_hash.size() != 16)
    throw_input(dir, "tile store: bake_hash '{}' is not 16 hex digits", bake.bake_hash);
  make_dirs(dir);
  remove_stale_temporaries(dir);  // left by a killed (kill -9) earlier run
  std::string bin_path = path_join(dir, "tiles.bin");
  impl_->bin = std::make_unique<AtomicFile>(bin_path);
  impl_->fd = ::open(impl_->bin->tmp_path().c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (impl_->fd < 0) throw_io(bin_path, "cannot open for writing: {}", errno_text());
  if (::ftruncate(impl_->fd, off_t(layout.total_bytes())) != 0)
    throw_io(bin_path, "cannot size the tile store ({} bytes): {}", layout.total_bytes(),
             errno_text());
  Header h{};
  std::memcpy(h.magic, "PANOTILE", 8);
  h.version = 1;
  h.header_bytes = uint32_t(TileLayout::kHeaderBytes);
  h.width = layout.width;
  h.height = layout.height;
  h.tile_w = layout.tile_w;
  h.tile_h = layout.tile_h;
  h.lights = layout.lights;
  std::memcpy(h.bake_hash, bake.bake_hash.data(), 16);
  pwrite_all(impl_->fd, &h, sizeof h, 0, bin_path);
  guard.release();
}

TileStoreWriter::~TileStoreWriter() {
  if (impl_->fd >= 0) ::close(impl_->fd);
  delete impl_;  // the AtomicFile removes the temporary unless committed
}

void TileStoreWriter::write_tile_raw(size_t t, const uint16_t* half) {
  const TileLayout& l = impl_->layout;
  if (t >= l.tile_count()) throw_io(impl_->dir, "internal: tile {} out of range", t);
  pwrite_all(impl_->fd, half, size_t(l.tile_bytes(t)), l.tile_offset(t), impl_->bin->final_path());
}

void TileStoreWriter::write_tile(size_t t, const float* rgb) {
  const TileLayout& l = impl_->layout;
  if (t >= l.tile_count()) throw_io(impl_->dir, "internal: tile {} out of range", t);
  size_t n = size_t(l.tile_bytes(t) / TileLayout::kSampleBytes);
  std::vector<uint16_t> half(n);
  floats_to_half(rgb, half.data(), n);
  write_tile_raw(t, half.data());
}

void TileStoreWriter::set_bake_dir(const std::string& bake_dir) {
  std::error_code ec;
  fs::path rel = fs::relative(fs::absolute(bake_dir, ec), fs::absolute(impl_->dir, ec), ec);
  impl_->bake_dir = (ec || rel.empty()) ? fs::absolute(bake_dir).string() : rel.string();
}

void TileStoreWriter::set_params(const nlohmann::ordered_json& params) {
  impl_->params = params;
}

void TileStoreWriter::commit() {
  Impl& m = *impl_;
  if (m.committed) return;
  std::string bin_path = m.bin->final_path();
  if (::fsync(m.fd) != 0 || ::close(m.fd) != 0) {
    m.fd = -1;
    throw_io(bin_path, "write failed (disk full?): {}", errno_text());
  }
  m.fd = -1;
  const TileLayout& l = m.layout;
  json j;
  j["format"] = "panorelight-tiles";
  j["version"] = 1;
  j["provenance"] = provenance_json(m.tool);
  j["layout"] = {{"width", l.width},
                 {"height", l.height},
                 {"tile_w", l.tile_w},
                 {"tile_h", l.tile_h},
                 {"lights", l.lights},
                 {"tiles_x", l.tiles_x()},
                 {"tiles_y", l.tiles_y()},
                 {"header_bytes", TileLayout::kHeaderBytes},
                 {"sample", "half"},
                 {"order",
                  "tiles row-major; per tile: pixels row-major, lights in grid order, "
                  "R G B"},
                 {"bytes", l.total_bytes()}};
  j["bake_hash"] = m.bake.bake_hash;
  j["scene_hash"] = m.bake.scene_hash;
  j["scene_file"] = m.bake.scene_file;
  j["bake_dir"] = m.bake_dir;
  j["mapping"] = mapping_name(m.bake.pano.mapping);
  j["size"] = {m.bake.pano.width, m.bake.pano.height};
  j["eye"] = {m.bake.eye.x, m.bake.eye.y, m.bake.eye.z};
  j["camera"] = m.bake.camera;
  j["heldout_count"] = m.bake.heldout_count;
  j["bake_params"] = m.bake.params;
  j["grid"] = grid_to_json(m.bake.grid);
  j["params"] = m.params;
  j["conventions"] = conventions_json();
  m.bin->commit();
  write_json_file(path_join(m.dir, "tiles.json"), j);
  m.committed = true;
}

// ---- reader -------------------------------------------------------------------------------

struct TileStoreReader::Impl {
  std::string dir, bin_path, json_path, bake_dir;
  TileLayout layout;
  BakeManifest bake;
  int fd = -1;
};

TileStoreReader::TileStoreReader(const std::string& dir) : impl_(new Impl) {
  std::unique_ptr<Impl> guard(impl_);
  Impl& m = *impl_;
  m.dir = dir;
  m.json_path = path_join(dir, "tiles.json");
  m.bin_path = path_join(dir, "tiles.bin");
  const std::string& f = m.json_path;
  json j = read_json_file(f);
  if (!j.is_object() || j.value("format", "") != "panorelight-tiles")
    throw_input(f, "not a panorelight tile store (format != panorelight-tiles)");
  if (require_int(j, "version", f) != 1) throw_input(f, "unsupported tile store version");
  const json& lj = require(j, "layout", f);
  m.layout.width = require_int(lj, "width", f);
  m.layout.height = require_int(lj, "height", f);
  m.layout.tile_w = require_int(lj, "tile_w", f);
  m.layout.tile_h = require_int(lj, "tile_h", f);
  int lights = require_int(lj, "lights", f);
  if (lights <= 0) throw_input(f, "layout: bad light count {}", lights);
  m.layout.lights = size_t(lights);
  validate_layout(m.layout, f);
  if (require_string(lj, "sample", f) != "half") throw_input(f, "layout: sample is not half");

  BakeManifest& b = m.bake;
  b.bake_hash = require_string(j, "bake_hash", f);
  b.scene_hash = require_string(j, "scene_hash", f);
  b.scene_file = j.value("scene_file", "");
  b.camera = j.value("camera", "");
  b.heldout_count = j.value("heldout_count", 0);
  b.has_ref = true;
  if (j.contains("bake_params")) b.params = j["bake_params"];
  try {
    b.pano.mapping = parse_mapping(require_string(j, "mapping", f));
  } catch (const Error& e) {
    throw_input(f, "{}", e.what());
  }
  const json& sz = require(j, "size", f);
  if (!sz.is_array() || sz.size() != 2 || !sz[0].is_number_integer() || !sz[1].is_number_integer())
    throw_input(f, "'size' is not [W, H]");
  b.pano.width = sz[0].get<int>();
  b.pano.height = sz[1].get<int>();
  if (b.pano.width != m.layout.width || b.pano.height != m.layout.height)
    throw_input(f, "size {}x{} disagrees with the layout {}x{}", b.pano.width, b.pano.height,
                m.layout.width, m.layout.height);
  const json& eye = require(j, "eye", f);
  if (!eye.is_array() || eye.size() != 3 || !eye[0].is_number() || !eye[1].is_number() ||
      !eye[2].is_number())
    throw_input(f, "'eye' is not [x, y, z]");
  b.eye = glm::dvec3(eye[0].get<double>(), eye[1].get<double>(), eye[2].get<double>());
  b.grid = grid_from_json(require(j, "grid", f), f);
  if (b.grid.size() != m.layout.lights)
    throw_input(f, "grid has {} lights, layout {}", b.grid.size(), m.layout.lights);
  std::string bd = j.value("bake_dir", "");
  if (!bd.empty()) m.bake_dir = fs::path(bd).is_absolute() ? bd : path_join(dir, bd);

  // tiles.bin: size and header must match tiles.json.
  m.fd = ::open(m.bin_path.c_str(), O_RDONLY);
  if (m.fd < 0) throw_io(m.bin_path, "cannot open: {}", errno_text());
  struct stat st {};
  if (::fstat(m.fd, &st) != 0) throw_io(m.bin_path, "cannot stat: {}", errno_text());
  if (uint64_t(st.st_size) != m.layout.total_bytes())
    throw_input(m.bin_path, "size {} bytes, tiles.json's layout needs {}", uint64_t(st.st_size),
                m.layout.total_bytes());
  Header h{};
  pread_all(m.fd, &h, sizeof h, 0, m.bin_path);
  if (std::memcmp(h.magic, "PANOTILE", 8) != 0 || h.version != 1 ||
      h.header_bytes != TileLayout::kHeaderBytes)
    throw_input(m.bin_path, "not a panorelight tile store (bad header)");
  std::string bin_hash(h.bake_hash, 16);
  if (bin_hash != b.bake_hash)
    throw_input(m.bin_path, "written for bake {}, but tiles.json is for bake {}", bin_hash,
                b.bake_hash);
  if (h.width != m.layout.width || h.height != m.layout.height || h.tile_w != m.layout.tile_w ||
      h.tile_h != m.layout.tile_h || h.lights != m.layout.lights)
    throw_input(m.bin_path, "header layout {}x{} tiles {}x{} x {} lights disagrees with tiles.json",
                h.width, h.height, h.tile_w, h.tile_h, h.lights);
  guard.release();
}

TileStoreReader::~TileStoreReader() {
  if (impl_->fd >= 0) ::close(impl_->fd);
  delete impl_;
}

const TileLayout& TileStoreReader::layout() const {
  return impl_->layout;
}
const BakeManifest& TileStoreReader::bake() const {
  return impl_->bake;
}
std::string TileStoreReader::bake_dir() const {
  return impl_->bake_dir;
}
const std::string& TileStoreReader::dir() const {
  return impl_->dir;
}

void TileStoreReader::read_tile_raw(size_t t, std::vector<uint16_t>& half) const {
  const TileLayout& l = impl_->layout;
  if (t >= l.tile_count()) throw_input(impl_->bin_path, "tile {} out of range", t);
  half.resize(size_t(l.tile_bytes(t) / TileLayout::kSampleBytes));
  pread_all(impl_->fd, half.data(), size_t(l.tile_bytes(t)), l.tile_offset(t), impl_->bin_path);
}

void TileStoreReader::read_tile(size_t t, std::vector<float>& rgb) const {
  thread_local std::vector<uint16_t> half;
  read_tile_raw(t, half);
  rgb.resize(half.size());
  half_to_floats(half.data(), rgb.data(), half.size());
}

}  // namespace pano
