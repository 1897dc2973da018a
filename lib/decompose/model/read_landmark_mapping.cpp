// Reader of eos landmark-mapping files (ibug_to_sfm.txt; docs/sfm_format.md §3).
#include <facerelight/error.h>
#include <facerelight/face_model.h>

#include "model/toml_lite.h"

#include <fstream>
#include <limits>
#include <set>
#include <sstream>

namespace facerelight {

namespace {

constexpr int kMaxLandmark = 68;

bool all_digits(const std::string& s)
{
    if (s.empty() || s.size() > 9) return false;
    for (char c : s)
        if (c < '0' || c > '9') return false;
    return true;
}

int landmark_number(const std::string& text, const std::string& where)
{
    if (!all_digits(text) || std::stoi(text) < 1 || std::stoi(text) > kMaxLandmark)
        throw Error(where + ": '" + text + "' is not an iBUG landmark number (1 to 68)");
    return std::stoi(text);
}

std::vector<int> contour_list(const TomlTable& table, const char* name, const std::string& path)
{
    std::vector<int> out;
    const TomlEntry* e = table.find(name);
    if (!e) return out;
    const std::string where = path + ":" + std::to_string(e->value.line);
    if (e->value.kind != TomlValue::Kind::Array)
        throw Error(where + ": contour_landmarks." + name + " is not an array");
    for (const TomlValue& v : e->value.array) {
        if (v.kind == TomlValue::Kind::Integer)
            out.push_back(landmark_number(std::to_string(v.integer), where));
        else if (v.kind == TomlValue::Kind::String)
            out.push_back(landmark_number(v.string, where));
        else
            throw Error(where + ": contour_landmarks." + name + " holds a nested array");
    }
    return out;
}

}  // namespace

LandmarkMappingFile read_landmark_mapping(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot open file");
    std::ostringstream ss;
    ss << in.rdbuf();
    const std::vector<TomlTable> tables = parse_toml_lite(ss.str(), path);

    LandmarkMappingFile out;
    const TomlTable* mappings = nullptr;
    for (const auto& t : tables) {
        if (t.name == "landmark_mappings") mappings = &t;
        if (t.name == "contour_landmarks") {
            out.contour_right = contour_list(t, "right", path);
            out.contour_left = contour_list(t, "left", path);
        }
    }
    if (!mappings) throw Error(path + ": no [landmark_mappings] table");
    std::set<int> seen;
    for (const TomlEntry& e : mappings->entries) {
        const std::string where = path + ":" + std::to_string(e.value.line);
        const int landmark = landmark_number(e.key, where);
        if (!seen.insert(landmark).second)
            throw Error(where + ": landmark " + std::to_string(landmark) + " is mapped twice");
        std::string target;
        if (e.value.kind == TomlValue::Kind::Integer) {
            if (e.value.integer < 0 || e.value.integer > std::numeric_limits<int>::max())
                throw Error(where + ": landmark " + e.key + " maps to invalid vertex " +
                            std::to_string(e.value.integer));
            target = std::to_string(e.value.integer);
        } else if (e.value.kind == TomlValue::Kind::String && !e.value.string.empty()) {
            target = e.value.string;
        } else {
            throw Error(where + ": landmark " + e.key +
                        " must map to a vertex index or a landmark name");
        }
        out.mappings.emplace_back(landmark, std::move(target));
    }
    if (out.mappings.empty()) throw Error(path + ": [landmark_mappings] is empty");
    return out;
}

}  // namespace facerelight
