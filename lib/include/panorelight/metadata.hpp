// panorelight — self-describing outputs. Every file a tool writes carries the tool and
// version, its parameters, the conventions below and its inputs' content hashes, as EXR
// header attributes ("pano:*" string attributes, JSON-valued) and in a JSON sidecar or
// manifest. Readers check these and refuse mismatches.
#pragma once
#include <nlohmann/json.hpp>

#include <string>

namespace pano {

using json = nlohmann::ordered_json;

// The conventions of DESIGN.md as one JSON object, stamped into every output.
json conventions_json();

// {"tool": tool, "version": PANO_VERSION}
json provenance_json(const std::string& tool);

// Parses a JSON file; throws Error BadInput naming the file on a parse error, IO if missing.
json read_json_file(const std::string& path);
// Writes JSON (2-space indent, trailing newline) atomically.
void write_json_file(const std::string& path, const json& j);

// Checked accessors: throw Error BadInput "<what>: missing or not a <type>" naming `file`.
const json& require(const json& j, const char* key, const std::string& file);
double require_number(const json& j, const char* key, const std::string& file);
int require_int(const json& j, const char* key, const std::string& file);
std::string require_string(const json& j, const char* key, const std::string& file);

}  // namespace pano
