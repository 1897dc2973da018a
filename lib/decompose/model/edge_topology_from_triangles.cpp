// The edge topology of a triangle list: the unique edges with their one or two triangles.
#include <facerelight/error.h>
#include <facerelight/face_model.h>

#include <algorithm>

namespace facerelight {

EdgeTopology edge_topology_from_triangles(const std::vector<std::array<int, 3>>& triangles,
                                          int num_vertices)
{
    struct HalfEdge {
        int v0, v1, face;
    };
    std::vector<HalfEdge> h;
    h.reserve(triangles.size() * 3);
    for (std::size_t t = 0; t < triangles.size(); ++t)
        for (int k = 0; k < 3; ++k) {
            int a = triangles[t][k], b = triangles[t][(k + 1) % 3];
            if (a < 0 || b < 0 || a >= num_vertices || b >= num_vertices)
                throw Error("edge topology: triangle " + std::to_string(t) +
                            " has a vertex index outside [0, " + std::to_string(num_vertices) +
                            ")");
            if (a > b) std::swap(a, b);
            h.push_back({a, b, int(t)});
        }
    std::sort(h.begin(), h.end(), [](const HalfEdge& x, const HalfEdge& y) {
        return x.v0 != y.v0 ? x.v0 < y.v0 : x.v1 != y.v1 ? x.v1 < y.v1 : x.face < y.face;
    });
    EdgeTopology e;
    for (std::size_t i = 0; i < h.size();) {
        std::size_t j = i + 1;
        while (j < h.size() && h[j].v0 == h[i].v0 && h[j].v1 == h[i].v1) ++j;
        if (j - i > 2)
            throw Error("edge topology: edge (" + std::to_string(h[i].v0) + ", " +
                        std::to_string(h[i].v1) + ") is shared by " + std::to_string(j - i) +
                        " triangles (not a manifold mesh)");
        e.adjacent_vertices.push_back({h[i].v0, h[i].v1});
        e.adjacent_faces.push_back(j - i == 2 ? std::array<int, 2>{h[i].face, h[i + 1].face}
                                              : std::array<int, 2>{-1, h[i].face});
        i = j;
    }
    return e;
}

}  // namespace facerelight
