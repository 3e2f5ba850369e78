// A glTF camera node's rotation orients the panorama (panorama.hpp "Orientation"): the centre
// column looks down the camera's −Z, project() inverts direction() under any rotation, a bake
// from a camera yawed by a multiple of the pixel angle is the world-aligned bake with its
// columns shifted, the manifest round-trips the rotation (an old manifest reads as the
// identity), and degenerate or mirrored camera transforms are refused.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "panorelight/bake/bake.hpp"
#include "panorelight/bake/manifest.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/lightgrid.hpp"
#include "panorelight/math/panorama.hpp"
#include "panorelight/scene/scene.hpp"
#include "testutil.hpp"

using namespace pano;
using namespace pano::test;
namespace fs = std::filesystem;

namespace {

const double kHalf = std::sqrt(0.5);
// Quaternion (x, y, z, w) of +90° about +Y: the camera's −Z looks down world −X.
const json kYaw90 = {0, kHalf, 0, kHalf};
const glm::dvec3 kEye(0.3, 1.2, -0.5);

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < in.size(); i += 3) {
    uint32_t v = uint32_t(uint8_t(in[i])) << 16;
    if (i + 1 < in.size()) v |= uint32_t(uint8_t(in[i + 1])) << 8;
    if (i + 2 < in.size()) v |= uint32_t(uint8_t(in[i + 2]));
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
    out += i + 2 < in.size() ? t[v & 63] : '=';
  }
  return out;
}

// A closed room x ∈ [−3, 2], y ∈ [0, 3], z ∈ [−4, 1.5] (not square, so a wrong yaw shows),
// and, unless `camera` is null, node 1: camera 'viewpoint' at kEye with the given node fields.
std::string write_room(const std::string& dir, const json& camera) {
  const float x0 = -3, x1 = 2, y0 = 0, y1 = 3, z0 = -4, z1 = 1.5f;
  const float c[8][3] = {{x0, y0, z0}, {x1, y0, z0}, {x1, y1, z0}, {x0, y1, z0},
                         {x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}};
  const uint16_t quads[6][4] = {{0, 1, 2, 3}, {5, 4, 7, 6}, {4, 0, 3, 7},
                                {1, 5, 6, 2}, {4, 5, 1, 0}, {3, 2, 6, 7}};
  std::string b;
  for (const auto& q : quads)  // 4 own vertices per face (flat generated normals)
    for (uint16_t i : q) b.append(reinterpret_cast<const char*>(c[i]), 12);
  const size_t pos_bytes = b.size();
  for (uint16_t f = 0; f < 6; ++f)
    for (uint16_t i : {0, 1, 2, 0, 2, 3}) {
      uint16_t k = uint16_t(4 * f + i);
      b.append(reinterpret_cast<const char*>(&k), 2);
    }
  json j = {
      {"asset", {{"version", "2.0"}}},
      {"accessors",
       {{{"bufferView", 0},
         {"componentType", 5126},
         {"count", 24},
         {"type", "VEC3"},
         {"min", {x0, y0, z0}},
         {"max", {x1, y1, z1}}},
        {{"bufferView", 1}, {"componentType", 5123}, {"count", 36}, {"type", "SCALAR"}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteLength", pos_bytes}},
        {{"buffer", 0}, {"byteOffset", pos_bytes}, {"byteLength", b.size() - pos_bytes}}}},
      {"buffers",
       {{{"byteLength", b.size()}, {"uri", "data:application/octet-stream;base64," + base64(b)}}}},
      {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
      {"cameras", {{{"type", "perspective"}, {"perspective", {{"yfov", 1}, {"znear", 0.01}}}}}}};
  json nodes = json::array({{{"mesh", 0}}});
  if (!camera.is_null()) {
    json n = camera;
    n["name"] = "viewpoint";
    n["camera"] = 0;
    n["translation"] = {kEye.x, kEye.y, kEye.z};
    nodes.push_back(n);
  }
  j["nodes"] = nodes;
  j["scenes"] = {{{"nodes", camera.is_null() ? json{0} : json{0, 1}}}};
  j["scene"] = 0;
  fs::create_directories(dir);
  const std::string p = dir + "/room.gltf";
  std::ofstream(p) << j.dump(1);
  return p;
}

glm::dmat3 yaw90() {
  return glm::dmat3(glm::dvec3(0, 0, -1), glm::dvec3(0, 1, 0), glm::dvec3(1, 0, 0));
}

double max_diff(const glm::dmat3& a, const glm::dmat3& b) {
  double d = 0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) d = std::max(d, std::abs(a[c][r] - b[c][r]));
  return d;
}

void expect_near(const glm::dvec3& a, const glm::dvec3& b, double tol) {
  EXPECT_LT(glm::length(a - b), tol)
      << a.x << "," << a.y << "," << a.z << " vs " << b.x << "," << b.y << "," << b.z;
}

// Runs f, expecting Error with `code` whose message contains `what`.
template <class F>
void expect_error(F f, Exit code, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << "no error (expected '" << what << "')";
  } catch (const Error& e) {
    EXPECT_EQ(int(e.code()), int(code)) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(PanoramaOrientation, CameraRotationIsReadFromTheNode) {
  const std::string dir = temp_dir("orient-scene");
  Scene s = load_scene(write_room(dir, {{"rotation", kYaw90}}));
  ASSERT_EQ(s.cameras.size(), 1u);
  EXPECT_EQ(s.cameras[0].position, kEye);
  EXPECT_LT(max_diff(s.cameras[0].orientation, yaw90()), 1e-15);
  // Scale is removed (uniform or not), the rotation kept.
  Scene sc = load_scene(write_room(dir, {{"rotation", kYaw90}, {"scale", {2, 0.5, 3}}}));
  EXPECT_LT(max_diff(sc.cameras[0].orientation, yaw90()), 1e-15);
  EXPECT_EQ(rotation_problem(sc.cameras[0].orientation), "");
  // No rotation: exactly the identity (world-aligned, the panorama as before).
  Scene si = load_scene(write_room(dir, json::object()));
  EXPECT_EQ(si.cameras[0].orientation, glm::dmat3(1.0));
}

TEST(PanoramaOrientation, CentreColumnLooksDownTheCameraMinusZ) {
  const std::string dir = temp_dir("orient-centre");
  Scene s = load_scene(write_room(dir, {{"rotation", kYaw90}}));
  const glm::dmat3 R = s.cameras.at(0).orientation;
  for (Mapping m : {Mapping::Equirect, Mapping::Cylindrical}) {
    PanoramaSpec spec{m, 64, m == Mapping::Equirect ? 32 : 16, R};
    expect_near(spec.direction(32, spec.height / 2.0), R * glm::dvec3(0, 0, -1), 1e-15);
    expect_near(spec.direction(32, spec.height / 2.0), glm::dvec3(-1, 0, 0), 1e-15);
    // Right of centre (φ = +90°) is the camera's +X (world −Z), its up the camera's +Y.
    expect_near(spec.direction(48, spec.height / 2.0), glm::dvec3(0, 0, -1), 1e-15);
    if (m == Mapping::Equirect) expect_near(spec.direction(32, 0), glm::dvec3(0, 1, 0), 1e-15);
    // The world-aligned panorama is the identity and keeps its exact bits.
    PanoramaSpec w{m, 64, spec.height};
    EXPECT_FALSE(w.oriented());
    for (int y = 0; y < w.height; ++y)
      for (int x = 0; x < w.width; ++x)
        EXPECT_EQ(w.pixel_direction(x, y), w.local_direction(x + 0.5, y + 0.5));
  }
}

TEST(PanoramaOrientation, ProjectInvertsDirectionUnderARotation) {
  const glm::dmat3 R = glm::mat3_cast(glm::normalize(glm::dquat(0.8, 0.3, -0.5, 0.2)));
  ASSERT_EQ(rotation_problem(R), "");
  for (Mapping m : {Mapping::Equirect, Mapping::Cylindrical}) {
    PanoramaSpec spec{m, 96, m == Mapping::Equirect ? 48 : 24, R};
    ASSERT_TRUE(spec.oriented());
    for (double v = 0.7; v < spec.height; v += 2.9)
      for (double u = 0.3; u < spec.width; u += 3.7) {
        const glm::dvec3 d = spec.direction(u, v);
        EXPECT_NEAR(glm::length(d), 1.0, 1e-12);
        expect_near(d, R * spec.local_direction(u, v), 1e-15);
        auto uv = spec.project(3.0 * d);
        ASSERT_TRUE(uv) << u << "," << v;
        EXPECT_NEAR(uv->x, u, 1e-9);
        EXPECT_NEAR(uv->y, v, 1e-9);
        auto local = spec.project_local(glm::transpose(R) * d);
        ASSERT_TRUE(local);
        EXPECT_NEAR(local->x, u, 1e-9);
      }
  }
}

TEST(PanoramaOrientation, RotationProblem) {
  EXPECT_EQ(rotation_problem(glm::dmat3(1.0)), "");
  EXPECT_NE(rotation_problem(glm::dmat3(2.0)).find("orthonormal"), std::string::npos);
  EXPECT_NE(rotation_problem(glm::dmat3(-1.0)).find("reflection"), std::string::npos);
  glm::dmat3 nan(1.0);
  nan[1][2] = std::nan("");
  EXPECT_EQ(rotation_problem(nan), "not finite");
}

// A camera yawed by +90° (a quarter turn, 16 of 64 columns): φ_world = φ_camera − 90°, so
// column x of the camera-oriented bake is column x − W/4 of the world-aligned one.
TEST(BakeOrientation, YawedCameraBakeIsTheWorldBakeShifted) {
  const std::string dir = temp_dir("orient-bake");
  const std::string scene = write_room(dir, {{"rotation", kYaw90}});
  for (const char* mapping : {"cylindrical", "equirect"}) {
    const std::string size = std::string(mapping) == "equirect" ? "64x32" : "64x16";
    const std::string cam = dir + "/" + mapping + "-cam", world = dir + "/" + mapping + "-world",
                      eye = dir + "/" + mapping + "-eye", eyecam = dir + "/" + mapping + "-eyecam";
    const std::vector<std::string> common = {"--mapping", mapping,       "--size",   size,
                                             "--grid",    "latlong:2x4", "--no-ref", "-q"};
    auto bake = [&](const std::string& out, std::vector<std::string> extra) {
      std::vector<std::string> args = {scene, "-o", out};
      args.insert(args.end(), common.begin(), common.end());
      args.insert(args.end(), extra.begin(), extra.end());
      return exited_ok(run_tool("pano-bake", args), "pano-bake " + out);
    };
    const std::string e = fmt::format("{},{},{}", kEye.x, kEye.y, kEye.z);
    ASSERT_TRUE(bake(cam, {}));  // the default: the camera's axes
    ASSERT_TRUE(bake(world, {"--orient", "world"}));
    ASSERT_TRUE(bake(eye, {"--eye", e}));  // --eye keeps world axes
    ASSERT_TRUE(bake(eyecam, {"--eye", e, "--orient", "camera"}));

    BakeManifest mc = read_manifest(cam), mw = read_manifest(world), me = read_manifest(eye),
                 mec = read_manifest(eyecam);
    EXPECT_LT(max_diff(mc.pano.orientation, yaw90()), 1e-15);
    EXPECT_EQ(mc.orientation_camera, "viewpoint");
    EXPECT_EQ(mw.pano.orientation, glm::dmat3(1.0));
    EXPECT_EQ(mw.orientation_camera, "");
    EXPECT_EQ(me.pano.orientation, glm::dmat3(1.0));
    EXPECT_EQ(mec.pano.orientation, mc.pano.orientation);
    EXPECT_EQ(mec.orientation_camera, "viewpoint");
    EXPECT_NE(mc.bake_hash, mw.bake_hash);  // downstream artifacts tell them apart

    Image pc = read_image(cam + "/points.exr"), pw = read_image(world + "/points.exr"),
          pe = read_image(eye + "/points.exr"), pec = read_image(eyecam + "/points.exr");
    // The EXRs carry the rotation.
    ASSERT_TRUE(pc.meta.contains("orientation")) << pc.meta.dump();
    EXPECT_EQ(orientation_from_json(pc.meta["orientation"], "points.exr"), mc.pano.orientation);
    EXPECT_EQ(orientation_from_json(pw.meta["orientation"], "points.exr"), glm::dmat3(1.0));
    EXPECT_EQ(pe.data, pw.data);   // same eye, same axes: the same values
    EXPECT_EQ(pec.data, pc.data);  // same eye, the camera's axes
    const int W = pc.width, H = pc.height, nc = pc.nch();
    ASSERT_EQ(pw.width, W);
    const int a = pc.channel_index("A");
    ASSERT_GE(a, 0);
    double worst = 0;
    int hits = 0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const float* p = pc.px(x, y);
        const float* q = pw.px((x - W / 4 + W) % W, y);
        ASSERT_EQ(p[a], q[a]) << x << "," << y;
        hits += p[a] > 0;
        for (int c = 0; c < nc; ++c) worst = std::max(worst, double(std::abs(p[c] - q[c])));
      }
    EXPECT_EQ(hits, W * H) << "the room is closed";
    EXPECT_LT(worst, 1e-4) << mapping;
    // A wrong rotation would not match: the unshifted columns differ by metres.
    double unshifted = 0;
    for (size_t i = 0; i < pc.data.size(); ++i)
      unshifted = std::max(unshifted, double(std::abs(pc.data[i] - pw.data[i])));
    EXPECT_GT(unshifted, 0.5);
  }
}

TEST(BakeOrientation, OrientOptionErrors) {
  const std::string dir = temp_dir("orient-errors");
  const std::string nocam = write_room(dir + "/nocam", nullptr);
  RunResult r = run_tool("pano-bake", {nocam, "-o", dir + "/o1", "--size", "16x8", "--grid",
                                       "latlong:2x4", "--no-ref", "-q", "--orient", "camera"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("no camera"), std::string::npos) << r.err;
  r = run_tool("pano-bake", {nocam, "-o", dir + "/o2", "--orient", "sideways"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  r = run_tool("pano-bake", {"--help"});
  EXPECT_NE(r.out.find("--orient"), std::string::npos);
  // In the library: an unknown camera name.
  Scene s = load_scene(write_room(dir + "/cam", {{"rotation", kYaw90}}));
  BakeOptions o;
  o.orient = Orient::Camera;
  o.camera = "nosuch";
  std::string used;
  expect_error([&] { resolve_orientation(s, "room.gltf", o, "", used); }, Exit::BadInput,
               "no camera named 'nosuch'");
  o.camera.clear();
  EXPECT_EQ(resolve_orientation(s, "room.gltf", o, "", used), s.cameras[0].orientation);
  EXPECT_EQ(used, "viewpoint");
  o.orient = Orient::Default;
  EXPECT_EQ(resolve_orientation(s, "room.gltf", o, "", used), glm::dmat3(1.0));  // --eye
  EXPECT_EQ(used, "");
}

TEST(BakeOrientation, ManifestRoundTripsTheOrientation) {
  const std::string dir = temp_dir("orient-manifest");
  BakeManifest m;
  m.scene_file = "room.gltf";
  m.scene_hash = "abc";
  m.eye = kEye;
  m.pano = PanoramaSpec{Mapping::Equirect, 64, 32,
                        glm::mat3_cast(glm::normalize(glm::dquat(0.8, 0.3, -0.5, 0.2)))};
  m.orientation_camera = "viewpoint";
  m.grid = make_grid("latlong:2x4");
  m.bake_hash = compute_bake_hash(m);
  fs::create_directories(dir + "/a");
  write_manifest(dir + "/a", m, "test");
  BakeManifest r = read_manifest(dir + "/a");
  EXPECT_EQ(r.pano.orientation, m.pano.orientation);  // exact: JSON doubles round-trip
  EXPECT_EQ(r.orientation_camera, "viewpoint");
  EXPECT_EQ(r.bake_hash, m.bake_hash);

  // The rotation is part of the bake's identity; the identity is not (old hashes stand).
  BakeManifest w = m;
  w.pano.orientation = glm::dmat3(1.0);
  EXPECT_NE(compute_bake_hash(w), m.bake_hash);

  auto write_json = [&](const std::string& sub, const json& j) {
    fs::create_directories(dir + "/" + sub);
    std::ofstream(dir + "/" + sub + "/manifest.json") << j.dump(1);
    return dir + "/" + sub;
  };
  // An old manifest (no orientation) reads as the identity, its hash still valid.
  w.orientation_camera.clear();
  w.bake_hash = compute_bake_hash(w);
  json old = manifest_to_json(w, "test");
  old.erase("orientation");
  old.erase("orientation_camera");
  BakeManifest ro = read_manifest(write_json("old", old));
  EXPECT_EQ(ro.pano.orientation, glm::dmat3(1.0));
  EXPECT_EQ(ro.orientation_camera, "");

  // Tampering: a changed rotation no longer matches bake_hash; a non-rotation is refused.
  json j = manifest_to_json(m, "test");
  j["orientation"] = orientation_to_json(glm::dmat3(1.0));
  expect_error([&] { read_manifest(write_json("tampered", j)); }, Exit::BadInput, "bake_hash");
  j["orientation"] = orientation_to_json(glm::dmat3(2.0));
  expect_error([&] { read_manifest(write_json("scaled", j)); }, Exit::BadInput, "not a rotation");
  j["orientation"] = json::array({1, 0, 0});
  expect_error([&] { read_manifest(write_json("flat", j)); }, Exit::BadInput, "three rows");
}

TEST(SceneOrientation, DegenerateOrMirroredCameraIsRefused) {
  const std::string dir = temp_dir("orient-bad");
  const std::vector<std::pair<json, std::string>> cases = {
      {{{"scale", {1, 0, 1}}}, "degenerate (an axis of zero length)"},
      {{{"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 1, 1e-9, 0, 0, 0, 0, 0, 1}}}, "coplanar"},
      {{{"rotation", kYaw90}, {"scale", {1, 1, -1}}}, "mirrored"},
  };
  for (const auto& [node, what] : cases) {
    json n = node;
    if (n.contains("matrix")) {  // write_room adds a translation; a matrix node cannot have one
      const std::string p = write_room(dir, json::object());
      std::ifstream f(p);
      json g = json::parse(f);
      g["nodes"][1].erase("translation");
      g["nodes"][1]["matrix"] = n["matrix"];
      std::ofstream(p) << g.dump(1);
      expect_error([&] { load_scene(p); }, Exit::BadInput, what);
      expect_error([&] { load_scene(p); }, Exit::BadInput, "node 1 ('viewpoint')");
      continue;
    }
    const std::string p = write_room(dir, n);
    expect_error([&] { load_scene(p); }, Exit::BadInput, what);
    expect_error([&] { load_scene(p); }, Exit::BadInput, "node 1 ('viewpoint')");
  }
}
