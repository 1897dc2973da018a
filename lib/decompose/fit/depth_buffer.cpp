#include "fit/depth_buffer.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace facerelight {

bool ray_hits_triangle(const Eigen::Vector3f& origin, const Eigen::Vector3f& a,
                       const Eigen::Vector3f& b, const Eigen::Vector3f& c)
{
    // Möller–Trumbore with direction d = (0, 0, 1).
    const Eigen::Vector3f e1 = b - a, e2 = c - a;
    const Eigen::Vector3f pv(-e2.y(), e2.x(), 0.0f);  // d × e2
    const float det = e1.dot(pv);
    if (std::abs(det) < 1e-6f) return false;
    const float inv = 1.0f / det;
    const Eigen::Vector3f tv = origin - a;
    const float u = tv.dot(pv) * inv;
    if (u < 0.0f || u > 1.0f) return false;
    const Eigen::Vector3f q = tv.cross(e1);
    const float w = q.z() * inv;  // d · q
    if (w < 0.0f || u + w > 1.0f) return false;
    return e2.dot(q) * inv > 1e-4f;
}

void DepthBuffer::rasterise(const Eigen::Matrix3Xf& points,
                            const std::vector<std::array<int, 3>>& triangles, int resolution)
{
    resolution = std::clamp(resolution, 1, 4096);
    const Eigen::Vector2f lo = points.topRows<2>().rowwise().minCoeff();
    const Eigen::Vector2f hi = points.topRows<2>().rowwise().maxCoeff();
    const float extent = std::max(hi.x() - lo.x(), hi.y() - lo.y());
    m_cell = extent > 0.0f && std::isfinite(extent) ? extent / float(resolution) : 1.0f;
    m_x0 = lo.x();
    m_y0 = lo.y();
    m_width = std::clamp(int((hi.x() - lo.x()) / m_cell) + 1, 1, resolution + 1);
    m_height = std::clamp(int((hi.y() - lo.y()) / m_cell) + 1, 1, resolution + 1);
    const std::size_t cells = std::size_t(m_width) * std::size_t(m_height);
    m_depth.assign(cells, -std::numeric_limits<float>::infinity());
    m_start.assign(cells + 1, 0);
    m_tri_zmax.resize(triangles.size());
    m_tri_cells.resize(triangles.size());

    // Pass 1: each triangle's cell range (its bounding box) and the count per cell.
    const float inv = 1.0f / m_cell;
    auto cell_x = [&](float x) { return std::clamp(int((x - m_x0) * inv), 0, m_width - 1); };
    auto cell_y = [&](float y) { return std::clamp(int((y - m_y0) * inv), 0, m_height - 1); };
    for (std::size_t t = 0; t < triangles.size(); ++t) {
        const auto& tri = triangles[t];
        const Eigen::Vector3f a = points.col(tri[0]), b = points.col(tri[1]),
                              c = points.col(tri[2]);
        auto& r = m_tri_cells[t];
        r = {cell_x(std::min({a.x(), b.x(), c.x()})), cell_x(std::max({a.x(), b.x(), c.x()})),
             cell_y(std::min({a.y(), b.y(), c.y()})), cell_y(std::max({a.y(), b.y(), c.y()}))};
        const float zmax = std::max({a.z(), b.z(), c.z()});
        m_tri_zmax[t] = zmax;
        for (int j = r[2]; j <= r[3]; ++j)
            for (int i = r[0]; i <= r[1]; ++i) {
                const std::size_t k = index(i, j);
                ++m_start[k + 1];
                m_depth[k] = std::max(m_depth[k], zmax);
            }
    }
    for (std::size_t k = 0; k < cells; ++k) m_start[k + 1] += m_start[k];
    // Pass 2: the lists, in triangle order.
    m_list.resize(std::size_t(m_start[cells]));
    std::vector<int>& fill = m_scratch;
    fill.assign(m_start.begin(), m_start.end() - 1);
    for (std::size_t t = 0; t < triangles.size(); ++t) {
        const auto& r = m_tri_cells[t];
        for (int j = r[2]; j <= r[3]; ++j)
            for (int i = r[0]; i <= r[1]; ++i) m_list[std::size_t(fill[index(i, j)]++)] = int(t);
    }
}

bool DepthBuffer::visible(int v, const Eigen::Matrix3Xf& points,
                          const std::vector<std::array<int, 3>>& triangles) const
{
    if (m_depth.empty()) return true;
    const Eigen::Vector3f p = points.col(v);
    const int i = std::clamp(int((p.x() - m_x0) / m_cell), 0, m_width - 1);
    const int j = std::clamp(int((p.y() - m_y0) / m_cell), 0, m_height - 1);
    const std::size_t k = index(i, j);
    // A hit needs t = z_hit − p.z > 1e-4, so triangles entirely below that cannot occlude.
    const float limit = p.z() + 1e-4f;
    if (m_depth[k] <= limit) return true;
    for (int n = m_start[k]; n < m_start[k + 1]; ++n) {
        const int t = m_list[std::size_t(n)];
        if (m_tri_zmax[std::size_t(t)] <= limit) continue;
        const auto& tri = triangles[std::size_t(t)];
        // A vertex's own triangles meet its ray at t = 0; rounding can put that just above
        // eos's 1e-4, so they are skipped rather than tested.
        if (tri[0] == v || tri[1] == v || tri[2] == v) continue;
        if (ray_hits_triangle(p, points.col(tri[0]), points.col(tri[1]), points.col(tri[2])))
            return false;
    }
    return true;
}

}  // namespace facerelight
