// panorelight — a day of sun in a light list: one entry that expands, in order, to directional
// lights (and matching Preetham skies where asked), read wherever light lists are read
// (parse_lights, lights.hpp; parse_light_list, env_light.hpp; the report's tags):
//   {"type": "sun-path", "name": "day", "latitude": 35.0, "longitude": 135.5,
//    "utc_offset": 9, "date": "2026-06-21",
//    "hours": [6, 18, 0.5]            local hours start, end (inclusive), step > 0
//    | "times": ["07:30", "12:05:30"] local times HH:MM[:SS], or as hours [7.5, 12.0917],
//    "north": [0, 0, -1], "min_elevation": 10, "color": "preetham" | [r, g, b],
//    "turbidity": 3, "intensity": 1,
//    "sky": {"turbidity": 3, "samples": 128, "intensity": 0.0167, "seed": 1}}
// Required: latitude ([−90, 90], north positive), longitude ([−180, 180], east positive), date
// (YYYY-MM-DD, 1901..2099) and exactly one of hours or times (local, 0 ≤ t ≤ 24, at most 1000
// times). utc_offset: local − UTC in hours ([−14, 14], default 0).
//
// Frame: glTF's, +Y up, right-handed. `north` is the scene's north, a world direction (default
// glTF −Z), made horizontal (its Y dropped) and unit; east = north × up (for north −Z: +X). A
// sun at azimuth A (clockwise from north, through east) and apparent elevation h
// (sun_position.hpp: NOAA's formulas, refraction included) is the directional light toward
//   cos h (cos A · north + sin A · east) + sin h · up.
// Suns below `min_elevation` (degrees, [0, 90), default 0: the horizon) are dropped (night
// times and low suns in an "hours" range), stated in each kept light's name; an entry that keeps
// none is refused. colour: "preetham" = the Preetham sun's transmittance at the sun's air mass
// and `turbidity` (sky.hpp, PreethamSky::sun_transmittance) divided by its largest channel
// (white at the zenith, warm near the horizon); [r, g, b] as given; default [1, 1, 1].
// `intensity` multiplies either (default 1). "sky" adds, after each sun, a {"type": "sky"} entry
// toward the same direction (env_light.hpp: its keys turbidity, default the entry's, samples,
// intensity, seed).
//
// Each light expands to {"name": "<name>-HH:MM[:SS]", "case": "sun-path", "sun_path": <name>,
// "time": "YYYY-MM-DDTHH:MM:SS±HH:MM" (local), "azimuth_deg", "elevation_deg", "type":
// "directional", "direction", "color", "intensity"} (a sky: "name": "<name>-HH:MM-sky",
// "case": "sky"), so the bake's heldout.json records the directional lights themselves with
// their names and times. Bad values throw Error BadInput naming the file and the entry's index
// in the list: an unknown key, a missing or out-of-range field, a malformed date, an empty or
// reversed "hours", no sun at or above min_elevation.
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace pano {

// The list's "lights" entries with every sun-path expanded (the others as they are), and for
// each the index of the entry it came from in `lights` (for messages).
struct ExpandedLights {
  nlohmann::ordered_json entries = nlohmann::ordered_json::array();
  std::vector<size_t> origin;
};

// `lights`: a list's "lights" array. Throws Error BadInput naming `file` (see above).
ExpandedLights expand_sun_paths(const nlohmann::ordered_json& lights, const std::string& file);

// True for a {"type": "sun-path"} entry.
bool is_sun_path(const nlohmann::ordered_json& entry);

}  // namespace pano
