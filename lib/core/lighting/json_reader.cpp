#include "lighting/json_reader.h"

#include <facerelight/error.h>

#include <cmath>
#include <cstdio>
#include <sstream>

namespace facerelight::lighting_detail {
namespace {

std::string format_number(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

std::string range_text(double lo, double hi)
{
    if (std::isinf(hi)) return ">= " + format_number(lo);
    if (std::isinf(lo)) return "<= " + format_number(hi);
    return "in [" + format_number(lo) + ", " + format_number(hi) + "]";
}

}  // namespace

std::string json_key(const std::string& path, const std::string& key)
{
    return path + "." + key;
}

std::string json_index(const std::string& path, std::size_t index)
{
    return path + "[" + std::to_string(index) + "]";
}

std::string json_brief(const nlohmann::json& value)
{
    switch (value.type()) {
        case nlohmann::json::value_t::object:
            return "an object";
        case nlohmann::json::value_t::array:
            return "an array of " + std::to_string(value.size());
        case nlohmann::json::value_t::null:
            return "null";
        case nlohmann::json::value_t::string: {
            std::string s = value.get<std::string>();
            if (s.size() > 40) s = s.substr(0, 37) + "...";
            return nlohmann::json(s).dump();
        }
        case nlohmann::json::value_t::boolean:
            return value.get<bool>() ? "true" : "false";
        default:
            return format_number(value.get<double>());
    }
}

nlohmann::json JsonReader::parse(const std::string& text) const
{
    try {
        return nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
        // nlohmann prefixes "[json.exception.parse_error.101] parse error at ..."; keep the rest.
        // A number beyond double range (1e999) is out_of_range.406 "number overflow parsing".
        std::string what = e.what();
        if (e.id == 406) what += " (numbers must be finite)";
        const std::size_t at = what.find("] ");
        if (at != std::string::npos) what = what.substr(at + 2);
        for (char& c : what)
            if (c == '\n' || c == '\r') c = ' ';
        throw Error(m_file + ": malformed JSON: " + what);
    }
}

void JsonReader::fail(const std::string& path, const std::string& what) const
{
    throw Error(m_file + ": " + path + ": " + what);
}

void JsonReader::expect_object(const nlohmann::json& value, const std::string& path) const
{
    if (!value.is_object()) fail(path, "expected an object, got " + json_brief(value));
}

void JsonReader::check_keys(const nlohmann::json& object, const std::string& path,
                            std::initializer_list<const char*> allowed) const
{
    for (auto it = object.begin(); it != object.end(); ++it) {
        const std::string& key = it.key();
        if (!key.empty() && key[0] == '_') continue;
        bool known = false;
        for (const char* a : allowed) known = known || key == a;
        if (known) continue;
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(json_key(path, key), "unknown key (allowed here: " + list + ")");
    }
}

std::string JsonReader::string(const nlohmann::json& value, const std::string& path) const
{
    if (!value.is_string()) fail(path, "expected a string, got " + json_brief(value));
    return value.get<std::string>();
}

float JsonReader::number(const nlohmann::json& value, const std::string& path, double lo,
                         double hi) const
{
    if (!value.is_number()) fail(path, "expected a number, got " + json_brief(value));
    const double v = value.get<double>();
    // JSON has no NaN/Infinity literals (and 1e999 is refused by the parser), but a float
    // overflows at 3.4e38: an unbounded value must still be a finite float.
    if (!std::isfinite(v)) fail(path, "expected a finite number, got " + json_brief(value));
    if (v < lo || v > hi)
        fail(path, "expected a number " + range_text(lo, hi) + ", got " + json_brief(value));
    if (!std::isfinite(float(v)))
        fail(path, "expected a finite number (|x| < 3.4e38), got " + json_brief(value));
    return float(v);
}

void JsonReader::numbers(const nlohmann::json& value, const std::string& path, float* out,
                         int count, double lo, double hi) const
{
    if (!value.is_array() || value.size() != std::size_t(count))
        fail(path, "expected an array of " + std::to_string(count) + " numbers, got " +
                       json_brief(value));
    for (int i = 0; i < count; ++i)
        out[i] = number(value[std::size_t(i)], json_index(path, i), lo, hi);
}

Eigen::Vector3f JsonReader::vec3(const nlohmann::json& value, const std::string& path, double lo,
                                 double hi) const
{
    Eigen::Vector3f v;
    numbers(value, path, v.data(), 3, lo, hi);
    return v;
}

}  // namespace facerelight::lighting_detail
