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
                            const std::vector<std::array<int, 3>>& triangles, int resolution,
                            const std::vector<int>* only)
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
    const float inv = 1.0f / m_cell;
    // Each vertex's cell, once; a triangle's cell range (its bounding box) is then the range of
    // its vertices' cells, the cell index being monotonic in x and y.
    const Eigen::Index n = points.cols();
    m_vertex_cells.resize(std::size_t(n));
    for (Eigen::Index v = 0; v < n; ++v)
        m_vertex_cells[std::size_t(v)] = {
            std::clamp(int((points(0, v) - m_x0) * inv), 0, m_width - 1),
            std::clamp(int((points(1, v) - m_y0) * inv), 0, m_height - 1)};
    m_wanted.assign(cells, only ? 0 : 1);
    if (only)
        for (int v : *only) {
            const auto& c = m_vertex_cells[std::size_t(v)];
            m_wanted[index(c[0], c[1])] = 1;
        }

    // Pass 1: the triangles that overlap a wanted cell, and the count per cell.
    m_touching.clear();
    for (std::size_t t = 0; t < triangles.size(); ++t) {
        const auto& tri = triangles[t];
        const auto& a = m_vertex_cells[std::size_t(tri[0])];
        const auto& b = m_vertex_cells[std::size_t(tri[1])];
        const auto& c = m_vertex_cells[std::size_t(tri[2])];
        const std::array<int, 4> r = {std::min({a[0], b[0], c[0]}), std::max({a[0], b[0], c[0]}),
                                      std::min({a[1], b[1], c[1]}), std::max({a[1], b[1], c[1]})};
        float zmax = -std::numeric_limits<float>::infinity();
        for (int j = r[2]; j <= r[3]; ++j)
            for (int i = r[0]; i <= r[1]; ++i) {
                const std::size_t k = index(i, j);
                if (!m_wanted[k]) continue;
                if (zmax == -std::numeric_limits<float>::infinity())
                    zmax = std::max({points(2, tri[0]), points(2, tri[1]), points(2, tri[2])});
                ++m_start[k + 1];
                m_depth[k] = std::max(m_depth[k], zmax);
            }
        m_tri_zmax[t] = zmax;
        if (zmax != -std::numeric_limits<float>::infinity()) {
            m_tri_cells[t] = r;
            m_touching.push_back(int(t));
        }
    }
    for (std::size_t k = 0; k < cells; ++k) m_start[k + 1] += m_start[k];
    // Pass 2: the lists, in triangle order.
    m_list.resize(std::size_t(m_start[cells]));
    std::vector<int>& fill = m_scratch;
    fill.assign(m_start.begin(), m_start.end() - 1);
    for (int t : m_touching) {
        const auto& r = m_tri_cells[std::size_t(t)];
        for (int j = r[2]; j <= r[3]; ++j)
            for (int i = r[0]; i <= r[1]; ++i)
                if (m_wanted[index(i, j)]) m_list[std::size_t(fill[index(i, j)]++)] = t;
    }
}

bool DepthBuffer::visible(int v, const Eigen::Matrix3Xf& points,
                          const std::vector<std::array<int, 3>>& triangles) const
{
    if (m_depth.empty()) return true;
    const Eigen::Vector3f p = points.col(v);
    const auto& cell = m_vertex_cells[std::size_t(v)];
    const std::size_t k = index(cell[0], cell[1]);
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
