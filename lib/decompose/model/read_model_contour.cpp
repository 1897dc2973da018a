// Reader of eos ModelContour JSON files (sfm_model_contours.json; docs/sfm_format.md §5).
#include <facerelight/error.h>
#include <facerelight/face_model.h>

#include "model/json_file.h"

#include <limits>

namespace facerelight {

namespace {

std::vector<int> contour(const nlohmann::json& root, const char* name, const std::string& path)
{
    const auto it = root.find(name);
    if (it == root.end() || !it->is_array()) throw Error(path + ": missing array '" + name + "'");
    std::vector<int> out;
    for (std::size_t i = 0; i < it->size(); ++i)
        out.push_back(json_int((*it)[i], 0, std::numeric_limits<int>::max(), path,
                               std::string(name) + "[" + std::to_string(i) + "]"));
    return out;
}

}  // namespace

ModelContour read_model_contour(const std::string& path)
{
    const nlohmann::json j = read_json_file(path);
    // eos reads the root member by position; a file has exactly one ("model_contour").
    if (!j.is_object() || j.size() != 1 || !j.begin()->is_object())
        throw Error(path + ": expected an object with one member, {\"model_contour\": {…}}");
    const nlohmann::json& root = *j.begin();
    ModelContour c;
    c.right = contour(root, "right_contour", path);
    c.left = contour(root, "left_contour", path);
    return c;
}

}  // namespace facerelight
