// The floor (floor.hpp): held-out directional lights relit from the tile store's grid samples
// equal an independent interpolation of the bake's reference panoramas (ref/NNNN.exr: the
// same half values), with interpolation weights computed here from the formulas (bilinear in
// (u, v) on lat-long grids, planar barycentric over a brute-force convex hull on Fibonacci
// grids), not by GridInterpolator; and pano-report's report.json carries the same figures.
// Without a tile store (a dense grid baked with --no-ref) the floor replays the bake
// (evaluate_floor_replay): on a real small bake it equals the tile-store floor to the bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <numbers>

#include "panorelight/bake/bake.hpp"
#include "panorelight/bake/manifest.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/fit/shfit.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/pack/pack.hpp"
#include "panorelight/report/floor.hpp"
#include "panorelight/report/report.hpp"
#include "panorelight/tiles/rebin.hpp"
#include "test_rebin_bake.hpp"
#include "testutil.hpp"

namespace fs = std::filesystem;

namespace pano {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kW = 24, kH = 12;

// A pixel's value under a unit light from d: smooth in d (affine plus a bump), per pixel.
double g(int x, int y, int c, const glm::dvec3& d) {
  const glm::dvec3 a[3] = {{0.3, -0.2, 0.4}, {-0.1, 0.35, 0.2}, {0.25, 0.1, -0.3}};
  return 0.6 + glm::dot(d, a[c]) * (1.0 + 0.03 * x) + 0.2 * d.z * d.z + 0.01 * y;
}

std::vector<Light> heldout_lights() {
  std::vector<Light> ls;
  for (glm::dvec3 d : {glm::dvec3(0.3, 0.5, 0.81), glm::dvec3(-0.7, 0.2, -0.3),
                       glm::dvec3(0.05, -0.02, 0.999), glm::dvec3(0.9, -0.4, 0.1)}) {
    Light l;
    l.direction = glm::normalize(d);
    ls.push_back(l);
  }
  ls[1].color = {1.0, 0.5, 0.25};
  ls[3].intensity = 2.0;
  Light p;  // a point light: outside the floor
  p.type = LightType::Point;
  p.position = {0, 2, 0};
  p.intensity = 3;
  ls.insert(ls.begin() + 2, p);
  return ls;
}

// bake (refs, emissive, points, held-out truth = g at the light + emissive) and its tiles.
void make_out(const std::string& out, const std::string& spec) {
  const LightGrid grid = make_grid(spec);
  const std::string bake = out + "/bake";
  const BakeManifest m = test::write_synthetic_bake(
      bake, kW, kH, spec,
      [&](int x, int y, size_t j, int c) { return float(g(x, y, c, grid.dirs[j])); }, spec);
  const std::vector<Light> ls = heldout_lights();
  const Image em = read_image(bake + "/emissive.exr");
  fs::create_directories(bake + "/heldout");
  for (size_t i = 0; i < ls.size(); ++i) {
    Image t(kW, kH, {"R", "G", "B"});
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x)
        for (int c = 0; c < 3; ++c)
          t.px(x, y)[c] =
              ls[i].type == LightType::Directional
                  ? float(g(x, y, c, ls[i].direction) * ls[i].color[c] * ls[i].intensity) +
                        em.px(x, y)[c]
                  : 0.5f;
    write_image(bake + "/" + heldout_name(i), t, WriteOptions{PixelType::Float});
  }
  nlohmann::ordered_json hj = lights_to_json(ls);
  hj["bake_hash"] = m.bake_hash;
  write_json_file(bake + "/heldout/heldout.json", hj);
  RebinOptions ro;
  ro.tile_w = 8;  // 3x2 tiles, the last row short
  ro.tile_h = 8;
  rebin(bake, out + "/tiles", ro, "test_floor");
}

// Independent weights: lat-long bilinear from the header formulas.
std::vector<std::pair<size_t, double>> latlong_weights(const LightGrid& gr, glm::dvec3 d) {
  double phi = std::atan2(d.y, d.x);
  if (phi < 0) phi += 2 * kPi;
  // hemi-latlong: rings uniform in θ' = acos(2 cosθ − 1), below the horizon clamped.
  const double theta = gr.kind == GridKind::HemiLatLong
                           ? std::acos(std::clamp(2 * d.z - 1, -1.0, 1.0))
                           : std::acos(std::clamp(d.z, -1.0, 1.0));
  const double u = phi / (2 * kPi) * gr.n_phi - 0.5;
  const double v = std::clamp(theta / kPi * gr.n_theta - 0.5, 0.0, double(gr.n_theta - 1));
  const int i0 = int(std::floor(u)), j0 = int(std::floor(v));
  const double fu = u - i0, fv = v - j0;
  auto wrap = [&](int i) { return size_t(((i % gr.n_phi) + gr.n_phi) % gr.n_phi); };
  const int j1 = std::min(j0 + 1, gr.n_theta - 1);
  return {{size_t(j0) * gr.n_phi + wrap(i0), (1 - fu) * (1 - fv)},
          {size_t(j0) * gr.n_phi + wrap(i0 + 1), fu * (1 - fv)},
          {size_t(j1) * gr.n_phi + wrap(i0), (1 - fu) * fv},
          {size_t(j1) * gr.n_phi + wrap(i0 + 1), fu * fv}};
}

// Independent weights on a point grid: the brute-force hull facet the ray along d crosses,
// planar barycentric coordinates of the crossing point.
std::vector<std::pair<size_t, double>> hull_weights(const LightGrid& gr, glm::dvec3 d) {
  const auto& P = gr.dirs;
  const size_t n = P.size();
  for (size_t a = 0; a < n; ++a)
    for (size_t b = a + 1; b < n; ++b)
      for (size_t c = b + 1; c < n; ++c) {
        glm::dvec3 nrm = glm::cross(P[b] - P[a], P[c] - P[a]);
        const double off = glm::dot(nrm, P[a]);
        if (off < 0) nrm = -nrm;
        bool facet = true;
        for (size_t q = 0; q < n && facet; ++q) facet = glm::dot(nrm, P[q] - P[a]) <= 1e-12;
        if (!facet) continue;
        const double t = glm::dot(nrm, P[a]) / glm::dot(nrm, d);
        if (!(t > 0)) continue;
        const glm::dvec3 p = t * d;
        const double area = glm::dot(glm::cross(P[b] - P[a], P[c] - P[a]), nrm);
        const double wa = glm::dot(glm::cross(P[b] - p, P[c] - p), nrm) / area;
        const double wb = glm::dot(glm::cross(P[c] - p, P[a] - p), nrm) / area;
        const double wc = 1 - wa - wb;
        if (wa >= -1e-9 && wb >= -1e-9 && wc >= -1e-9) return {{a, wa}, {b, wb}, {c, wc}};
      }
  ADD_FAILURE() << "no facet";
  return {};
}

Image independent_floor(const std::string& bake, const LightGrid& gr, const Light& L) {
  const auto w = gr.kind == GridKind::Fibonacci ? hull_weights(gr, L.direction)
                                                : latlong_weights(gr, L.direction);
  Image out = read_image(bake + "/emissive.exr");
  for (const auto& [j, wj] : w) {
    const Image ref = read_image(bake + "/" + ref_name(j));
    for (size_t p = 0; p < out.npixels(); ++p)
      for (int c = 0; c < 3; ++c)
        out.data[p * 3 + c] += float(wj * ref.data[p * 3 + c] * L.color[c] * L.intensity);
  }
  return out;
}

class Floor : public ::testing::TestWithParam<const char*> {};

TEST_P(Floor, EqualsIndependentInterpolationOfTheReferences) {
  const std::string spec = GetParam();
  const std::string out = test::temp_dir(std::string("floor-") + spec.substr(0, 3));
  make_out(out, spec);
  const FloorEval f = evaluate_floor(out + "/tiles", "", true);
  EXPECT_EQ(f.spec, spec);
  const std::vector<Light> ls = heldout_lights();
  ASSERT_EQ(f.heldout, (std::vector<size_t>{0, 1, 3, 4}));  // the point light (2) left out
  ASSERT_EQ(f.images.size(), 4u);
  const LightGrid gr = make_grid(spec);
  const Image pts = read_image(out + "/bake/points.exr");
  double s_srgb = 0;
  for (size_t k = 0; k < f.heldout.size(); ++k) {
    const Image ind = independent_floor(out + "/bake", gr, ls[f.heldout[k]]);
    double worst = 0;
    for (size_t q = 0; q < ind.data.size(); ++q)
      worst = std::max(worst, double(std::abs(ind.data[q] - f.images[k].data[q])) /
                                  (1.0 + std::abs(ind.data[q])));
    // Same half samples on both sides: only float rounding (half precision would be 1e-3).
    EXPECT_LT(worst, 1e-5) << spec << " light " << f.heldout[k];
    const Image truth = read_image(out + "/bake/" + heldout_name(f.heldout[k]));
    const CompareStats s = compare_images(ind, truth, hit_mask(pts, ""));
    EXPECT_NEAR(f.stats[k].srgb_psnr, s.srgb_psnr, 1e-3);
    EXPECT_NEAR(f.stats[k].rel_rmse, s.rel_rmse, 1e-5);
    // A smooth function: the interpolation is close (not below the hemisphere's horizon).
    if (ls[f.heldout[k]].direction.z > 0 || !gr.hemisphere()) {
      EXPECT_GT(s.srgb_psnr, 20.0) << spec << " light " << f.heldout[k];
    }
    s_srgb += s.srgb_psnr;
  }
  EXPECT_NEAR(f.srgb_psnr, s_srgb / 4, 1e-3);
  EXPECT_EQ(f.black_lights, 0);
  // JSON carries the same figures.
  const auto j = floor_to_json(f);
  EXPECT_EQ(j["spec"], spec);
  EXPECT_NEAR(j["mean"]["srgb_psnr"].get<double>(), f.srgb_psnr, 1e-12);
  EXPECT_EQ(j["lights"].size(), 4u);
}

INSTANTIATE_TEST_SUITE_P(Grids, Floor,
                         ::testing::Values("latlong:4x8", "fibonacci:24", "hemi-latlong:3x8"));

TEST(FloorBad, TilesOfAnotherBakeRefused) {
  const std::string out = test::temp_dir("floor-bad");
  make_out(out, "latlong:2x4");
  test::write_synthetic_bake(out + "/other", kW, kH, "latlong:2x4", test::exact_half_value,
                             "other");
  try {
    evaluate_floor(out + "/tiles", out + "/other");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
    EXPECT_NE(std::string(e.what()).find("bake"), std::string::npos) << e.what();
  }
  Light p;
  p.type = LightType::Point;
  EXPECT_THROW(relight_floor(TileStoreReader(out + "/tiles"), {p}), Error);
}

// ---- the floor without a tile store: a replay of a real bake -------------------------------

// A small real scene (scene.gltf + scene.bin in `dir`): a grey ground quad (y = 0, 10 m) and a
// unit cube on it that casts shadows, one dielectric material (metallic 0).
std::string write_scene(const std::string& dir) {
  fs::create_directories(dir);
  std::vector<float> pos, nrm;
  std::vector<uint16_t> idx;
  auto quad = [&](glm::vec3 o, glm::vec3 eu, glm::vec3 ev) {
    const glm::vec3 n = glm::normalize(glm::cross(eu, ev));
    const uint16_t b = uint16_t(pos.size() / 3);
    for (glm::vec3 p : {o, o + eu, o + eu + ev, o + ev}) {
      pos.insert(pos.end(), {p.x, p.y, p.z});
      nrm.insert(nrm.end(), {n.x, n.y, n.z});
    }
    idx.insert(idx.end(),
               {b, uint16_t(b + 1), uint16_t(b + 2), b, uint16_t(b + 2), uint16_t(b + 3)});
  };
  quad({-5, 0, 5}, {10, 0, 0}, {0, 0, -10});            // ground, facing +y
  const glm::vec3 c(-0.5f, 0.0f, -1.7f);                // the cube's min corner
  quad(c + glm::vec3(0, 0, 1), {1, 0, 0}, {0, 1, 0});   // +z
  quad(c + glm::vec3(1, 0, 0), {-1, 0, 0}, {0, 1, 0});  // -z
  quad(c + glm::vec3(1, 0, 1), {0, 0, -1}, {0, 1, 0});  // +x
  quad(c, {0, 0, 1}, {0, 1, 0});                        // -x
  quad(c + glm::vec3(0, 1, 1), {1, 0, 0}, {0, 0, -1});  // +y
  const size_t nv = pos.size() / 3;
  std::string bin(reinterpret_cast<const char*>(pos.data()), pos.size() * 4);
  bin.append(reinterpret_cast<const char*>(nrm.data()), nrm.size() * 4);
  bin.append(reinterpret_cast<const char*>(idx.data()), idx.size() * 2);
  std::ofstream(dir + "/scene.bin", std::ios::binary) << bin;
  const nlohmann::ordered_json g = {
      {"asset", {{"version", "2.0"}}},
      {"buffers", {{{"byteLength", bin.size()}, {"uri", "scene.bin"}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", nv * 12}},
        {{"buffer", 0}, {"byteOffset", nv * 12}, {"byteLength", nv * 12}},
        {{"buffer", 0}, {"byteOffset", nv * 24}, {"byteLength", idx.size() * 2}}}},
      {"accessors",
       {{{"bufferView", 0},
         {"componentType", 5126},
         {"count", nv},
         {"type", "VEC3"},
         {"min", {-5, 0, -5}},
         {"max", {5, 1, 5}}},
        {{"bufferView", 1}, {"componentType", 5126}, {"count", nv}, {"type", "VEC3"}},
        {{"bufferView", 2}, {"componentType", 5123}, {"count", idx.size()}, {"type", "SCALAR"}}}},
      {"materials",
       {{{"name", "grey"},
         {"pbrMetallicRoughness",
          {{"baseColorFactor", {0.7, 0.6, 0.5, 1.0}},
           {"metallicFactor", 0.0},
           {"roughnessFactor", 0.8}}}}}},
      {"meshes",
       {{{"primitives",
          {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}}, {"indices", 2}, {"material", 0}}}}}}},
      {"nodes", {{{"mesh", 0}}}},
      {"scenes", {{{"nodes", {0}}}}},
      {"scene", 0}};
  std::ofstream(dir + "/scene.gltf") << g.dump(1);
  return dir + "/scene.gltf";
}

// Bakes `scene` into dir/bake at 48x16 (cylindrical) on latlong:4x8 with one diffuse bounce
// and the test's held-out lights; with refs and a fused tile store in dir/tiles when `tiles`,
// else as a dense grid is baked (no refs, no tiles).
void bake_real(const std::string& scene, const std::string& dir, bool tiles, int bounces = 1) {
  fs::create_directories(dir);
  std::ofstream(dir + "/lights.json") << lights_to_json(heldout_lights()).dump();
  BakeOptions o;
  o.pano.mapping = Mapping::Cylindrical;
  o.pano.width = 48;
  o.pano.height = 16;
  o.grid = "latlong:4x8";
  o.eye = glm::dvec3(0.1, 1.0, 1.4);
  o.lights = {dir + "/lights.json"};
  o.gi.bounces = bounces;
  o.gi.cache_points = 512;
  o.gi.cache_rays = 16;
  o.gi.gather_rays = 32;
  o.write_ref = tiles;
  if (tiles) {
    o.tiles_dir = dir + "/tiles";
    o.tile_w = o.tile_h = 8;
  }
  Progress p;
  bake(scene, dir + "/bake", o, "test_floor", p, nullptr);
}

bool same_bytes(const Image& a, const Image& b) {
  return a.width == b.width && a.height == b.height && a.data.size() == b.data.size() &&
         std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(float)) == 0;
}

// The replayed floor (grid lights rendered again, rounded to half) is the tile-store floor to
// the bit: the same half samples summed by the same code; and a --no-ref bake of the same
// scene and settings (no ref/, no tiles: the dense grids' case) gives the same floor, at any
// thread count.
TEST(FloorReplay, EqualsTheTileStoreFloorToTheBit) {
  const std::string dir = test::temp_dir("floor-replay");
  const std::string scene = write_scene(dir + "/scene");
  bake_real(scene, dir + "/a", true);
  bake_real(scene, dir + "/b", false);
  ASSERT_TRUE(fs::exists(dir + "/a/tiles/tiles.json"));
  ASSERT_FALSE(fs::exists(dir + "/b/bake/ref"));
  EXPECT_FALSE(read_manifest(dir + "/b/bake").has_ref);
  const FloorEval t = evaluate_floor(dir + "/a/tiles", dir + "/a/bake", true);
  const FloorEval r = evaluate_floor_replay(dir + "/a/bake", true);
  set_threads(1);
  const FloorEval n = evaluate_floor_replay(dir + "/b/bake", true);
  set_threads(0);
  EXPECT_EQ(t.source, "tiles");
  EXPECT_EQ(r.source, "replay");
  EXPECT_TRUE(r.tiles_dir.empty());
  ASSERT_EQ(t.heldout, (std::vector<size_t>{0, 1, 3, 4}));
  for (const FloorEval* f : {&r, &n}) {
    EXPECT_EQ(f->spec, "latlong:4x8");
    EXPECT_EQ(f->grid_lights, 32u);
    ASSERT_EQ(f->heldout, t.heldout);
    ASSERT_EQ(f->images.size(), t.images.size());
    for (size_t k = 0; k < t.images.size(); ++k) {
      EXPECT_TRUE(same_bytes(f->images[k], t.images[k])) << f->bake_dir << " light " << k;
      EXPECT_EQ(f->stats[k].srgb_psnr, t.stats[k].srgb_psnr);
      EXPECT_EQ(f->stats[k].rel_rmse, t.stats[k].rel_rmse);
    }
    EXPECT_EQ(f->srgb_psnr, t.srgb_psnr);
    EXPECT_EQ(f->psnr, t.psnr);
    EXPECT_EQ(f->ssim, t.ssim);
    EXPECT_EQ(f->black_lights, t.black_lights);
  }
  // Something was lit and the floor is near its truth (a smooth scene, a coarse grid).
  EXPECT_TRUE(std::isfinite(t.srgb_psnr));
  EXPECT_GT(t.srgb_psnr, 10.0);
  const auto j = floor_to_json(r);
  EXPECT_EQ(j["source"], "replay");
  EXPECT_TRUE(j["tiles"].is_null());
  EXPECT_EQ(floor_to_json(t)["source"], "tiles");
}

// A replay needs the bake's scene as it was: changed or missing is Error BadInput naming the
// manifest; a bake without held-out directional lights is an empty floor without the scene.
TEST(FloorReplay, SceneChangedOrMissingRefused) {
  const std::string dir = test::temp_dir("floor-replay-bad");
  const std::string scene = write_scene(dir + "/scene");
  bake_real(scene, dir + "/b", false, 0);
  EXPECT_EQ(evaluate_floor_replay(dir + "/b/bake").heldout.size(), 4u);
  auto refused = [&](const std::string& why, const std::string& says) {
    try {
      evaluate_floor_replay(dir + "/b/bake");
      ADD_FAILURE() << why << ": no error";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), Exit::BadInput) << why << ": " << e.what();
      EXPECT_NE(e.file().find("manifest.json"), std::string::npos) << e.file();
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  {
    auto g = read_json_file(scene);
    g["asset"]["generator"] = "edited";
    std::ofstream(scene) << g.dump(1);
  }
  refused("scene changed", "has changed since the bake");
  fs::remove(scene);
  refused("scene missing", "not found");
  // No held-out directional lights: nothing to replay.
  nlohmann::ordered_json hj = read_json_file(dir + "/b/bake/heldout/heldout.json");
  nlohmann::ordered_json only_point = nlohmann::ordered_json::array();
  for (const auto& l : hj["lights"])
    if (l["type"] == "point") only_point.push_back(l);
  hj["lights"] = only_point;
  write_json_file(dir + "/b/bake/heldout/heldout.json", hj);
  const FloorEval e = evaluate_floor_replay(dir + "/b/bake");
  EXPECT_TRUE(e.heldout.empty());
  EXPECT_TRUE(e.stats.empty());
}

// pano-report's library: report.json "floor" per grid (the main grid and a swept grid) with
// the figures evaluate_floor gives, and the verdict (no fits here: no methods).
TEST(FloorReport, ReportJsonCarriesEveryGridsFloor) {
  const std::string out = test::temp_dir("floor-report");
  make_out(out, "latlong:4x8");
  make_out(out + "/sweep/grid-fibonacci-24", "fibonacci:24");
  ReportOptions o;
  o.outs = {out};
  o.out_dir = out + "/report";
  const auto rj = build_report(o, "test_floor");
  const auto& fl = rj["scenes"][0]["floor"];
  ASSERT_EQ(fl.size(), 2u) << rj["scenes"][0]["notes"].dump();
  const FloorEval a = evaluate_floor(out + "/tiles"),
                  b = evaluate_floor(out + "/sweep/grid-fibonacci-24/tiles");
  EXPECT_EQ(fl[0]["spec"], "latlong:4x8");
  EXPECT_EQ(fl[0]["scope"], "main");
  EXPECT_EQ(fl[1]["spec"], "fibonacci:24");
  EXPECT_EQ(fl[1]["scope"], "sweep/grid-fibonacci-24");
  for (const char* k : {"srgb_psnr", "psnr", "rel_rmse", "rmse", "ssim"}) {
    EXPECT_TRUE(fl[0]["mean"][k].is_number()) << k;
    EXPECT_TRUE(fl[0]["lights"][0].contains(k)) << k;
  }
  EXPECT_DOUBLE_EQ(fl[0]["mean"]["srgb_psnr"].get<double>(), a.srgb_psnr);
  EXPECT_DOUBLE_EQ(fl[0]["mean"]["rel_rmse"].get<double>(), a.rel_rmse);
  EXPECT_DOUBLE_EQ(fl[1]["mean"]["srgb_psnr"].get<double>(), b.srgb_psnr);
  EXPECT_DOUBLE_EQ(fl[1]["mean"]["psnr"].get<double>(), b.psnr);
  const auto& lim = rj["scenes"][0]["floor_limit"];
  EXPECT_EQ(lim["grid"], "latlong:4x8");
  EXPECT_TRUE(lim["methods"].empty());
  EXPECT_TRUE(lim["floor_meets_budget"].is_boolean());
  const std::string html = read_file(out + "/report/index.html");
  EXPECT_NE(html.find("The grid's floor"), std::string::npos);
}

// pano-report compares models of every basis: a synthetic OUT with an SH fit and u8 pack
// (OUT/fit, OUT/pack) and a CPCA fit and u8 pack (sweep folders whose names say nothing: the
// report reads fit.json / pack.json) yields both in report.json "comparison", the
// recommendation picks the smaller one of those meeting the budget (or the better one when
// only it does; when none does, the best within the main SH pack's bytes, saying so), and the
// rate-distortion chart carries the floor's line.
TEST(FloorReport, ComparesShAndCpcaModels) {
  const std::string out = test::temp_dir("floor-compare");
  make_out(out, "latlong:4x8");
  FitOptions fo;
  fo.k = 9;
  fit_tile_store(out + "/tiles", out + "/fit", fo, "test_floor", [](const std::string&) {});
  pack_shmaps(out + "/fit", out + "/pack", PackOptions{}, "test_floor");
  CpcaOptions co;
  co.clusters = 2;
  co.terms = 2;
  co.reduce = 8;
  fit_cpca(out + "/tiles", out + "/sweep/fit-other", co, "test_floor");
  pack_cpca(out + "/sweep/fit-other", out + "/sweep/pack-other", PackFormat::U8, 9, "test_floor");

  auto report = [&](double budget) {
    ReportOptions o;
    o.outs = {out};
    o.out_dir = out + "/report";
    o.budget = budget;
    o.fps_seconds = 0.01;
    return build_report(o, "test_floor")["scenes"][0];
  };
  const auto s0 = report(30);
  const auto& models = s0["comparison"]["models"];
  ASSERT_EQ(models.size(), 4u) << s0["notes"].dump();
  struct M {
    std::string folder, basis, kind;
    uint64_t bytes;
    double value;
  };
  std::vector<M> packs;
  bool sh = false, cpca = false;
  for (const auto& m : models) {
    sh |= m["basis"] == "sh";
    cpca |= m["basis"] == "cpca";
    EXPECT_TRUE(m["srgb_psnr_directional_mean_db"].is_number()) << m.dump();
    EXPECT_TRUE(m["psnr_point_mean_db"].is_number()) << m.dump();
    EXPECT_TRUE(m["cpu_fps"].is_number()) << m.dump();
    EXPECT_GT(m["bytes"].get<uint64_t>(), 0u);
    if (m["kind"] == "pack")
      packs.push_back({m["folder"], m["basis"], m["kind"], m["bytes"], m["value"]});
  }
  EXPECT_TRUE(sh && cpca) << models.dump();
  ASSERT_EQ(packs.size(), 2u);
  EXPECT_NE(packs[0].basis, packs[1].basis);
  EXPECT_NE(packs[0].value, packs[1].value);
  const M& small = packs[0].bytes < packs[1].bytes ? packs[0] : packs[1];
  const M& large = packs[0].bytes < packs[1].bytes ? packs[1] : packs[0];
  const M& good = packs[0].value > packs[1].value ? packs[0] : packs[1];
  const M& worse = packs[0].value > packs[1].value ? packs[1] : packs[0];
  std::printf("synthetic OUT: %s %llu bytes %.2f dB, %s %llu bytes %.2f dB\n",
              packs[0].basis.c_str(), (unsigned long long)packs[0].bytes, packs[0].value,
              packs[1].basis.c_str(), (unsigned long long)packs[1].bytes, packs[1].value);
  {  // both meet it: the smaller
    const auto s = report(worse.value - 1);
    const auto& r = s["recommendation"];
    EXPECT_EQ(r["folder"], small.folder) << r.dump();
    EXPECT_EQ(r["basis"], small.basis);
    EXPECT_EQ(r["bytes"].get<uint64_t>(), small.bytes);
    EXPECT_TRUE(r["meets_budget"].get<bool>());
    EXPECT_TRUE(r["heldout"]["srgb_psnr_directional_mean_db"].is_number());
    EXPECT_FALSE(r["sentence"].get<std::string>().empty());
    // The floor: dotted on the rate-distortion chart, and the best model's verdict.
    const std::string gp = read_file(out + "/report/charts/s0-rate_distortion.gp");
    EXPECT_NE(gp.find("floor latlong:4x8"), std::string::npos) << gp;
    EXPECT_TRUE(s["floor_limit"]["best_model"].is_object()) << s["floor_limit"].dump();
    EXPECT_NE(read_file(out + "/report/index.html").find("-best.png"), std::string::npos);
  }
  {  // only the better one meets it
    const auto s = report((good.value + worse.value) / 2);
    const auto& r = s["recommendation"];
    EXPECT_EQ(r["folder"], good.folder) << r.dump();
    EXPECT_TRUE(r["meets_budget"].get<bool>());
  }
  {  // none meets it: the best within the main SH pack's bytes
    const auto s = report(good.value + 10);
    const auto& r = s["recommendation"];
    EXPECT_FALSE(r["meets_budget"].get<bool>());
    EXPECT_FALSE(r["met"].get<bool>());
    const uint64_t cap = r["reference"]["bytes"];
    const M& want = large.bytes <= cap ? good : small;  // the reference is one of the two
    EXPECT_EQ(r["folder"], want.folder) << r.dump();
    EXPECT_NE(r["sentence"].get<std::string>().find("No model meets the budget"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace pano
