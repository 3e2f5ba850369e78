// Tests of blob.hpp, the container of pointlight.bin: zstd frames of delta-coded, byte-shuffled
// arrays.
//   - every element type round-trips bit for bit: empty arrays, u32 sequences whose deltas wrap
//     (decreasing, 0 after UINT32_MAX), floats with NaN payloads, infinities and -0;
//   - the stored file is smaller than the raw arrays for the data it is meant for (sorted index
//     lists, smooth floats) and the same inputs give the same bytes;
//   - bad files are Error BadInput naming the file: another magic, a header without the codec,
//     a frame running past the end, a frame that does not hold its count, a corrupt frame.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "panorelight/core/blob.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "testutil.hpp"

namespace pano {
namespace {

constexpr const char* kMagic = "PANOTB01";

uint32_t bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

TEST(Blob, EveryTypeRoundTripsBitForBit) {
  const std::string d = test::temp_dir("blob_roundtrip");
  std::vector<uint8_t> u8 = {0, 1, 255, 7, 7, 7};
  std::vector<uint32_t> u32 = {5, 3, 0, std::numeric_limits<uint32_t>::max(), 0, 1, 1, 2};
  std::vector<float> f32 = {0.0f,
                            -0.0f,
                            1.5f,
                            std::numeric_limits<float>::infinity(),
                            -std::numeric_limits<float>::infinity(),
                            1e-45f,
                            -3.25e38f};
  uint32_t payload = 0x7FC01234u;  // a NaN with a payload
  float nan;
  std::memcpy(&nan, &payload, 4);
  f32.push_back(nan);
  BlobWriter w;
  w.add("u8", u8);
  w.add("u32", u32);
  w.add("f32", f32);
  w.add("empty", std::vector<float>{});
  w.write(d + "/a.bin", kMagic, {{"what", "test"}});
  const Blob b = Blob::read(d + "/a.bin", kMagic);
  EXPECT_EQ(b.meta()["what"], "test");
  EXPECT_EQ(b.u8("u8"), u8);
  EXPECT_EQ(b.u32("u32"), u32);
  const std::vector<float> g = b.f32("f32");
  ASSERT_EQ(g.size(), f32.size());
  for (size_t i = 0; i < g.size(); ++i) EXPECT_EQ(bits(g[i]), bits(f32[i])) << i;
  EXPECT_TRUE(b.f32("empty").empty());
  EXPECT_TRUE(b.has("u32"));
  EXPECT_FALSE(b.has("none"));
}

TEST(Blob, CompressesIndexListsAndIsDeterministic) {
  const std::string d = test::temp_dir("blob_size");
  std::vector<uint32_t> idx(200000);
  std::vector<float> smooth(200000);
  for (size_t i = 0; i < idx.size(); ++i) {
    idx[i] = uint32_t(i * 3 + (i % 7));  // sorted, small steps
    smooth[i] = 1.0f + 0.25f * std::sin(float(i) * 1e-3f);
  }
  BlobWriter w;
  w.add("idx", idx);
  w.add("smooth", smooth);
  const uint64_t n = w.write(d + "/a.bin", kMagic, {});
  EXPECT_LT(n, (idx.size() + smooth.size()) * 4 / 3) << "stored bytes";
  w.write(d + "/b.bin", kMagic, {});
  EXPECT_EQ(read_file(d + "/a.bin"), read_file(d + "/b.bin"));
  const Blob b = Blob::read(d + "/a.bin", kMagic);
  EXPECT_EQ(b.u32("idx"), idx);
  EXPECT_EQ(b.f32("smooth"), smooth);
}

TEST(Blob, BadFilesAreRefusedNamingThem) {
  const std::string d = test::temp_dir("blob_bad");
  std::vector<float> f(4096);
  for (size_t i = 0; i < f.size(); ++i) f[i] = float(i) * 0.5f;
  BlobWriter w;
  w.add("f", f);
  w.write(d + "/good.bin", kMagic, {});
  const std::string good = read_file(d + "/good.bin");
  uint64_t hl = 0;
  std::memcpy(&hl, good.data() + 8, 8);
  const std::string header = good.substr(16, hl), data = good.substr(16 + hl);
  auto with_header = [&](const std::string& h, const std::string& body) {
    std::string s = good.substr(0, 8);
    const uint64_t n = h.size();
    s.append(reinterpret_cast<const char*>(&n), 8);
    return s + h + body;
  };
  // Each case must fail for its own reason: `why` is in the message.
  auto refused = [&](const std::string& bytes, const std::string& what, bool on_read,
                     const std::string& why) {
    const std::string p = d + "/bad.bin";
    write_file_atomic(p, bytes);
    try {
      const Blob b = Blob::read(p, kMagic);
      if (on_read) ADD_FAILURE() << what << ": read accepted";
      (void)b.f32("f");
      ADD_FAILURE() << what << ": accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), Exit::BadInput) << what;
      EXPECT_EQ(e.file(), p) << what << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << what << ": " << e.what();
    }
  };
  refused("PANOXX01" + good.substr(8), "another magic", true, "magic");
  std::string no_codec = header;
  no_codec.replace(no_codec.find("\"codec\":\"zstd\""), 14, "\"codex\":\"zstd\"");
  refused(with_header(no_codec, data), "no codec", true, "no codec");
  refused(good.substr(0, good.size() - 10), "a frame past the end", true, "past the end");
  std::string count = header;
  count.replace(count.find("\"count\":4096"), 12, "\"count\":4095");
  refused(with_header(count, data), "a frame that does not hold its count", true, "does not hold");
  std::string flipped = data;
  flipped[flipped.size() / 2] ^= 0x21;
  refused(with_header(header, flipped), "a corrupt frame", false, "corrupt zstd frame");
}

}  // namespace
}  // namespace pano
