// Image I/O: round trip with metadata, and corrupt EXR headers refused before allocation.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "panorelight/error.hpp"
#include "panorelight/image.hpp"
#include "testutil.hpp"

using namespace pano;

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
  std::string bytes;
  {
    std::ifstream f(dir + "/a.exr", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  // First attribute: name\0 type\0 size(int32 LE) after the 8-byte magic+version.
  size_t p = 8;
  p = bytes.find('\0', p) + 1;
  p = bytes.find('\0', p) + 1;
  ASSERT_LT(p + 4, bytes.size());
  bytes[p] = char(0xf0);
  bytes[p + 1] = char(0xff);
  bytes[p + 2] = char(0xff);
  bytes[p + 3] = char(0x7f);
  {
    std::ofstream f(dir + "/bad.exr", std::ios::binary);
    f << bytes;
  }
  try {
    read_image(dir + "/bad.exr");
    ADD_FAILURE() << "accepted a corrupt EXR";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
    EXPECT_NE(std::string(e.what()).find("corrupt EXR header"), std::string::npos) << e.what();
  }
}
