// The sidecars as structs (fit_info.hpp, pack_info.hpp, model_info.hpp, ycube.hpp,
// compare_info.hpp): each reads back what it writes, key for key and byte for byte; the
// minimal hand-made files the seed's readers accepted still read; a missing or mistyped field
// is Error BadInput naming the file.
#include <gtest/gtest.h>

#include <filesystem>

#include "panorelight/bake/heldout_info.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/fit/fit_info.hpp"
#include "panorelight/pack/pack_info.hpp"
#include "panorelight/pack/ycube.hpp"
#include "panorelight/relight/compare_info.hpp"
#include "panorelight/relight/model_info.hpp"
#include "testutil.hpp"

namespace fs = std::filesystem;
using namespace pano;

namespace {

FitInfo sh_fit() {
  FitInfo f;
  f.tool = "test";
  f.k = 9;
  f.sh.band = 2;
  f.sh.method = "ridge";
  f.sh.lambda = 0.01;
  f.sh.window = "hanning";
  f.sh.band_weights = {1.0, 0.75, 0.25};
  f.sh.condition_number = 12.5;
  f.sh.fit_condition_number = std::numeric_limits<double>::infinity();  // written as null
  f.sh.gram_min = 0.1;
  f.sh.gram_max = 1.2;
  f.sh.ill_conditioned = true;
  f.sh.coefficient_rms = {0.5, 0.25, 0.125, 0, 0, 0, 0, 0, 0};
  f.sh.tile_rms = 0.3;
  f.sh.residual_rms = 0.1;
  f.sh.residual_rms_relative = 1.0 / 3.0;
  f.sh.loo_rms = 0.2;  // loo_rms_relative left undefined: null
  f.grid = FitGridInfo{"hemi-latlong:8x32", 256, true, 3, 6.28};
  f.bake_hash = "b0b0b0b0b0b0b0b0";
  f.scene_hash = "5c5c5c5c5c5c5c5c";
  f.tiles_hash = "7171717171717171";
  f.mapping = Mapping::Cylindrical;
  f.width = 64;
  f.height = 16;
  f.eye = {0.5, 1.5, -2};
  f.params = {{"k", 9}, {"method", "ridge:0.01"}};
  f.files = {{"shmaps", "shmaps.exr"}, {"emissive", "emissive.exr"}, {"points", "points.exr"}};
  return f;
}

FitInfo cpca_fit(bool stream) {
  FitInfo f;
  f.basis = Basis::Cpca;
  f.tool = "test";
  f.clusters = 16;
  f.terms = 3;
  f.grid = FitGridInfo{"latlong:8x16", 128, false, 0, 0.0, 8, 16};
  f.cpca.active_pixels = 1000;
  f.cpca.cluster_min = 10;
  f.cpca.cluster_max = 200;
  f.cpca.tile_rms = 0.4;
  f.cpca.colour_residual_relative = 0.05;
  f.cpca.basis_residual_relative = 0.2;
  f.cpca.residual_rms_relative = 0.21;
  if (stream) {
    f.cpca.stream_cluster_grid = "latlong:4x8";
    f.cpca.stream_rule = "test";
  } else {
    f.tiles_hash = "7171717171717171";
  }
  f.bake_hash = "b0b0b0b0b0b0b0b0";
  f.mapping = Mapping::Equirect;
  f.width = 32;
  f.height = 16;
  f.files = {{"pixels", "cpca.exr"},
             {"bases", "bases.exr"},
             {"emissive", "emissive.exr"},
             {"points", "points.exr"}};
  return f;
}

template <class F>
void expect_bad_input(F&& f, const std::string& file, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << "no error, expected: " << what;
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput) << e.what();
    EXPECT_NE(e.file().find(file), std::string::npos) << e.file() << ": " << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(FitInfo, ShRoundTripsKeyForKey) {
  const json j = fit_info_to_json(sh_fit());
  // The fits' key order (fit.json is the same bytes as before the struct existed).
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  const std::vector<std::string> want = {"format",
                                         "provenance",
                                         "k",
                                         "band",
                                         "method",
                                         "lambda",
                                         "window",
                                         "grid",
                                         "condition_number",
                                         "gram_eigenvalues",
                                         "fit_condition_number",
                                         "ill_conditioned",
                                         "coefficient_rms",
                                         "tile_rms",
                                         "residual_rms",
                                         "residual_rms_relative",
                                         "loo_rms",
                                         "loo_rms_relative",
                                         "residual_definition",
                                         "bake_hash",
                                         "scene_hash",
                                         "tiles_hash",
                                         "mapping",
                                         "size",
                                         "eye",
                                         "params",
                                         "files",
                                         "conventions"};
  EXPECT_EQ(keys, want);
  EXPECT_TRUE(j["fit_condition_number"].is_null());
  EXPECT_TRUE(j["loo_rms_relative"].is_null());
  const FitInfo back = fit_info_from_json(j, "fit.json");
  EXPECT_EQ(fit_info_to_json(back).dump(), j.dump());
  EXPECT_EQ(back.method_spec(), "ridge:0.01");  // one name for the method, from its parts
  EXPECT_FALSE(back.sh.fit_condition_number.has_value());
  ASSERT_TRUE(back.sh.loo_rms.has_value());
  EXPECT_EQ(*back.sh.loo_rms, 0.2);
  EXPECT_EQ(back.grid->spec, "hemi-latlong:8x32");
  EXPECT_EQ(back.eye, glm::dvec3(0.5, 1.5, -2));
}

TEST(FitInfo, CpcaRoundTripsForBothSources) {
  for (bool stream : {false, true}) {
    const json j = fit_info_to_json(cpca_fit(stream));
    EXPECT_EQ(j.contains("tiles_hash"), !stream);
    EXPECT_EQ(j.value("source", ""), stream ? "stream" : "");
    EXPECT_TRUE(j["conventions"].contains("cpca"));
    const FitInfo back = fit_info_from_json(j, "fit.json");
    EXPECT_EQ(fit_info_to_json(back).dump(), j.dump()) << stream;
    EXPECT_EQ(back.method_spec(), "cpca");
    EXPECT_EQ(back.residual_rms_relative().value_or(-1), 0.21);
  }
}

TEST(FitInfo, WrittenFileReadsBack) {
  const std::string d = test::temp_dir("fitinfo_file");
  write_fit_info(d, sh_fit());
  const std::string text = read_file(d + "/fit.json");
  write_fit_info(d, read_fit_info(d));
  EXPECT_EQ(read_file(d + "/fit.json"), text);
}

TEST(FitInfo, TheSeedsMinimalFileReads) {
  // What hand-made SH fits (and the seed's) hold: the identity alone.
  const json j = {{"k", 16}, {"bake_hash", "b"}, {"mapping", "equirect"}, {"size", {8, 4}}};
  const FitInfo f = fit_info_from_json(j, "fit.json");
  EXPECT_EQ(f.basis, Basis::Sh);
  EXPECT_EQ(f.k, 16);
  EXPECT_EQ(f.width, 8);
  EXPECT_EQ(f.height, 4);
  EXPECT_FALSE(f.grid.has_value());
  EXPECT_EQ(f.method_spec(), "lsq");
}

TEST(FitInfo, BadFieldsNameTheFile) {
  const json ok = {{"k", 16}, {"bake_hash", "b"}, {"mapping", "equirect"}, {"size", {8, 4}}};
  auto with = [&](const char* key, json v) {
    json j = ok;
    if (v.is_discarded())
      j.erase(key);
    else
      j[key] = v;
    return j;
  };
  const json gone = json(json::value_t::discarded);
  expect_bad_input([&] { fit_info_from_json(with("bake_hash", gone), "x/fit.json"); }, "x/fit.json",
                   "bake_hash");
  expect_bad_input([&] { fit_info_from_json(with("k", 15), "x/fit.json"); }, "x/fit.json",
                   "k = 15");
  expect_bad_input([&] { fit_info_from_json(with("size", {8}), "x/fit.json"); }, "x/fit.json",
                   "'size' is not [W, H]");
  expect_bad_input([&] { fit_info_from_json(with("tile_rms", "x"), "x/fit.json"); }, "x/fit.json",
                   "'tile_rms' is not a number");
  expect_bad_input([&] { fit_info_from_json(with("basis", "wavelet"), "x/fit.json"); },
                   "x/fit.json", "unknown basis 'wavelet'");
  expect_bad_input(
      [&] {
        fit_info_from_json(with("files", {{"shmaps", 3}}), "x/fit.json");
      },
      "x/fit.json", "files.shmaps");
  json cp = fit_info_to_json(cpca_fit(false));
  cp.erase("grid");
  expect_bad_input([&] { fit_info_from_json(cp, "x/fit.json"); }, "x/fit.json", "grid.spec");
  cp = fit_info_to_json(cpca_fit(false));
  cp["terms"] = 65;
  expect_bad_input([&] { fit_info_from_json(cp, "x/fit.json"); }, "x/fit.json",
                   "terms = 65 out of range");
}

// pack.json as the packers wrote it before the one schema: SH "width"/"height", "extra_files"
// as objects (SH) or names (cpca), "fit" with "<stem>_hash" keys.
TEST(PackInfo, ReadsOldSchemaShAndCpcaPacks) {
  json sh = {{"format", "u8"},
             {"layout", "rgb"},
             {"scale_bias", "per-map"},
             {"k", 1},
             {"width", 4},
             {"height", 2},
             {"mapping", "cylindrical"},
             {"bake_hash", "b"},
             {"fit", {{"dir", "out/fit"}, {"shmaps_hash", "hs"}, {"fit_json_hash", "h"}}},
             {"maps", json::array()},
             {"files", {{{"name", "c00.png"}, {"bytes", 10}, {"hash", "h0"}}}},
             {"size_on_disk", 10},
             {"extra_files", {{{"name", "emissive.exr"}, {"bytes", 5}, {"hash", "h1"}}}},
             {"quantisation", {{"rms_error", 0.1}, {"max_error", 0.2}, {"clamped", 3}}},
             {"relight", {{"directions", 4}, {"rmse", 0.01}, {"psnr_db", nullptr}}}};
  for (const char* c : {"R", "G", "B"})
    sh["maps"].push_back(
        {{"i", 0}, {"c", c}, {"file", "c00.png"}, {"channel", 0}, {"scale", 2}, {"bias", -1}});
  const PackInfo p = pack_info_from_json(sh, "pack.json");
  EXPECT_EQ(p.basis, Basis::Sh);
  EXPECT_EQ(p.k, 1);
  EXPECT_EQ(p.maps.size(), 3u);
  EXPECT_EQ(p.maps[1].c, "G");
  EXPECT_EQ(p.maps[2].bias, -1);
  EXPECT_EQ(p.size_on_disk, 10u);
  EXPECT_EQ(p.width, 4);
  EXPECT_EQ(p.height, 2);
  EXPECT_EQ(p.extra_files, (std::vector<PackFile>{{"emissive.exr", 5, "h1"}}));
  EXPECT_EQ(p.fit_dir, "out/fit");
  EXPECT_EQ(p.fit_files, (std::vector<PackSourceFile>{{"shmaps.exr", "hs"}}));
  ASSERT_TRUE(p.quantisation && p.relight);
  EXPECT_EQ(p.quantisation->clamped, 3u);
  EXPECT_FALSE(p.relight->psnr_db.has_value());

  const json cp = {{"format", "u8"},
                   {"basis", "cpca"},
                   {"clusters", 4},
                   {"terms", 2},
                   {"grid", {{"spec", "latlong:4x8"}}},
                   {"size", {4, 2}},
                   {"mapping", "equirect"},
                   {"bake_hash", "b"},
                   {"files", json::array()},
                   {"size_on_disk", 0},
                   {"extra_files", {"emissive.exr", "points.exr"}},
                   {"cluster_bits", 8},
                   {"colour_scale", 2.5},
                   {"colour_transfer", "srgb"},
                   {"function_codes", {0.5, 0.25}}};
  const PackInfo q = pack_info_from_json(cp, "pack.json");
  EXPECT_EQ(q.basis, Basis::Cpca);
  EXPECT_EQ(q.grid_spec(), "latlong:4x8");
  EXPECT_EQ(q.width, 4);
  EXPECT_EQ(q.extra_files, (std::vector<PackFile>{{"emissive.exr", 0, ""}, {"points.exr", 0, ""}}));
  ASSERT_TRUE(q.cpca_codes.has_value());
  EXPECT_EQ(q.cpca_codes->colour_scale, 2.5);
  EXPECT_EQ(q.cpca_codes->function_codes, (std::vector<double>{0.5, 0.25}));

  json bad = sh;
  bad.erase("size_on_disk");
  expect_bad_input([&] { pack_info_from_json(bad, "y/pack.json"); }, "y/pack.json", "size_on_disk");
  bad = sh;
  bad["maps"].erase(0);
  expect_bad_input([&] { pack_info_from_json(bad, "y/pack.json"); }, "y/pack.json",
                   "'maps' must list 3 maps");
  bad = sh;
  bad["format"] = "u4";
  expect_bad_input([&] { pack_info_from_json(bad, "y/pack.json"); }, "y/pack.json",
                   "unknown format 'u4'");
  bad = cp;
  bad["clusters"] = 0;
  expect_bad_input([&] { pack_info_from_json(bad, "y/pack.json"); }, "y/pack.json",
                   "clusters = 0 out of range");
  bad = cp;
  bad["function_codes"][1] = -1;
  expect_bad_input([&] { pack_info_from_json(bad, "y/pack.json"); }, "y/pack.json",
                   "function_codes[1] is not a finite peak");
  bad = sh;
  bad.erase("width");
  expect_bad_input([&] { pack_info_from_json(bad, "y/pack.json"); }, "y/pack.json", "width");
}

namespace {

// The identity of a pack of a fit in `fit_dir`, as pack_info_of_fit records it.
PackInfo pack_base(Basis basis, PackFormat format, const std::string& fit_dir) {
  PackInfo p;
  p.tool = "test";
  p.format = format;
  p.basis = basis;
  p.width = 4;
  p.height = 2;
  p.bake_hash = "b0b0";
  p.fit_dir = fit_dir;
  p.fit_json_hash = "hf";
  return p;
}

PackInfo sh_pack(PackFormat format) {
  PackInfo p = pack_base(Basis::Sh, format, "out/fit");
  p.k = 1;
  p.mapping = Mapping::Cylindrical;
  p.layout = format == PackFormat::Half ? "exr" : "rgba";
  p.scale_bias = format == PackFormat::Half ? "none" : "global";
  p.fit_files = {{"shmaps.exr", "hs"}};
  for (int c = 0; c < 3; ++c)
    p.maps.push_back({0, std::string(1, "RGB"[c]),
                      format == PackFormat::Half ? "shmaps.exr" : "p00.png", c, 0.1f * (c + 1),
                      -0.5 + c, 1e-3 * c, 2e-3, format == PackFormat::Half ? 0u : 7u * c});
  p.files = {{format == PackFormat::Half ? "shmaps.exr" : "p00.png", 100, "h0"}};
  p.size_on_disk = 100;
  p.extra_files = {{"emissive.exr", 5, "h1"}, {"points.exr", 6, "h2"}};
  p.quantisation = PackQuantisation{0.01, 0.02, 3, "SH coefficients, all maps"};
  p.relight = PackRelightCheck{64, 0.001, 0.004, 1.5, 61.5};
  p.params = {{"format", pack_format_name(format)}, {"png_level", 9}};
  return p;
}

PackInfo cpca_pack(PackFormat format) {
  PackInfo p = pack_base(Basis::Cpca, format, "sweep/fit-cpca");
  p.clusters = 2;
  p.terms = 1;
  p.grid = FitGridInfo{"latlong:4x8", 32, false, 0, 0, 4, 8};
  p.fit_files = {{"cpca.exr", "hc"}, {"bases.exr", "hb"}};
  if (format != PackFormat::Half)
    p.cpca_codes =
        PackCpcaCodes{8, 2.5f, format == PackFormat::U8 ? "srgb" : "linear", 4, {0.5, 0.25f, 1, 2}};
  p.files = {{"cluster.png", 10, "h0"}, {"colour.png", 20, "h1"}};
  p.size_on_disk = 30;
  p.extra_files = {{"emissive.exr", 5, "h1"}, {"points.exr", 6, "h2"}, {"pointlight.bin", 7, "h3"}};
  return p;
}

PackInfo vis_pack(bool indirect) {
  PackInfo p = pack_base(Basis::Vis, PackFormat::U16, "sweep/fit-vis");
  if (indirect) {
    p.clusters = 3;
    p.terms = 2;
    p.indirect = "indirect";
    p.indirect_grid = "latlong:8x16";
  }
  p.grid = FitGridInfo{"latlong:16x32", 512, false, 0, 0, 16, 32};
  p.width = 8;
  p.height = 4;
  p.files = {{"direct.bin", 10, "h0"}, {"indirect/cluster.png", 20, "h1"}};
  p.size_on_disk = 30;
  p.extra_files = {{"emissive.exr", 5, "h1"}, {"points.exr", 6, "h2"}};
  return p;
}

}  // namespace

// One writer for every basis: from_json(to_json(x)) == x field for field, and
// to_json(from_json(j)) == j key for key, in one schema ("size", extra_files as objects).
TEST(PackInfo, RoundTripsKeyForKeyForEveryBasis) {
  std::vector<PackInfo> packs;
  for (PackFormat f : {PackFormat::U8, PackFormat::U16, PackFormat::Half}) {
    packs.push_back(sh_pack(f));
    packs.push_back(cpca_pack(f));
  }
  packs.push_back(vis_pack(true));
  packs.push_back(vis_pack(false));
  for (const PackInfo& x : packs) {
    SCOPED_TRACE(basis_name(x.basis) + " " + pack_format_name(x.format));
    const json j = pack_info_to_json(x);
    const PackInfo r = pack_info_from_json(j, "pack.json");
    EXPECT_EQ(r.format, x.format);
    EXPECT_EQ(r.basis, x.basis);
    EXPECT_EQ(r.k, x.k);
    EXPECT_EQ(r.clusters, x.clusters);
    EXPECT_EQ(r.terms, x.terms);
    EXPECT_EQ(r.grid, x.grid);
    EXPECT_EQ(r.indirect, x.indirect);
    EXPECT_EQ(r.indirect_grid, x.indirect_grid);
    EXPECT_EQ(r.width, x.width);
    EXPECT_EQ(r.height, x.height);
    EXPECT_EQ(r.mapping, x.mapping);
    EXPECT_EQ(r.bake_hash, x.bake_hash);
    EXPECT_EQ(r.layout, x.layout);
    EXPECT_EQ(r.scale_bias, x.scale_bias);
    EXPECT_EQ(r.fit_dir, x.fit_dir);
    EXPECT_EQ(r.fit_json_hash, x.fit_json_hash);
    EXPECT_EQ(r.fit_files, x.fit_files);
    EXPECT_EQ(r.maps, x.maps);
    EXPECT_EQ(r.cpca_codes, x.cpca_codes);
    EXPECT_EQ(r.files, x.files);
    EXPECT_EQ(r.size_on_disk, x.size_on_disk);
    EXPECT_EQ(r.extra_files, x.extra_files);
    EXPECT_EQ(r.quantisation, x.quantisation);
    EXPECT_EQ(r.relight, x.relight);
    EXPECT_EQ(r.params, x.params);
    EXPECT_EQ(r.tool, x.tool);
    EXPECT_TRUE(r == x);  // and no field left out above
    EXPECT_EQ(pack_info_to_json(r).dump(), j.dump());
    // Every key, in order, and none of another schema.
    EXPECT_TRUE(j.contains("size"));
    EXPECT_FALSE(j.contains("width"));
    for (const json& e : j["extra_files"]) EXPECT_TRUE(e.is_object());
  }
  // Written files read back as written.
  const std::string d = test::temp_dir("packinfo");
  write_pack_info(d, cpca_pack(PackFormat::U8));
  EXPECT_TRUE(read_pack_info(d) == cpca_pack(PackFormat::U8));
  EXPECT_EQ(read_json_file(d + "/pack.json").dump(),
            pack_info_to_json(cpca_pack(PackFormat::U8)).dump());
}

TEST(ModelInfo, LabelAndBytesFromTheSidecar) {
  const std::string d = test::temp_dir("modelinfo");
  FitInfo f = sh_fit();
  write_fit_info(d, f);
  std::string blob(1234, 'x');
  write_file_atomic(d + "/shmaps.exr", blob);
  ModelInfo m = read_model_info(d);
  ASSERT_TRUE(m.fit.has_value());
  EXPECT_FALSE(m.is_pack());
  EXPECT_EQ(m.label(), "sh k=9 float");
  EXPECT_EQ(m.bytes(d), 1234u);  // emissive and points are not the model's bytes
  fs::remove(d + "/shmaps.exr");
  expect_bad_input([&] { m.bytes(d); }, "shmaps.exr", "listed in fit.json but missing");

  ModelInfo c;
  c.pack = PackInfo{};
  c.pack->basis = Basis::Cpca;
  c.pack->format = PackFormat::U8;
  c.pack->clusters = 768;
  c.pack->terms = 2;
  c.pack->size_on_disk = 99;
  EXPECT_EQ(c.label(), "cpca 768x2 u8");
  EXPECT_EQ(c.bytes(d), 99u);

  try {
    read_model_info(test::temp_dir("modelinfo_empty"));
    ADD_FAILURE() << "no error for a folder without a sidecar";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::IO) << e.what();
  }
}

TEST(YcubeInfo, WriteReadsBackByteForByte) {
  for (YcubeFormat fmt : {YcubeFormat::Float, YcubeFormat::U8}) {
    const std::string d =
        test::temp_dir(fmt == YcubeFormat::U8 ? "ycubeinfo_u8" : "ycubeinfo_float");
    YcubeOptions o;
    o.k = 4;
    o.size = 4;
    o.format = fmt;
    const YcubeInfo w = write_ycube(d, o, "test");
    const YcubeInfo r = read_ycube_info(d);
    EXPECT_EQ(r.options.k, 4);
    EXPECT_EQ(r.maps.size(), 4u);
    EXPECT_EQ(r.size_on_disk, w.size_on_disk);
    ASSERT_EQ(r.files.size(), w.files.size());
    EXPECT_EQ(r.files[3].hash, w.files[3].hash);
    EXPECT_EQ(r.maps[2].scale, w.maps[2].scale);
    // Re-serialised, the read struct is the file, byte for byte.
    const std::string again = test::temp_dir("ycubeinfo_again");
    write_json_file(again + "/ycube.json", ycube_info_to_json(r));
    EXPECT_EQ(read_file(again + "/ycube.json"), read_file(d + "/ycube.json"));
  }
}

TEST(CompareInfo, RoundTrips) {
  CompareInfo c;
  c.tool = "test";
  c.params = {{"maps", "x"}};
  c.mask = "all pixels (no points.exr)";
  c.max_rmse = 0.5;
  CompareEntry e;
  e.index = 3;
  e.truth = "t.exr";
  e.truth_hash = "h";
  e.error_map = "error/0003.exr";
  e.stats.pixels = 10;
  e.stats.rmse = 0.1;
  e.stats.rel_rmse = 0.5;
  e.stats.psnr = 30;
  e.stats.peak = 2;
  e.stats.srgb_psnr = 25;
  c.lights = {e};
  e.stats.rmse = 0;  // identical: PSNRs written as null, read back as +inf
  e.stats.psnr = e.stats.srgb_psnr = std::numeric_limits<double>::infinity();
  c.environments = {e};
  const json j = compare_info_to_json(c);
  const CompareInfo back = compare_info_from_json(j, "compare.json");
  EXPECT_EQ(compare_info_to_json(back).dump(), j.dump());
  EXPECT_EQ(back.lights[0].stats.psnr, 30);
  EXPECT_TRUE(std::isinf(back.environments[0].stats.psnr));
  EXPECT_EQ(back.max_rmse.value_or(-1), 0.5);
  json bad = j;
  bad["lights"] = 3;
  expect_bad_input([&] { compare_info_from_json(bad, "z/compare.json"); }, "z/compare.json",
                   "'lights' is not an array");
}

TEST(HeldoutInfo, ReadsWhatTheBakeWritesAndChecksEnvironments) {
  const std::string bake = test::temp_dir("heldoutinfo");
  fs::create_directories(bake + "/heldout");
  HeldoutInfo h;
  h.tool = "test";
  h.bake_hash = "b0b0b0b0b0b0b0b0";
  h.lights_file = "lights.json";
  h.lights_hash = "h";
  Light l;
  l.direction = glm::normalize(glm::dvec3(0.2, 0.9, 0.3));
  h.lights = {l};
  h.light_entries = lights_to_json(h.lights)["lights"];
  h.light_entries[0]["name"] = "sun";
  h.files = {"0000.exr"};
  h.environments.push_back(
      {"",
       "",
       1,
       "",
       {{"env", "sky.exr"}, {"file", "heldout/env-0000.exr"}, {"env_intensity", 2}}});
  write_json_file(bake + "/heldout/heldout.json", heldout_info_to_json(h));
  const HeldoutInfo r = read_heldout_info(bake + "/heldout");
  ASSERT_EQ(r.lights.size(), 1u);
  EXPECT_NEAR(r.lights[0].direction.y, l.direction.y, 1e-12);
  EXPECT_EQ(r.light_entries[0]["name"], "sun");
  ASSERT_EQ(r.environments.size(), 1u);
  EXPECT_EQ(r.environments[0].intensity, 2);
  EXPECT_EQ(r.environments[0].env_file, (fs::path(bake) / "sky.exr").string());
  EXPECT_EQ(r.environments[0].name, "env-0");
  EXPECT_EQ(heldout_info_to_json(r).dump(), heldout_info_to_json(h).dump());

  // Environments only ("lights": []) is a bake too.
  h.lights.clear();
  h.light_entries = json::array();
  h.files.clear();
  write_json_file(bake + "/heldout/heldout.json", heldout_info_to_json(h));
  EXPECT_TRUE(read_heldout_info(bake + "/heldout").lights.empty());

  h.environments[0].entry["env_intensity"] = -1;
  write_json_file(bake + "/heldout/heldout.json", heldout_info_to_json(h));
  expect_bad_input([&] { read_heldout_info(bake + "/heldout"); }, "heldout.json",
                   "env_intensity must be finite");
}
