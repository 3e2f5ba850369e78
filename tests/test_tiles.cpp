// Tile store (tiles.hpp): layout arithmetic, write/read round trip, mismatch detection.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "panorelight/core/error.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/math/lightgrid.hpp"
#include "panorelight/tiles/tiles.hpp"
#include "testutil.hpp"

using namespace pano;
namespace fs = std::filesystem;

namespace {

BakeManifest fake_bake(int w, int h, const std::string& grid, const std::string& tag) {
  BakeManifest m;
  m.scene_hash = "0123456789abcdef";
  m.pano.width = w;
  m.pano.height = h;
  m.grid = make_grid(grid);
  m.params = {{"tag", tag}};
  m.bake_hash = compute_bake_hash(m);
  return m;
}

// Multiples of 1/8 below 8: exact in half, so the round trip must be bit-exact.
float value(int x, int y, size_t j, int c) {
  return float((x * 13 + y * 5 + int(j) * 3 + c) % 64) / 8.0f;
}

void write_store(const std::string& dir, const BakeManifest& m, int tw, int th) {
  TileLayout L;
  L.width = m.pano.width;
  L.height = m.pano.height;
  L.tile_w = tw;
  L.tile_h = th;
  L.lights = m.grid.size();
  TileStoreWriter w(dir, L, m, "test");
  for (size_t t = 0; t < L.tile_count(); ++t) {
    int x0, y0, bw, bh;
    L.tile_rect(t, x0, y0, bw, bh);
    std::vector<float> rgb;
    for (int y = y0; y < y0 + bh; ++y)
      for (int x = x0; x < x0 + bw; ++x)
        for (size_t j = 0; j < L.lights; ++j)
          for (int c = 0; c < 3; ++c) rgb.push_back(value(x, y, j, c));
    w.write_tile(t, rgb.data());
  }
  w.set_bake_dir(dir + "/../bake");
  w.commit();
}

}  // namespace

TEST(Tiles, LayoutIsContiguous) {
  TileLayout L;
  L.width = 37;
  L.height = 19;
  L.tile_w = 16;
  L.tile_h = 8;
  L.lights = 5;
  EXPECT_EQ(L.tiles_x(), 3);
  EXPECT_EQ(L.tiles_y(), 3);
  uint64_t off = TileLayout::kHeaderBytes;
  size_t pixels = 0;
  for (size_t t = 0; t < L.tile_count(); ++t) {
    EXPECT_EQ(L.tile_offset(t), off) << "tile " << t;
    off += L.tile_bytes(t);
    pixels += L.tile_pixels(t);
  }
  EXPECT_EQ(off, L.total_bytes());
  EXPECT_EQ(pixels, size_t(37 * 19));
  int x0, y0, w, h;
  L.tile_rect(8, x0, y0, w, h);  // the corner tile is short both ways
  EXPECT_EQ(x0, 32);
  EXPECT_EQ(y0, 16);
  EXPECT_EQ(w, 5);
  EXPECT_EQ(h, 3);
}

TEST(Tiles, RoundTripExact) {
  std::string dir = test::temp_dir("tiles-rt");
  BakeManifest m = fake_bake(37, 19, "latlong:3x6", "a");
  write_store(dir + "/tiles", m, 16, 8);
  TileStoreReader r(dir + "/tiles");
  EXPECT_EQ(r.layout().width, 37);
  EXPECT_EQ(r.layout().lights, 18u);
  EXPECT_EQ(r.bake().bake_hash, m.bake_hash);
  EXPECT_EQ(r.bake().grid.spec(), "latlong:3x6");
  EXPECT_EQ(fs::weakly_canonical(r.bake_dir()), fs::weakly_canonical(dir + "/bake"));
  std::vector<float> rgb;
  for (size_t t = 0; t < r.layout().tile_count(); ++t) {
    r.read_tile(t, rgb);
    int x0, y0, bw, bh;
    r.layout().tile_rect(t, x0, y0, bw, bh);
    ASSERT_EQ(rgb.size(), size_t(bw * bh) * 18 * 3);
    size_t q = 0;
    for (int y = y0; y < y0 + bh; ++y)
      for (int x = x0; x < x0 + bw; ++x)
        for (size_t j = 0; j < 18; ++j)
          for (int c = 0; c < 3; ++c) ASSERT_EQ(rgb[q++], value(x, y, j, c));
  }
  json j = read_json_file(dir + "/tiles/tiles.json");
  EXPECT_EQ(j["bake_hash"], m.bake_hash);
  EXPECT_EQ(j["grid"]["weights"].size(), 18u);
  EXPECT_TRUE(j.contains("conventions"));
  EXPECT_TRUE(j.contains("provenance"));
}

TEST(Tiles, MismatchedBinRefused) {
  std::string dir = test::temp_dir("tiles-mm");
  write_store(dir + "/a", fake_bake(20, 10, "latlong:2x4", "a"), 8, 8);
  write_store(dir + "/b", fake_bake(20, 10, "latlong:2x4", "b"), 8, 8);
  fs::copy_file(dir + "/b/tiles.bin", dir + "/a/tiles.bin", fs::copy_options::overwrite_existing);
  try {
    TileStoreReader r(dir + "/a");
    ADD_FAILURE() << "tiles.bin of another bake accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
    EXPECT_NE(e.file().find("tiles.bin"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("bake"), std::string::npos) << e.what();
  }
  // Truncated tiles.bin.
  fs::resize_file(dir + "/b/tiles.bin", fs::file_size(dir + "/b/tiles.bin") - 6);
  try {
    TileStoreReader r(dir + "/b");
    ADD_FAILURE() << "truncated tiles.bin accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
  }
  // Missing tiles.json -> I/O error naming it.
  fs::remove(dir + "/b/tiles.json");
  try {
    TileStoreReader r(dir + "/b");
    ADD_FAILURE() << "missing tiles.json accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::IO);
  }
}

TEST(Tiles, UncommittedWriterLeavesNothing) {
  std::string dir = test::temp_dir("tiles-nc");
  {
    BakeManifest m = fake_bake(8, 8, "latlong:2x4", "a");
    TileLayout L;
    L.width = L.height = 8;
    L.lights = m.grid.size();
    TileStoreWriter w(dir, L, m, "test");
  }
  EXPECT_TRUE(fs::is_empty(dir));
}
