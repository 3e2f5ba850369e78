// Image I/O: round trip with metadata; every storage OIIO reads (half, float, per-channel
// types, tiles, data-window offsets, strips, 8/16-bit PNG) read as OIIO's own float read does;
// corrupt EXR headers and declared sizes the file cannot hold refused before allocation.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "panorelight/core/error.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/cubemap.hpp"
#include "testutil.hpp"

using namespace pano;

namespace {

std::string file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f << bytes;
}

}  // namespace

TEST(Image, RoundTripWithMetadata) {
  std::string dir = test::temp_dir("image-rt");
  Image img(4, 2, {"R", "G", "B"});
  for (size_t i = 0; i < img.data.size(); ++i) img.data[i] = float(i) * 0.25f;
  img.meta["k"] = 16;
  write_image(dir + "/a.exr", img, {PixelType::Float});
  Image back = read_image(dir + "/a.exr");
  ASSERT_EQ(back.width, 4);
  ASSERT_EQ(back.height, 2);
  EXPECT_EQ(back.data, img.data);  // float32 EXR: exact
  EXPECT_EQ(back.meta["k"], 16);
}

// Found by fuzz_artifacts: an attribute declaring ~2 GB made OpenEXR allocate it. The reader
// must refuse it (exit 2) without reading further.
TEST(Image, HugeAttributeSizeRefused) {
  std::string dir = test::temp_dir("image-bad");
  Image img(4, 2, {"R", "G", "B"});
  write_image(dir + "/a.exr", img, {PixelType::Half});
  std::string bytes = file_bytes(dir + "/a.exr");
  // First attribute: name\0 type\0 size(int32 LE) after the 8-byte magic+version.
  size_t p = 8;
  p = bytes.find('\0', p) + 1;
  p = bytes.find('\0', p) + 1;
  ASSERT_LT(p + 4, bytes.size());
  bytes[p] = char(0xf0);
  bytes[p + 1] = char(0xff);
  bytes[p + 2] = char(0xff);
  bytes[p + 3] = char(0x7f);
  write_bytes(dir + "/bad.exr", bytes);
  try {
    read_image(dir + "/bad.exr");
    ADD_FAILURE() << "accepted a corrupt EXR";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
    EXPECT_NE(std::string(e.what()).find("corrupt EXR header"), std::string::npos) << e.what();
  }
}

namespace {

// Writes `spec` with deterministic pixel values (every channel, in its own type) via OIIO.
void write_pattern(const std::string& path, OIIO::ImageSpec spec) {
  const size_t n = size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels);
  std::vector<float> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = float((i * 2654435761u) % 1000u) / 999.0f;
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out && out->open(path, spec)) << OIIO::geterror();
  ASSERT_TRUE(out->write_image(OIIO::TypeFloat, v.data())) << out->geterror();
  ASSERT_TRUE(out->close());
}

// The reference: OIIO's own whole-image float read.
std::vector<float> oiio_read(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  EXPECT_TRUE(in) << OIIO::geterror();
  if (!in) return {};
  const OIIO::ImageSpec& s = in->spec();
  std::vector<float> v(size_t(s.width) * size_t(s.height) * size_t(s.nchannels));
  EXPECT_TRUE(in->read_image(0, 0, 0, s.nchannels, OIIO::TypeFloat, v.data()));
  return v;
}

void expect_same_as_oiio(const std::string& path, int w, int h, int nch) {
  SCOPED_TRACE(path);
  Image img = read_image(path);
  ASSERT_EQ(img.width, w);
  ASSERT_EQ(img.height, h);
  ASSERT_EQ(img.nch(), nch);
  std::vector<float> ref = oiio_read(path);
  ASSERT_EQ(img.data.size(), ref.size());
  EXPECT_TRUE(img.data == ref);  // bit-identical: the same conversion functions
  size_t distinct = 0;           // and not trivially so
  for (size_t i = 1; i < ref.size(); ++i) distinct += ref[i] != ref[i - 1];
  EXPECT_GT(distinct, ref.size() / 2);
}

}  // namespace

TEST(Image, ReadsEveryStorageAsOiioDoes) {
  std::string dir = test::temp_dir("image-storage");
  {  // half, zip, several 16 MiB strips (1024 x 300 x 40 halves = 80 KiB a row)
    OIIO::ImageSpec s(1024, 300, 40, OIIO::TypeHalf);
    s.attribute("compression", "zip");
    ASSERT_NO_FATAL_FAILURE(write_pattern(dir + "/strips.exr", s));
    expect_same_as_oiio(dir + "/strips.exr", 1024, 300, 40);
  }
  {  // per-channel types: half, float, uint32
    OIIO::ImageSpec s(37, 23, 3, OIIO::TypeHalf);
    s.channelformats.assign(3, OIIO::TypeDesc(OIIO::TypeDesc::HALF));
    s.channelformats[1] = OIIO::TypeDesc(OIIO::TypeDesc::FLOAT);
    s.channelformats[2] = OIIO::TypeDesc(OIIO::TypeDesc::UINT32);
    s.channelnames = {"R", "Z", "id"};
    ASSERT_NO_FATAL_FAILURE(write_pattern(dir + "/mixed.exr", s));
    expect_same_as_oiio(dir + "/mixed.exr", 37, 23, 3);
  }
  {  // tiled, edge tiles partial, data window offset
    OIIO::ImageSpec s(100, 70, 4, OIIO::TypeHalf);
    s.tile_width = 32;
    s.tile_height = 16;
    s.x = 5;
    s.y = -3;
    s.full_width = 100;
    s.full_height = 70;
    ASSERT_NO_FATAL_FAILURE(write_pattern(dir + "/tiled.exr", s));
    expect_same_as_oiio(dir + "/tiled.exr", 100, 70, 4);
  }
  {  // scanline float with a data window offset: read in place
    OIIO::ImageSpec s(19, 11, 2, OIIO::TypeFloat);
    s.x = -4;
    s.y = 7;
    ASSERT_NO_FATAL_FAILURE(write_pattern(dir + "/offset.exr", s));
    expect_same_as_oiio(dir + "/offset.exr", 19, 11, 2);
  }
  {  // multi-part: the first part is read (and size-checked from the first header)
    OIIO::ImageSpec a(21, 13, 3, OIIO::TypeHalf), b(9, 5, 1, OIIO::TypeFloat);
    a.attribute("compression", "piz");
    b.full_width = a.full_width;  // parts share a display window
    b.full_height = a.full_height;
    std::vector<float> va(21 * 13 * 3), vb(9 * 5);
    for (size_t i = 0; i < va.size(); ++i) va[i] = float(i % 97) / 8.0f;
    const std::string p = dir + "/parts.exr";
    auto out = OIIO::ImageOutput::create(p);
    ASSERT_TRUE(out && out->supports("multiimage"));
    OIIO::ImageSpec specs[2] = {a, b};
    ASSERT_TRUE(out->open(p, 2, specs)) << out->geterror();
    ASSERT_TRUE(out->write_image(OIIO::TypeFloat, va.data()));
    ASSERT_TRUE(out->open(p, b, OIIO::ImageOutput::AppendSubimage));
    ASSERT_TRUE(out->write_image(OIIO::TypeFloat, vb.data()));
    ASSERT_TRUE(out->close());
    expect_same_as_oiio(p, 21, 13, 3);
  }
  for (auto t : {OIIO::TypeUInt8, OIIO::TypeUInt16}) {
    OIIO::ImageSpec s(33, 17, 3, t);
    std::string p = dir + "/rgb" + std::to_string(t.size() * 8) + ".png";
    ASSERT_NO_FATAL_FAILURE(write_pattern(p, s));
    expect_same_as_oiio(p, 33, 17, 3);
  }
}

// Found by fuzz_artifacts: a 1,999-byte zip EXR declaring 3801104x8 pixels made OIIO allocate
// 3.9 GB for its conversion buffer. Refused from the header, before any pixel is allocated.
TEST(Image, DeclaredSizeTheFileCannotHoldRefused) {
  std::string path = test::data_path("bad/exr_declared_size_beyond_file.exr");
  try {
    read_image(path);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find("declares 3801104x8 pixels x 1 channels"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("(openexr, zip) holds at most"), std::string::npos)
        << e.what();
  }
  // The same header over enough bytes is not refused by the size rule: only by the data.
  std::string dir = test::temp_dir("image-declared");
  OIIO::ImageSpec s(300, 8, 1, OIIO::TypeFloat);
  s.attribute("compression", "none");
  ASSERT_NO_FATAL_FAILURE(write_pattern(dir + "/ok.exr", s));
  EXPECT_EQ(read_image(dir + "/ok.exr").data.size(), 2400u);
}

// Above 256 MiB of floats the reader decodes the last strip before allocating the image: a
// file cut short fails there (exit 2), a whole one reads as usual.
TEST(Image, LargeImageReadsAndItsTruncatedCopyIsRefused) {
  std::string dir = test::temp_dir("image-large");
  const int W = 8192, H = 2080, C = 4;  // 260 MiB as float
  {
    OIIO::ImageSpec s(W, H, C, OIIO::TypeHalf);
    s.attribute("compression", "zip");
    std::vector<float> row(size_t(W) * H * C, 0.5f);
    for (int c = 0; c < C; ++c) row[(size_t(H - 1) * W + (W - 1)) * C + c] = float(c);
    auto out = OIIO::ImageOutput::create(dir + "/big.exr");
    ASSERT_TRUE(out && out->open(dir + "/big.exr", s));
    ASSERT_TRUE(out->write_image(OIIO::TypeFloat, row.data()));
    ASSERT_TRUE(out->close());
  }
  {
    Image img = read_image(dir + "/big.exr");
    ASSERT_EQ(img.data.size(), size_t(W) * H * C);
    EXPECT_EQ(img.px(0, 0)[0], 0.5f);
    EXPECT_EQ(img.px(W - 1, H - 1)[3], 3.0f);
  }
  std::error_code ec;
  const auto size = std::filesystem::file_size(dir + "/big.exr", ec);
  ASSERT_FALSE(ec);
  std::filesystem::copy_file(dir + "/big.exr", dir + "/cut.exr");
  std::filesystem::resize_file(dir + "/cut.exr", size - 1000);  // the last chunks
  try {
    read_image(dir + "/cut.exr");
    ADD_FAILURE() << "read a truncated file";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
    EXPECT_NE(std::string(e.what()).find("corrupt image"), std::string::npos) << e.what();
  }
}

// The header walk (exr_header.hpp) reads the envmap attribute as OpenEXR writes it, and
// refuses a value OpenEXR does not define.
TEST(Image, ExrEnvmapAttributeWalkedAndCheckedWithoutOpenExr) {
  std::string dir = test::temp_dir("image-envmap");
  Image img(6, 36, {"R", "G", "B"});
  WriteOptions o;
  o.attributes = {{"textureformat", "CubeFace Environment"}};  // OIIO writes envmap = cube
  write_image(dir + "/cube.exr", img, o);
  EXPECT_EQ(read_exr_envmap(dir + "/cube.exr"), "cube");
  std::string bytes = file_bytes(dir + "/cube.exr");
  const std::string key("envmap\0envmap\0", 14);
  size_t p = bytes.find(key);
  ASSERT_NE(p, std::string::npos);
  p += key.size() + 4;  // the int32 size, then the one-byte value
  ASSERT_EQ(bytes[p], 1);
  bytes[p] = 7;
  write_bytes(dir + "/bad.exr", bytes);
  try {
    read_exr_envmap(dir + "/bad.exr");
    ADD_FAILURE() << "accepted envmap value 7";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
    EXPECT_NE(std::string(e.what()).find("envmap value 7"), std::string::npos) << e.what();
  }
}

// The size rule must not refuse valid files: a 2 KB 1-bit palette PNG legitimately expands to
// 48 MiB of RGB8 (24 per bit-packed byte on top of deflate's 1032).
TEST(Image, HighlyCompressedValidPngIsRead) {
  Image img = read_image(test::data_path("good/palette_1bit_4096.png"));
  ASSERT_EQ(img.width, 4096);
  ASSERT_EQ(img.height, 4096);
  ASSERT_EQ(img.nch(), 3);
  EXPECT_FLOAT_EQ(img.px(0, 0)[0], 10.0f / 255.0f);
  EXPECT_FLOAT_EQ(img.px(4095, 4095)[1], 200.0f / 255.0f);
  EXPECT_FLOAT_EQ(img.px(0, 4095)[2], 1.0f);  // palette index 1
}
