// pano-pack: quantisation round-trip bounds per format, the seed mapping's clamps, pack.json
// sizes and hashes, load of OUT/pack == the dequantised values, determinism, bad input.
// Synthetic fit folders (shmaps.exr, fit.json, emissive.exr, points.exr) are written with
// write_image, 64x32, k = 16 unless stated.
#include <gtest/gtest.h>

#include <Imath/half.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/pack/pack.hpp"
#include "testutil.hpp"

using namespace pano;
namespace fs = std::filesystem;

namespace {

constexpr int W = 64, H = 32;

std::string chname(int i, int c) {
  return fmt::format("c{:02d}.{}", i, "RGB"[c]);
}

// Smooth coefficients with coefficient 0 in [0.2, 2.6] (a bright pixel: exceeds the seed's
// [-1, 1]) and the others in about ±0.9, some beyond ±1 at band 1 to exercise clamping.
float coeff(int x, int y, int i, int c) {
  double u = (x + 0.5) / W, v = (y + 0.5) / H;
  if (i == 0) return float(1.4 + 1.2 * std::sin(6.28 * u + c) * std::cos(3.14 * v));
  double a = (i < 4 ? 1.3 : 0.9) / (1 + 0.1 * i);
  return float(a * std::sin(6.28 * (i * 0.37 + c * 0.11) + 5 * u * (1 + c) - 3 * v * i));
}

struct FitSpec {
  int k = 16;
  int channels_k = 16;  // channels written to shmaps.exr
  std::string exr_bake = "b0b0b0b0b0b0b0b0", json_bake = "b0b0b0b0b0b0b0b0";
  bool rename_one = false;  // c05.G -> c05.Y
};

Image synthetic_shmaps(const FitSpec& f) {
  std::vector<std::string> ch;
  for (int i = 0; i < f.channels_k; ++i)
    for (int c = 0; c < 3; ++c) ch.push_back(chname(i, c));
  if (f.rename_one) ch[5 * 3 + 1] = "c05.Y";
  Image img(W, H, ch);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int i = 0; i < f.channels_k; ++i)
        for (int c = 0; c < 3; ++c) img.px(x, y)[i * 3 + c] = coeff(x, y, i, c);
  if (!f.exr_bake.empty()) img.meta["bake_hash"] = f.exr_bake;
  return img;
}

std::string make_fit(const std::string& name, const FitSpec& f = {}) {
  std::string dir = test::temp_dir(name);
  write_image(dir + "/shmaps.exr", synthetic_shmaps(f), WriteOptions{PixelType::Float});
  json j{{"k", f.k},
         {"bake_hash", f.json_bake},
         {"mapping", "equirect"},
         {"size", {W, H}},
         {"method", "synthetic"}};
  write_json_file(dir + "/fit.json", j);
  Image e(W, H, {"R", "G", "B"});
  for (size_t p = 0; p < e.npixels(); ++p) e.data[p * 3] = 0.25f * float(p % 7);
  write_image(dir + "/emissive.exr", e);
  Image pts(W, H, {"P.X", "P.Y", "P.Z", "A"});
  for (size_t p = 0; p < pts.npixels(); ++p) pts.data[p * 4 + 3] = 1;
  write_image(dir + "/points.exr", pts, WriteOptions{PixelType::Float});
  return dir;
}

std::string read_bytes(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// Runs pano-pack fit -o out with args; expects exit 0; returns pack.json.
json pack(const std::string& fit, const std::string& out, std::vector<std::string> args) {
  std::vector<std::string> a{fit, "-o", out, "-q"};
  a.insert(a.end(), args.begin(), args.end());
  auto r = test::run_tool("pano-pack", a);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return read_json_file(out + "/pack.json");
}

// |C' − C| ≤ scale/(2Q) per map, plus float rounding of the decode (1e-6 relative to the
// map's magnitude); returns the number of values checked.
size_t check_bound(const ShMaps& ref, const ShMaps& got, const json& pj, double Q) {
  EXPECT_EQ(got.k, ref.k);
  EXPECT_EQ(got.width, ref.width);
  EXPECT_EQ(got.height, ref.height);
  const int ns = 3 * ref.k;
  size_t n = 0;
  for (int s = 0; s < ns; ++s) {
    double scale = pj["maps"][s]["scale"].get<double>(), bias = pj["maps"][s]["bias"].get<double>();
    double bound = scale / (2 * Q) + 1e-6 * (std::abs(bias) + scale);
    double mx = 0;
    for (size_t p = 0; p < size_t(W) * H; ++p, ++n)
      mx = std::max(mx, std::abs(double(got.coeffs[p * ns + s]) - ref.coeffs[p * ns + s]));
    EXPECT_LE(mx, bound) << "map " << s;
    EXPECT_NEAR(pj["maps"][s]["max_error"].get<double>(), mx, 1e-7) << "map " << s;
  }
  return n;
}

}  // namespace

TEST(Pack, U8PerMapRoundTripAndSizes) {
  std::string fit = make_fit("pack_u8_fit"), out = test::temp_dir("pack_u8");
  json pj = pack(fit, out, {"--format", "u8"});
  ShMaps ref = read_fit_for_pack(fit);
  ShMaps got = load_packed_shmaps(out);
  EXPECT_EQ(check_bound(ref, got, pj, 255), size_t(W) * H * 48);
  EXPECT_EQ(got.source, "pack:u8");
  EXPECT_EQ(got.bake_hash, "b0b0b0b0b0b0b0b0");
  EXPECT_EQ(pj["decode"], "c = bias + scale * q / 255");
  EXPECT_EQ(pj["quantisation"]["clamped"], 0);
  // Per-map: bias = min, scale = max − min of that map.
  for (int s = 0; s < 48; ++s) {
    float lo = 1e30f, hi = -1e30f;
    for (size_t p = 0; p < size_t(W) * H; ++p) {
      lo = std::min(lo, ref.coeffs[p * 48 + s]);
      hi = std::max(hi, ref.coeffs[p * 48 + s]);
    }
    EXPECT_EQ(pj["maps"][s]["bias"].get<float>(), lo);
    EXPECT_EQ(pj["maps"][s]["scale"].get<float>(), hi - lo);
  }
  // One RGB PNG per coefficient; recorded sizes and hashes are the files'.
  ASSERT_EQ(pj["files"].size(), 16u);
  uint64_t total = 0;
  for (const auto& f : pj["files"]) {
    std::string p = out + "/" + f["name"].get<std::string>();
    EXPECT_EQ(f["bytes"].get<uint64_t>(), fs::file_size(p));
    EXPECT_EQ(f["hash"], hash_file(p));
    total += fs::file_size(p);
  }
  EXPECT_EQ(pj["size_on_disk"].get<uint64_t>(), total);
  EXPECT_EQ(pj["files"][3]["name"], "c03.png");
  // emissive.exr and points.exr copied byte for byte; the loader reads emissive.
  EXPECT_EQ(read_bytes(out + "/emissive.exr"), read_bytes(fit + "/emissive.exr"));
  EXPECT_EQ(read_bytes(out + "/points.exr"), read_bytes(fit + "/points.exr"));
  EXPECT_EQ(got.emissive, ref.emissive);
  // The relight check ran and reports a finite PSNR with its peak.
  EXPECT_EQ(pj["relight"]["directions"], 64);
  EXPECT_GT(pj["relight"]["psnr_db"].get<double>(), 30.0);
  EXPECT_GT(pj["relight"]["peak"].get<double>(), 0.0);
}

// What load returns is exactly what an engine reconstructs from the PNG bytes and pack.json:
// bias + scale·(q/255) in float (== comparison).
TEST(Pack, LoadEqualsEngineDecode) {
  std::string fit = make_fit("pack_dec_fit"), out = test::temp_dir("pack_dec");
  json pj = pack(fit, out, {});
  ShMaps got = load_packed_shmaps(out);
  ShMaps via = load_shmaps(out);  // the shmap.hpp entry point relighters use
  EXPECT_EQ(via.coeffs, got.coeffs);
  EXPECT_EQ(via.source, "pack:u8");
  EXPECT_EQ(via.pano.mapping, Mapping::Equirect);
  for (int i = 0; i < 16; ++i) {
    auto q = read_png_raw(out + fmt::format("/c{:02d}.png", i), W, H, 3, 8);
    for (int c = 0; c < 3; ++c) {
      const auto& m = pj["maps"][i * 3 + c];
      float scale = m["scale"].get<float>(), bias = m["bias"].get<float>();
      for (size_t p = 0; p < size_t(W) * H; ++p)
        ASSERT_EQ(got.coeffs[p * 48 + i * 3 + c], bias + scale * (float(q[p * 3 + c]) / 255.0f));
    }
  }
}

TEST(Pack, U16RoundTrip) {
  std::string fit = make_fit("pack_u16_fit"), out = test::temp_dir("pack_u16");
  json pj = pack(fit, out, {"--format", "u16"});
  check_bound(read_fit_for_pack(fit), load_packed_shmaps(out), pj, 65535);
  EXPECT_EQ(pj["decode"], "c = bias + scale * q / 65535");
  auto q = read_png_raw(out + "/c00.png", W, H, 3, 16);  // really 16-bit
  EXPECT_EQ(q.size(), size_t(W) * H * 3);
}

// Half: |C' − C| ≤ |C|·2^−11 (round to nearest, 11-bit significand) or 2^−25 for subnormals.
TEST(Pack, HalfWithinHalfPrecision) {
  std::string fit = make_fit("pack_half_fit"), out = test::temp_dir("pack_half");
  json pj = pack(fit, out, {"--format", "half"});
  ShMaps ref = read_fit_for_pack(fit), got = load_packed_shmaps(out);
  ASSERT_EQ(got.coeffs.size(), ref.coeffs.size());
  for (size_t j = 0; j < ref.coeffs.size(); ++j) {
    double c = ref.coeffs[j];
    ASSERT_LE(std::abs(got.coeffs[j] - c),
              std::max(std::abs(c) * std::ldexp(1.0, -11), std::ldexp(1.0, -25)));
    ASSERT_EQ(got.coeffs[j], float(Imath::half(ref.coeffs[j])));
  }
  EXPECT_EQ(pj["files"].size(), 1u);
  EXPECT_EQ(pj["files"][0]["name"], "shmaps.exr");
  Image h = read_image_header(out + "/shmaps.exr");
  EXPECT_EQ(h.channels.size(), 48u);
  EXPECT_EQ(h.meta["bake_hash"], "b0b0b0b0b0b0b0b0");
}

// A half pack's shmaps.exr is read by channel name, as the fit's is (shmap_coefficients): a
// renamed channel is named in the error, whatever the order OpenEXR stores the channels in.
TEST(Pack, HalfChannelsReadByName) {
  std::string fit = make_fit("pack_half_names_fit"), out = test::temp_dir("pack_half_names");
  pack(fit, out, {"--format", "half"});
  const std::string exr = out + "/shmaps.exr";
  Image img = read_image(exr);
  const int g5 = img.channel_index("c05.G");
  ASSERT_GE(g5, 0);
  img.channels[size_t(g5)] = "c05.X";
  write_image(exr, img, WriteOptions{PixelType::Half});
  json pj = read_json_file(out + "/pack.json");
  pj["files"][0]["hash"] = hash_file(exr);  // not a stale file: a wrong channel set
  write_json_file(out + "/pack.json", pj);
  try {
    load_packed_shmaps(out);
    FAIL() << "a pack without channel c05.G was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
    EXPECT_EQ(e.file(), exr);
    EXPECT_NE(std::string(e.what()).find("channel c05.G missing"), std::string::npos) << e.what();
  }
}

// The seed's fixed [−1, 1] → [0, 1] mapping clamps; the count reported equals the number of
// synthetic values outside [−1, 1] (coefficient 0 and band 1 exceed it), and unclamped values
// stay within 2/(2·255).
TEST(Pack, SeedMappingClampsAndCounts) {
  std::string fit = make_fit("pack_seed_fit"), out = test::temp_dir("pack_seed");
  json pj = pack(fit, out, {"--scale-bias", "seed"});
  ShMaps ref = read_fit_for_pack(fit), got = load_packed_shmaps(out);
  size_t outside = 0;
  for (size_t j = 0; j < ref.coeffs.size(); ++j) {
    float c = ref.coeffs[j];
    // A value within half a step outside ±1 rounds to 0 or 255 without clamping.
    bool clamps = (c + 1) / 2 * 255 < -0.5 || (c + 1) / 2 * 255 > 255.5;
    outside += clamps;
    if (!clamps)
      ASSERT_LE(std::abs(got.coeffs[j] - c), 1.0 / 255 + 1e-6);
    else
      ASSERT_EQ(std::abs(got.coeffs[j]), 1.0f);
  }
  EXPECT_GT(outside, 1000u);
  EXPECT_EQ(pj["quantisation"]["clamped"].get<size_t>(), outside);
  EXPECT_EQ(pj["maps"][7]["scale"], 2.0);
  EXPECT_EQ(pj["maps"][7]["bias"], -1.0);
  // Per-map relights far better than the seed mapping on the same maps.
  json pm = pack(fit, test::temp_dir("pack_seed_pm"), {});
  EXPECT_GT(pm["relight"]["psnr_db"].get<double>(), pj["relight"]["psnr_db"].get<double>() + 10);
}

TEST(Pack, GlobalScaleBias) {
  std::string fit = make_fit("pack_glob_fit"), out = test::temp_dir("pack_glob");
  json pj = pack(fit, out, {"--scale-bias", "global"});
  for (const auto& m : pj["maps"]) {
    EXPECT_EQ(m["scale"], pj["maps"][0]["scale"]);
    EXPECT_EQ(m["bias"], pj["maps"][0]["bias"]);
  }
  check_bound(read_fit_for_pack(fit), load_packed_shmaps(out), pj, 255);
  EXPECT_EQ(pj["quantisation"]["clamped"], 0);
}

// RGBA packing (s = 3i + c into pNN.png channel s % 4): ceil(48/4) = 12 images, the same
// decoded values as the RGB layout, A carried as data (not premultiplied).
TEST(Pack, RgbaLayoutSameValues) {
  std::string fit = make_fit("pack_rgba_fit"), o1 = test::temp_dir("pack_rgba"),
              o2 = test::temp_dir("pack_rgb");
  json pa = pack(fit, o1, {"--layout", "rgba"});
  pack(fit, o2, {"--layout", "rgb"});
  EXPECT_EQ(pa["files"].size(), 12u);
  EXPECT_EQ(pa["maps"][7]["file"], "p01.png");
  EXPECT_EQ(pa["maps"][7]["channel"], 3);
  EXPECT_EQ(load_packed_shmaps(o1).coeffs, load_packed_shmaps(o2).coeffs);
}

// Same inputs, same bytes at --threads 1 and 2.
TEST(Pack, DeterministicAcrossThreads) {
  std::string fit = make_fit("pack_det_fit"), o1 = test::temp_dir("pack_det1"),
              o2 = test::temp_dir("pack_det2");
  pack(fit, o1, {"--threads", "1"});
  pack(fit, o2, {"--threads", "2"});
  for (const char* f : {"pack.json", "c00.png", "c15.png"})
    EXPECT_EQ(read_bytes(o1 + "/" + f), read_bytes(o2 + "/" + f)) << f;
  // Half: the EXR carries no wall-clock stamp (its hash is in pack.json).
  std::string h1 = test::temp_dir("pack_deth1"), h2 = test::temp_dir("pack_deth2");
  pack(fit, h1, {"--format", "half", "--threads", "1"});
  pack(fit, h2, {"--format", "half", "--threads", "2"});
  EXPECT_EQ(read_bytes(h1 + "/pack.json"), read_bytes(h2 + "/pack.json"));
  EXPECT_EQ(read_bytes(h1 + "/shmaps.exr"), read_bytes(h2 + "/shmaps.exr"));
}

TEST(Pack, StalePackFileRefused) {
  std::string fit = make_fit("pack_stale_fit"), out = test::temp_dir("pack_stale");
  pack(fit, out, {});
  fs::copy_file(out + "/c01.png", out + "/c02.png", fs::copy_options::overwrite_existing);
  try {
    load_packed_shmaps(out);
    FAIL() << "a replaced map file was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
    EXPECT_NE(std::string(e.what()).find("hash"), std::string::npos) << e.what();
  }
}

// Bad input → exit 2 with a message naming the file; bad usage → 1; unwritable → 3.
TEST(Pack, BadInput) {
  auto expect = [](const std::string& fit, int code, const std::string& needle,
                   std::vector<std::string> extra = {}) {
    std::vector<std::string> a{fit, "-o", test::temp_dir("pack_bad_out")};
    a.insert(a.end(), extra.begin(), extra.end());
    auto r = test::run_tool("pano-pack", a);
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_NE(r.err.find("pano-pack: error:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  };
  FitSpec wrong_channels;
  wrong_channels.rename_one = true;
  expect(make_fit("pack_bad_ch", wrong_channels), 2, "c05.G");
  FitSpec k_mismatch;
  k_mismatch.k = 9;  // fit.json says 9, shmaps.exr has 16 coefficients
  expect(make_fit("pack_bad_k", k_mismatch), 2, "k = 9");
  FitSpec k_not_square;
  k_not_square.k = 10;
  expect(make_fit("pack_bad_k10", k_not_square), 2, "not a square");
  FitSpec other_bake;
  other_bake.json_bake = "1111111111111111";
  expect(make_fit("pack_bad_bake", other_bake), 2, "1111111111111111");
  FitSpec no_bake;
  no_bake.exr_bake = "";
  expect(make_fit("pack_bad_nobake", no_bake), 2, "bake_hash");
  std::string good = make_fit("pack_bad_usage");
  expect(good, 1, "--format", {"--format", "u4"});
  expect(good, 1, "--scale-bias", {"--scale-bias", "none"});
  expect(good, 1, "--layout", {"--format", "half", "--layout", "rgba"});
  expect(good + "/missing", 3, "fit.json");
  // Unwritable output: a folder below a regular file.
  auto r = test::run_tool("pano-pack", {good, "-o", good + "/fit.json/sub"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_EQ(test::run_tool("pano-pack", {good}).exit_code, 1);  // -o required
}
