// A unit icosphere with known geometry, for the render tests and the rasteriser benchmark.
#pragma once

#include <facerelight/mesh.h>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

namespace facerelight::test {

/// Unit sphere: an icosahedron subdivided `levels` times (20·4^levels triangles), CCW outward.
inline Mesh icosphere(int levels)
{
    const float g = (1.0f + std::sqrt(5.0f)) / 2.0f;
    std::vector<Eigen::Vector3f> v = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0},
                                      {0, -1, g}, {0, 1, g}, {0, -1, -g}, {0, 1, -g},
                                      {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
    for (auto& p : v) p.normalize();
    std::vector<std::array<int, 3>> f = {
        {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
        {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    for (int l = 0; l < levels; ++l) {
        std::map<std::pair<int, int>, int> mid;
        auto midpoint = [&](int a, int b) {
            const auto key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            v.push_back((v[std::size_t(a)] + v[std::size_t(b)]).normalized());
            return mid[key] = int(v.size()) - 1;
        };
        std::vector<std::array<int, 3>> next;
        for (const auto& t : f) {
            const int ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]),
                      ca = midpoint(t[2], t[0]);
            next.push_back({t[0], ab, ca});
            next.push_back({t[1], bc, ab});
            next.push_back({t[2], ca, bc});
            next.push_back({ab, bc, ca});
        }
        f = std::move(next);
    }
    Mesh m;
    m.vertices.resize(3, Eigen::Index(v.size()));
    for (std::size_t i = 0; i < v.size(); ++i) m.vertices.col(Eigen::Index(i)) = v[i];
    for (auto t : f) {
        const Eigen::Vector3f a = v[std::size_t(t[0])], b = v[std::size_t(t[1])],
                              c = v[std::size_t(t[2])];
        if ((b - a).cross(c - a).dot(a + b + c) < 0) std::swap(t[1], t[2]);
        m.triangles.push_back(t);
    }
    return m;
}

}  // namespace facerelight::test
