// panorelight — self-describing outputs. Every file a tool writes carries the tool and
// version, its parameters, the conventions below and its inputs' content hashes, as EXR
// header attributes ("pano:*" string attributes, JSON-valued) and in a JSON sidecar or
// manifest. Readers check these and refuse mismatches.
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pano {

using json = nlohmann::ordered_json;

// The conventions of DESIGN.md as one JSON object, stamped into every output.
json conventions_json();

// {"tool": tool, "version": PANO_VERSION}
json provenance_json(const std::string& tool);

// JSON nesting deeper than this many levels (arrays and objects) is refused before parsing:
// nlohmann's parser and destructor, and tinygltf's value parser, recurse once per level, so an
// unbounded depth would end in a stack overflow. Real files nest fewer than 10 levels.
inline constexpr int kMaxJsonDepth = 256;

// Throws Error BadInput naming `file` when `text` nests arrays/objects deeper than
// kMaxJsonDepth (a scan that skips strings and escapes; it does not validate the JSON).
void check_json_depth(std::string_view text, const std::string& file);

// Every JSON text the project reads goes through these: the depth check, then nlohmann's
// parser; any parse error (and out_of_range for numbers like 1e999) is Error BadInput
// naming `file`.
json parse_json(std::string_view text, const std::string& file);
// Parses a JSON file; throws Error BadInput naming the file on a parse error, IO if missing.
json read_json_file(const std::string& path);
// Writes JSON (2-space indent, trailing newline) atomically.
void write_json_file(const std::string& path, const json& j);

// Checked accessors: throw Error BadInput "<what>: missing or not a <type>" naming `file`.
const json& require(const json& j, const char* key, const std::string& file);
double require_number(const json& j, const char* key, const std::string& file);
int require_int(const json& j, const char* key, const std::string& file);
std::string require_string(const json& j, const char* key, const std::string& file);

// Optional fields of a sidecar: absent or null → nullopt (or empty); present with another
// type → Error BadInput "'<key>' is not a <type>" naming `file`.
const json* optional_field(const json& j, const char* key);  // nullptr when absent or null
std::optional<double> optional_number(const json& j, const char* key, const std::string& file);
std::optional<std::string> optional_string(const json& j, const char* key, const std::string& file);
std::optional<uint64_t> optional_count(const json& j, const char* key, const std::string& file);
bool optional_bool(const json& j, const char* key, const std::string& file);  // absent: false
std::vector<double> optional_numbers(const json& j, const char* key, const std::string& file);
const json& optional_object(const json& j, const char* key,
                            const std::string& file);  // {} if absent

}  // namespace pano
