// The sun's position (math/sun_position.hpp) and a day of sun in a light list
// (math/sun_path.hpp):
//   - NOAA's formulas against Reda & Andreas 2004's SPA example (zenith 50.11162°, azimuth
//     194.34024°; tolerance 0.02°), and sanity: solar noon due south at the sun's highest,
//     the equinox noon at 90° − latitude, sunrise in the east near elevation 0;
//   - the expansion: directions in the stated frame (north −Z, east +X), names and times,
//     dropped low suns, matching skies, every consumer of light lists seeing the expanded lights;
//   - bad entries refused with Error BadInput naming the file and the entry's index;
//   - the courtyard's committed day (pipeline/courtyard.lights.json): ≥ 24 suns, elevations
//     ≥ 10°, every one more than 1° from every latlong:16x32 ring and azimuth.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <string>

#include "panorelight/core/error.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/math/env_light.hpp"
#include "panorelight/math/lightgrid.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/math/sun_path.hpp"
#include "panorelight/math/sun_position.hpp"
#include "testutil.hpp"

using namespace pano;

namespace {

constexpr double kPi = 3.14159265358979323846;

json parse(const std::string& s) {
  return json::parse(s);
}

std::string expect_refusal(const std::string& list) {
  try {
    parse_lights(parse(list), "day.json");
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
    return e.what();
  }
  ADD_FAILURE() << "accepted: " << list;
  return "";
}

}  // namespace

TEST(SunPosition, MatchesRedaAndreasSpaExample) {
  // 2003-10-17 12:30:30 local at UTC −7 h = 19:30:30 UTC.
  const SunPosition p = sun_position({2003, 10, 17}, 19.0 + 30.5 / 60.0, 39.742476, -105.1786);
  EXPECT_NEAR(p.zenith_deg(), 50.11162, 0.02);
  EXPECT_NEAR(p.azimuth_deg, 194.34024, 0.02);
}

TEST(SunPosition, NoonEquinoxAndSunrise) {
  // March equinox 2026 (20 March): at solar noon on the Greenwich meridian the sun is due south
  // at 90° − latitude (± the day's declination, under 0.5°), and the highest of the day.
  const double lat = 35.0;
  double best_el = -90, best_h = 0, best_az = 0;
  for (double h = 11.0; h <= 13.0; h += 1.0 / 600.0) {
    const SunPosition p = sun_position({2026, 3, 20}, h, lat, 0.0);
    if (p.elevation_deg > best_el) best_el = p.elevation_deg, best_h = h, best_az = p.azimuth_deg;
  }
  EXPECT_NEAR(best_el, 90.0 - lat, 0.5);
  EXPECT_NEAR(best_az, 180.0, 0.5);
  // Solar noon is 12:00 − EoT (EoT on 20 March ≈ −7.5 min).
  EXPECT_NEAR(best_h, 12.0 + 7.5 / 60.0, 2.0 / 60.0);
  // Sunrise at the equinox: near 6:00 solar time, in the east (azimuth ≈ 90°).
  const SunPosition r = sun_position({2026, 3, 20}, 6.0 + 7.5 / 60.0, lat, 0.0);
  EXPECT_NEAR(r.geometric_elevation_deg, 0.0, 0.6);
  EXPECT_NEAR(r.azimuth_deg, 90.0, 1.0);
  // Summer solstice at 35° N: noon elevation 90 − 35 + 23.44.
  double top = -90;
  for (double h = 11.0; h <= 13.0; h += 1.0 / 600.0)
    top = std::max(top, sun_position({2026, 6, 21}, h, lat, 0.0).geometric_elevation_deg);
  EXPECT_NEAR(top, 90.0 - lat + 23.44, 0.05);
}

TEST(SunPosition, DatesAndRefraction) {
  CivilDate d;
  EXPECT_TRUE(parse_date("2024-02-29", d));
  EXPECT_FALSE(parse_date("2023-02-29", d));
  EXPECT_FALSE(parse_date("2026-13-01", d));
  EXPECT_FALSE(parse_date("2026-6-21", d));
  EXPECT_FALSE(parse_date("2100-01-01", d));
  EXPECT_TRUE(parse_date("1901-01-01", d));
  // J2000.0 = 2000-01-01 12:00 UTC = JD 2451545.0 (Meeus).
  EXPECT_DOUBLE_EQ(julian_date({2000, 1, 1}, 12.0), 2451545.0);
  // Refraction: ~34′ at the horizon, none at the zenith, ~1′ at 45°.
  EXPECT_NEAR(refraction_deg(0.0), 1735.0 / 3600.0, 1e-12);
  EXPECT_EQ(refraction_deg(89.0), 0.0);
  EXPECT_NEAR(refraction_deg(45.0) * 60.0, 0.97, 0.02);
}

TEST(SunPath, ExpandsInOrderWithNamesTimesAndTheStatedFrame) {
  const json list = parse(R"({"lights": [
    {"type": "point", "position": [0, 1, 0]},
    {"type": "sun-path", "name": "day", "latitude": 35, "longitude": 135, "utc_offset": 9,
     "date": "2026-06-21", "hours": [4, 20, 2], "min_elevation": 10, "color": "preetham"},
    {"type": "directional", "direction": [0, 1, 0]}]})");
  const ExpandedLights ex = expand_sun_paths(list["lights"], "day.json");
  // 04:00 and 20:00 are night, 06:00 (~13°) and 18:00 (~13°) low but above 10°.
  ASSERT_EQ(ex.entries.size(), 2u + 7u);
  EXPECT_EQ(ex.origin.front(), 0u);
  EXPECT_EQ(ex.origin.back(), 2u);
  EXPECT_EQ(ex.entries[1]["name"], "day-06:00");
  EXPECT_EQ(ex.entries[1]["time"], "2026-06-21T06:00:00+09:00");
  EXPECT_EQ(ex.entries[7]["name"], "day-18:00");
  const std::vector<Light> lights = parse_lights(list, "day.json");
  ASSERT_EQ(lights.size(), 9u);
  for (size_t n = 1; n <= 7; ++n) {
    const json& e = ex.entries[n];
    const double az = e["azimuth_deg"].get<double>() * kPi / 180,
                 el = e["elevation_deg"].get<double>() * kPi / 180;
    EXPECT_GE(e["elevation_deg"].get<double>(), 10.0);
    // north −Z, east +X, up +Y.
    const glm::dvec3 want(std::cos(el) * std::sin(az), std::sin(el), -std::cos(el) * std::cos(az));
    EXPECT_LT(glm::length(lights[n].direction - want), 1e-9) << e.dump();
    // Preetham colour: max channel 1, warmer (less blue) at low sun.
    const glm::dvec3 c = lights[n].color;
    EXPECT_NEAR(std::max({c.x, c.y, c.z}), 1.0, 1e-12);
  }
  EXPECT_LT(lights[1].color.z, lights[4].color.z);  // 06:00 is warmer (less blue) than 12:00
  // Morning in the east (+x), afternoon in the west (−x), noon to the south (+z) at 35° N.
  EXPECT_GT(lights[1].direction.x, 0.5);
  EXPECT_LT(lights[7].direction.x, -0.5);
  EXPECT_GT(lights[4].direction.z, 0.0);
  // With "sky": each sun followed by its Preetham sky toward the same direction.
  const json with_sky = parse(R"({"lights": [
    {"type": "sun-path", "latitude": 35, "longitude": 135, "utc_offset": 9,
     "date": "2026-06-21", "times": ["09:00", "15:30:15"],
     "sky": {"samples": 64, "intensity": 0.0167}}]})");
  const LightList ll = parse_light_list(with_sky, "sky.json");
  ASSERT_EQ(ll.lights.size(), 2u);
  ASSERT_EQ(ll.envs.size(), 2u);
  EXPECT_LT(glm::length(ll.envs[1].sun - ll.lights[1].direction), 1e-9);
  EXPECT_EQ(ll.envs[0].samples, 64);
  EXPECT_EQ(expand_sun_paths(with_sky["lights"], "sky.json").entries.size(), 4u);
}

TEST(SunPath, BadEntriesAreRefusedNamingTheEntry) {
  const std::string pre = R"({"lights": [{"type": "directional", "direction": [0, 1, 0]}, )";
  const std::string base =
      R"("type": "sun-path", "latitude": 35, "longitude": 135, "date": "2026-06-21")";
  struct Case {
    std::string entry, says;
  } cases[] = {
      {R"({"type": "sun-path", "latitude": 95, "longitude": 0, "date": "2026-06-21",
           "hours": [6, 18, 1]})",
       "'latitude' 95 out of range [-90, 90]"},
      {R"({"type": "sun-path", "latitude": 35, "longitude": 200, "date": "2026-06-21",
           "hours": [6, 18, 1]})",
       "'longitude' 200 out of range"},
      {"{" + base + R"(, "date": "2026-02-30", "hours": [6, 18, 1]})", "'date'"},
      {"{" + base + R"(, "hours": [18, 6, 1]})", "'hours' [18, 6, 1]"},
      {"{" + base + R"(, "hours": [6, 18, 0]})", "step > 0"},
      {"{" + base + R"(, "times": []})", "'times' must be a non-empty array"},
      {"{" + base + R"(, "times": ["25:00"]})", "time 0 '25:00' is not HH:MM"},
      {"{" + base + R"(})", "exactly one of 'hours' or 'times'"},
      {"{" + base + R"(, "hours": [6, 18, 1], "times": ["12:00"]})", "exactly one of"},
      {"{" + base + R"(, "utc_offset": 9, "hours": [0, 3, 1]})",
       "no sun at or above min_elevation"},
      {"{" + base + R"(, "hours": [6, 18, 1], "min_elevation": -5})", "'min_elevation' -5"},
      {"{" + base + R"(, "hours": [6, 18, 1], "utc_offset": 20})", "'utc_offset' 20"},
      {"{" + base + R"(, "hours": [6, 18, 1], "north": [0, 1, 0]})", "no horizontal part"},
      {"{" + base + R"(, "hours": [6, 18, 1], "color": "red"})", "\"preetham\" or [r, g, b]"},
      {"{" + base + R"(, "hours": [6, 18, 1], "turbidity": 20})", "'turbidity' 20 outside"},
      {"{" + base + R"(, "hours": [6, 18, 1], "lat": 3})", "unknown key 'lat'"},
      {"{" + base + R"(, "hours": [6, 18, 1], "sky": {"samples": 3}})", "'samples' must be"},
      {R"({"type": "sun-path", "longitude": 0, "date": "2026-06-21", "hours": [6, 18, 1]})",
       "needs 'latitude'"},
  };
  for (const Case& c : cases) {
    const std::string list = pre + c.entry + "]}";
    std::string what;
    try {
      parse_light_list(parse(list), "day.json");
      ADD_FAILURE() << "accepted: " << c.entry;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), Exit::BadInput);
      what = e.what();
    }
    EXPECT_EQ(what.rfind("light 1: ", 0), 0u) << what;
    EXPECT_NE(what.find(c.says), std::string::npos) << c.says << " | " << what;
  }
  // An entry after a sun path keeps its own index in messages.
  const std::string after = pre + "{" + base + R"(, "hours": [6, 18, 1]}, {"type": "spot"}]})";
  EXPECT_EQ(expect_refusal(after).rfind("light 2: ", 0), 0u);
}

TEST(SunPath, CourtyardDayIsOffTheGrid) {
  const std::string file = std::string(PANO_SOURCE_DIR) + "/pipeline/courtyard.lights.json";
  const json list = read_json_file(file);
  const ExpandedLights ex = expand_sun_paths(list["lights"], file);
  const LightGrid g = make_grid("latlong:16x32");
  const double dtheta = kPi / g.n_theta, dphi = 2 * kPi / g.n_phi, tol = kPi / 180.0;
  int frames = 0;
  for (const json& e : ex.entries) {
    if (e.value("case", "") != "sun-path") continue;
    ++frames;
    EXPECT_GE(e["elevation_deg"].get<double>(), 10.0) << e["name"];
    glm::dvec3 d(e["direction"][0].get<double>(), e["direction"][1].get<double>(),
                 e["direction"][2].get<double>());
    d = glm::normalize(d);
    // Grid angles (lightgrid.hpp): θ from +Z, φ = atan2(y, x); rings at (j + ½)Δθ,
    // azimuths at (i + ½)Δφ.
    const double th = std::acos(d.z), ph = std::atan2(d.y, d.x);
    const double rt = std::remainder(th / dtheta - 0.5, 1.0) * dtheta;
    const double rp = std::remainder(ph / dphi - 0.5, 1.0) * dphi;
    EXPECT_GT(std::fabs(rt), tol) << e["name"] << ": θ " << th * 180 / kPi << "° on a ring";
    EXPECT_GT(std::fabs(rp), tol) << e["name"] << ": φ " << ph * 180 / kPi << "° on an azimuth";
    // Nor on a grid direction's neighbourhood: at least 1° from every grid light.
    double nearest = 1e9;
    for (const glm::dvec3& gd : g.dirs)
      nearest = std::min(nearest, std::acos(std::clamp(glm::dot(gd, d), -1.0, 1.0)));
    EXPECT_GT(nearest, tol) << e["name"];
  }
  EXPECT_GE(frames, 24);
}
