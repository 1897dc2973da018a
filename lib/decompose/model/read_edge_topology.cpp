// Reader of eos EdgeTopology JSON files (sfm_3448_edge_topology.json; docs/sfm_format.md §4).
#include <facerelight/error.h>
#include <facerelight/face_model.h>

#include "model/json_file.h"

#include <limits>

namespace facerelight {

namespace {

// cereal writes std::array<int, 2> as {"value0": a, "value1": b}.
std::array<int, 2> pair(const nlohmann::json& j, const std::string& path, const std::string& where)
{
    if (!j.is_object()) throw Error(path + ": " + where + " is not a {value0, value1} object");
    const auto a = j.find("value0");
    const auto b = j.find("value1");
    if (a == j.end() || b == j.end()) throw Error(path + ": " + where + " lacks value0/value1");
    const long hi = std::numeric_limits<int>::max();
    return {json_int(*a, 0, hi, path, where + ".value0"),
            json_int(*b, 0, hi, path, where + ".value1")};
}

}  // namespace

EdgeTopology read_edge_topology(const std::string& path)
{
    const nlohmann::json j = read_json_file(path);
    const auto root = j.is_object() ? j.find("edge_topology") : j.end();
    if (root == j.end() || !root->is_object())
        throw Error(path + ": expected an object {\"edge_topology\": {…}}");
    const auto faces = root->find("adjacent_faces");
    const auto verts = root->find("adjacent_vertices");
    if (faces == root->end() || !faces->is_array() || verts == root->end() || !verts->is_array())
        throw Error(path + ": edge_topology needs arrays adjacent_faces and adjacent_vertices");
    if (faces->size() != verts->size())
        throw Error(path + ": " + std::to_string(faces->size()) + " adjacent_faces but " +
                    std::to_string(verts->size()) + " adjacent_vertices");
    EdgeTopology e;
    e.adjacent_faces.reserve(faces->size());
    e.adjacent_vertices.reserve(verts->size());
    for (std::size_t i = 0; i < faces->size(); ++i) {
        const std::string at = "edge " + std::to_string(i);
        std::array<int, 2> f = pair((*faces)[i], path, "adjacent_faces of " + at);
        std::array<int, 2> v = pair((*verts)[i], path, "adjacent_vertices of " + at);
        if (f[1] == 0) throw Error(path + ": " + at + " has no adjacent face (value1 = 0)");
        if (v[0] == 0 || v[1] == 0 || v[0] == v[1])
            throw Error(path + ": " + at + " has invalid vertices " + std::to_string(v[0]) + ", " +
                        std::to_string(v[1]) + " (1-based, distinct)");
        // 1-based in the file; a 0 face marks a boundary edge and becomes -1.
        e.adjacent_faces.push_back({f[0] - 1, f[1] - 1});
        e.adjacent_vertices.push_back({v[0] - 1, v[1] - 1});
    }
    return e;
}

}  // namespace facerelight
