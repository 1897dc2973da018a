// Strict reading of a JSON lighting file: every value is checked for type, finiteness and range,
// and every failure is one line naming the file and the JSON path ("$.lights[1].intensity").
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <initializer_list>
#include <string>

namespace facerelight::lighting_detail {

class JsonReader {
public:
    explicit JsonReader(std::string file) : m_file(std::move(file)) {}

    /// Parses `text`; malformed JSON throws "FILE: malformed JSON: at line L, column C: …".
    nlohmann::json parse(const std::string& text) const;

    [[noreturn]] void fail(const std::string& path, const std::string& what) const;

    /// Throws for a key of `object` not in `allowed` (keys starting with '_' are comments).
    void check_keys(const nlohmann::json& object, const std::string& path,
                    std::initializer_list<const char*> allowed) const;
    void expect_object(const nlohmann::json& value, const std::string& path) const;

    std::string string(const nlohmann::json& value, const std::string& path) const;
    /// A finite number in [lo, hi] that fits a float (±infinity for an unbounded side).
    float number(const nlohmann::json& value, const std::string& path, double lo, double hi) const;
    /// A non-finite-free array of exactly `count` numbers in [lo, hi].
    void numbers(const nlohmann::json& value, const std::string& path, float* out, int count,
                 double lo, double hi) const;
    Eigen::Vector3f vec3(const nlohmann::json& value, const std::string& path, double lo,
                         double hi) const;

    const std::string& file() const { return m_file; }

private:
    std::string m_file;
};

/// "$.lights" + "[2]" → "$.lights[2]"; "$" + "intensity" → "$.intensity".
std::string json_key(const std::string& path, const std::string& key);
std::string json_index(const std::string& path, std::size_t index);
/// A short rendering of a JSON value for messages ("-2", "\"spot\"", "an array").
std::string json_brief(const nlohmann::json& value);

}  // namespace facerelight::lighting_detail
