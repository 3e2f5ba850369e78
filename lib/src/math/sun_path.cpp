// A day of sun in a light list (sun_path.hpp).
#include "panorelight/math/sun_path.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>

#include "panorelight/core/error.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/math/sky.hpp"
#include "panorelight/math/sun_position.hpp"

namespace pano {

namespace {

constexpr double kRad = 3.14159265358979323846 / 180.0;
constexpr size_t kMaxTimes = 1000;

double number(const json& l, const char* key, size_t i, const std::string& file) {
  const json& v = l.at(key);
  if (!v.is_number()) throw_input(file, "light {}: sun-path '{}' is not a number", i, key);
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw_input(file, "light {}: sun-path '{}' is not finite", i, key);
  return x;
}

double ranged(const json& l, const char* key, double lo, double hi, size_t i,
              const std::string& file) {
  const double x = number(l, key, i, file);
  if (!(x >= lo && x <= hi))
    throw_input(file, "light {}: sun-path '{}' {} out of range [{}, {}]", i, key, x, lo, hi);
  return x;
}

glm::dvec3 vec3(const json& l, const char* key, size_t i, const std::string& file) {
  const json& v = l.at(key);
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
    throw_input(file, "light {}: sun-path '{}' must be an array of 3 numbers", i, key);
  glm::dvec3 r(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  if (!std::isfinite(r.x + r.y + r.z))
    throw_input(file, "light {}: sun-path '{}' is not finite", i, key);
  return r;
}

// "HH:MM" or "HH:MM:SS" → hours; false when malformed.
bool parse_clock(const std::string& s, double& hours) {
  if (s.size() != 5 && s.size() != 8) return false;
  auto two = [&](size_t at, int& out) {
    if (s[at] < '0' || s[at] > '9' || s[at + 1] < '0' || s[at + 1] > '9') return false;
    out = (s[at] - '0') * 10 + (s[at + 1] - '0');
    return true;
  };
  int h = 0, m = 0, sec = 0;
  if (!two(0, h) || s[2] != ':' || !two(3, m)) return false;
  if (s.size() == 8 && (s[5] != ':' || !two(6, sec))) return false;
  if (m > 59 || sec > 59 || h > 24 || (h == 24 && (m || sec))) return false;
  hours = h + m / 60.0 + sec / 3600.0;
  return true;
}

// Local times of the entry, in hours.
std::vector<double> entry_times(const json& l, size_t i, const std::string& file) {
  const bool has_h = l.contains("hours"), has_t = l.contains("times");
  if (has_h == has_t)
    throw_input(file, "light {}: sun-path needs exactly one of 'hours' or 'times'", i);
  std::vector<double> t;
  if (has_h) {
    const json& h = l["hours"];
    if (!h.is_array() || h.size() != 3 || !h[0].is_number() || !h[1].is_number() ||
        !h[2].is_number())
      throw_input(file, "light {}: sun-path 'hours' must be [start, end, step] (local hours)", i);
    const double a = h[0].get<double>(), b = h[1].get<double>(), s = h[2].get<double>();
    if (!(a >= 0 && b <= 24 && a <= b && s > 0) || !std::isfinite(a + b + s))
      throw_input(file,
                  "light {}: sun-path 'hours' [{}, {}, {}]: need 0 ≤ start ≤ end ≤ 24, step > 0", i,
                  a, b, s);
    const double n = std::floor((b - a) / s + 1e-9);
    if (n + 1 > double(kMaxTimes))
      throw_input(file, "light {}: sun-path 'hours' gives over {} times", i, kMaxTimes);
    for (int k = 0; k <= int(n); ++k) t.push_back(a + k * s);
  } else {
    const json& ts = l["times"];
    if (!ts.is_array() || ts.empty())
      throw_input(file, "light {}: sun-path 'times' must be a non-empty array", i);
    if (ts.size() > kMaxTimes)
      throw_input(file, "light {}: sun-path 'times' lists over {} times", i, kMaxTimes);
    for (size_t k = 0; k < ts.size(); ++k) {
      double h = 0;
      if (ts[k].is_string()) {
        if (!parse_clock(ts[k].get<std::string>(), h))
          throw_input(file, "light {}: sun-path time {} '{}' is not HH:MM or HH:MM:SS", i, k,
                      ts[k].get<std::string>());
      } else if (ts[k].is_number()) {
        h = ts[k].get<double>();
        if (!(h >= 0 && h <= 24))
          throw_input(file, "light {}: sun-path time {} ({}) outside 0..24 hours", i, k, h);
      } else {
        throw_input(file, "light {}: sun-path time {} is neither a string nor a number", i, k);
      }
      t.push_back(h);
    }
  }
  return t;
}

// Local clock text of `hours` rounded to the second: "HH:MM" when it has no seconds.
std::string clock_text(double hours, bool& has_seconds) {
  const long s = std::lround(hours * 3600.0);
  has_seconds = s % 60 != 0;
  return has_seconds ? fmt::format("{:02}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
                     : fmt::format("{:02}:{:02}", s / 3600, (s / 60) % 60);
}

std::string offset_text(double off) {
  const long m = std::lround(std::fabs(off) * 60.0);
  return fmt::format("{}{:02}:{:02}", off < 0 ? '-' : '+', m / 60, m % 60);
}

void expand_one(const json& l, size_t i, const std::string& file, ExpandedLights& out) {
  static const char* keys[] = {"type",       "name",          "latitude", "longitude",
                               "utc_offset", "date",          "hours",    "times",
                               "north",      "min_elevation", "color",    "turbidity",
                               "intensity",  "sky",           "case",     "description"};
  for (auto it = l.begin(); it != l.end(); ++it)
    if (std::none_of(std::begin(keys), std::end(keys),
                     [&](const char* k) { return it.key() == k; }))
      throw_input(file, "light {}: unknown key '{}' for a sun-path", i, it.key());
  for (const char* k : {"latitude", "longitude", "date"})
    if (!l.contains(k)) throw_input(file, "light {}: sun-path needs '{}'", i, k);
  const double lat = ranged(l, "latitude", -90, 90, i, file);
  const double lon = ranged(l, "longitude", -180, 180, i, file);
  const double off = l.contains("utc_offset") ? ranged(l, "utc_offset", -14, 14, i, file) : 0.0;
  CivilDate date;
  if (!l["date"].is_string() || !parse_date(l["date"].get<std::string>(), date))
    throw_input(file, "light {}: sun-path 'date' must be a YYYY-MM-DD date in 1901..2099", i);
  const std::string date_text = l["date"].get<std::string>();
  std::string name = "sun-path";
  if (l.contains("name")) {
    if (!l["name"].is_string() || l["name"].get<std::string>().empty())
      throw_input(file, "light {}: sun-path 'name' must be a non-empty string", i);
    name = l["name"].get<std::string>();
  }
  const double min_el = l.contains("min_elevation") ? number(l, "min_elevation", i, file) : 0.0;
  if (!(min_el >= 0 && min_el < 90))
    throw_input(file, "light {}: sun-path 'min_elevation' {} outside [0, 90)", i, min_el);
  glm::dvec3 north(0, 0, -1);
  if (l.contains("north")) {
    north = vec3(l, "north", i, file);
    north.y = 0;
    if (!(glm::length(north) > 1e-9))
      throw_input(file, "light {}: sun-path 'north' has no horizontal part", i);
  }
  north = glm::normalize(north);
  const glm::dvec3 up(0, 1, 0), east = glm::cross(north, up);
  const double turbidity = l.contains("turbidity") ? number(l, "turbidity", i, file) : 3.0;
  if (!(turbidity >= kSkyTurbidityMin && turbidity <= kSkyTurbidityMax))
    throw_input(file, "light {}: sun-path 'turbidity' {} outside [{}, {}]", i, turbidity,
                kSkyTurbidityMin, kSkyTurbidityMax);
  bool preetham = false;
  glm::dvec3 color(1.0);
  if (l.contains("color")) {
    if (l["color"].is_string()) {
      if (l["color"].get<std::string>() != "preetham")
        throw_input(file, "light {}: sun-path 'color' must be \"preetham\" or [r, g, b]", i);
      preetham = true;
    } else {
      color = vec3(l, "color", i, file);
      if (color.x < 0 || color.y < 0 || color.z < 0)
        throw_input(file, "light {}: sun-path negative 'color'", i);
    }
  }
  const double intensity = l.contains("intensity") ? number(l, "intensity", i, file) : 1.0;
  if (intensity < 0) throw_input(file, "light {}: sun-path 'intensity' must be ≥ 0", i);
  json sky = nullptr;
  if (l.contains("sky")) {
    const json& s = l["sky"];
    if (!s.is_object()) throw_input(file, "light {}: sun-path 'sky' must be an object", i);
    sky = json::object();
    sky["turbidity"] = turbidity;
    for (auto it = s.begin(); it != s.end(); ++it) {
      const std::string& k = it.key();
      if (k != "turbidity" && k != "samples" && k != "intensity" && k != "seed")
        throw_input(file, "light {}: unknown key '{}' in a sun-path's 'sky'", i, k);
      sky[k] = it.value();
    }
  }
  const std::vector<double> times = entry_times(l, i, file);
  size_t kept = 0;
  for (double t : times) {
    // Local t on `date` is UTC t − offset on the same calendar day (julian_date rolls over).
    const SunPosition sp = sun_position(date, t - off, lat, lon);
    if (!(sp.elevation_deg >= min_el)) continue;
    const double a = sp.azimuth_deg * kRad, h = sp.elevation_deg * kRad;
    const glm::dvec3 d =
        std::cos(h) * (std::cos(a) * north + std::sin(a) * east) + std::sin(h) * up;
    glm::dvec3 c = color;
    if (preetham) {
      const glm::dvec3 tau = PreethamSky(d, turbidity, 1.0, file).sun_transmittance();
      const double mx = std::max({tau.x, tau.y, tau.z});
      c = mx > 0 ? tau / mx : glm::dvec3(0.0);
    }
    bool secs = false;
    const std::string clock = clock_text(t, secs);
    const std::string stamp =
        fmt::format("{}T{}{}{}", date_text, clock, secs ? "" : ":00", offset_text(off));
    json e;
    e["name"] = fmt::format("{}-{}", name, clock);
    e["case"] = "sun-path";
    e["sun_path"] = name;
    e["time"] = stamp;
    e["azimuth_deg"] = sp.azimuth_deg;
    e["elevation_deg"] = sp.elevation_deg;
    e["type"] = "directional";
    e["direction"] = {d.x, d.y, d.z};
    e["color"] = {c.x, c.y, c.z};
    e["intensity"] = intensity;
    out.entries.push_back(e);
    out.origin.push_back(i);
    if (!sky.is_null()) {
      json s;
      s["name"] = fmt::format("{}-{}-sky", name, clock);
      s["case"] = "sky";
      s["type"] = "sky";
      s["sun"] = {d.x, d.y, d.z};
      for (auto it = sky.begin(); it != sky.end(); ++it) s[it.key()] = it.value();
      out.entries.push_back(s);
      out.origin.push_back(i);
    }
    ++kept;
  }
  if (kept == 0)
    throw_input(file, "light {}: sun-path '{}' has no sun at or above min_elevation {}° on {}", i,
                name, min_el, date_text);
}

}  // namespace

bool is_sun_path(const json& l) {
  return l.is_object() && l.contains("type") && l["type"].is_string() &&
         l["type"].get<std::string>() == "sun-path";
}

ExpandedLights expand_sun_paths(const json& lights, const std::string& file) {
  ExpandedLights out;
  if (!lights.is_array()) throw_input(file, "expected {{\"lights\": [...]}}");
  for (size_t i = 0; i < lights.size(); ++i) {
    if (is_sun_path(lights[i])) {
      expand_one(lights[i], i, file, out);
    } else {
      out.entries.push_back(lights[i]);
      out.origin.push_back(i);
    }
  }
  return out;
}

}  // namespace pano
