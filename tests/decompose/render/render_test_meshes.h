// Meshes with known geometry for the render tests: an icosphere, flat quads and a tilted grid.
#pragma once

#include <facerelight/mesh.h>
#include <facerelight/rasterize.h>

#include "icosphere.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <map>
#include <utility>

namespace facerelight::test {

/// A planar grid of n × n quads over [x0, x1] × [y0, y1] (model mm) with z = c + gx·x + gy·y,
/// counter-clockwise seen from +z.
inline Mesh tilted_grid(int n, float x0, float x1, float y0, float y1, float c = 0.0f,
                        float gx = 0.0f, float gy = 0.0f)
{
    Mesh m;
    m.vertices.resize(3, (n + 1) * (n + 1));
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const float x = x0 + (x1 - x0) * float(i) / float(n);
            const float y = y0 + (y1 - y0) * float(j) / float(n);
            m.vertices.col(j * (n + 1) + i) = Eigen::Vector3f(x, y, c + gx * x + gy * y);
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const int a = j * (n + 1) + i, b = a + 1, d = a + n + 1, e = d + 1;
            m.triangles.push_back({a, b, e});
            m.triangles.push_back({a, e, d});
        }
    return m;
}

/// Every float buffer of `r` is finite (Z outside is the finite 1e30).
inline void expect_all_finite(const RasterResult& r)
{
    const std::size_t n = std::size_t(r.width) * std::size_t(r.height);
    for (const auto* v : {&r.normal_x, &r.normal_y, &r.normal_z, &r.position_x, &r.position_y,
                          &r.position_z, &r.depth, &r.mask, &r.bary0, &r.bary1, &r.bary2}) {
        ASSERT_EQ(v->size(), n);
        for (float f : *v) ASSERT_TRUE(std::isfinite(f));
    }
    ASSERT_EQ(r.triangle.size(), n);
}

/// Every pixel holds the outside values.
inline void expect_all_outside(const RasterResult& r)
{
    for (std::size_t i = 0; i < r.mask.size(); ++i) {
        ASSERT_EQ(r.mask[i], 0.0f);
        ASSERT_EQ(r.normal_z[i], 0.0f);
        ASSERT_EQ(r.position_z[i], 0.0f);
        ASSERT_EQ(r.depth[i], kRasterFarDepth);
        ASSERT_EQ(r.triangle[i], -1);
        ASSERT_EQ(r.bary0[i], -1.0f);
    }
    EXPECT_TRUE(r.bbox.empty());
}

}  // namespace facerelight::test
