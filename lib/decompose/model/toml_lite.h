// A parser for the small subset of TOML (https://toml.io, v1.0) that eos's landmark-mapping
// files use: [table] headers, key = value lines with bare or quoted keys, integers, basic and
// literal strings, arrays of those (spanning lines, trailing comma allowed) and # comments.
// Anything else (floats, booleans, dates, inline tables, dotted keys, arrays of tables) is
// reported as unsupported rather than guessed.
#pragma once

#include <facerelight/export.h>

#include <cstdint>
#include <string>
#include <vector>

namespace facerelight {

struct TomlValue {
    enum class Kind { Integer, String, Array };
    Kind kind = Kind::Integer;
    std::int64_t integer = 0;
    std::string string;
    std::vector<TomlValue> array;
    int line = 0;
};

struct TomlEntry {
    std::string key;
    TomlValue value;
};

struct TomlTable {
    std::string name;  ///< "" for the root table (keys before the first header)
    std::vector<TomlEntry> entries;
    int line = 0;
    FACERELIGHT_API const TomlEntry* find(const std::string& key) const;
};

/// Parses `text`; throws Error "<source>:<line>: <what is wrong>". Returns the root table first,
/// then each [table] in file order. Duplicate tables or keys are errors.
FACERELIGHT_API std::vector<TomlTable> parse_toml_lite(const std::string& text,
                                                       const std::string& source);

}  // namespace facerelight
