// Reading a JSON file into nlohmann::json with errors as facerelight::Error.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace facerelight {

/// Parses the file; throws Error "<path>: cannot open file" or "<path>: invalid JSON: …".
nlohmann::json read_json_file(const std::string& path);

/// The value of `j` as an int in [lo, hi); throws Error "<path>: <where> …" otherwise.
int json_int(const nlohmann::json& j, long lo, long hi, const std::string& path,
             const std::string& where);

}  // namespace facerelight
