// Vertex visibility by a depth buffer, for the occluding-contour correspondences.
//
// eos decides whether a mesh vertex is visible by casting a ray from it toward the viewer and
// intersecting it with every triangle: O(vertices × triangles), most of eos's fitting time.
// Here the rotated mesh is rasterised once, conservatively, into a coarse orthographic buffer:
// each cell keeps the largest z (nearest to the viewer) of all triangles that overlap it
// (their bounding boxes) and the list of those triangles, in the manner of an A-buffer
// (Carpenter 1984). A vertex whose cell holds nothing nearer than itself is visible at once;
// otherwise it is tested with eos's exact ray–triangle test against only the triangles of its
// cell that reach in front of it. Every triangle that could hit the ray overlaps the vertex's
// cell, so the result is exactly that of the brute-force test, at a few dozen triangle tests
// per vertex instead of all of them.
//
// A plain z-buffer (one depth per cell centre) was tried first and rejected: the candidate
// vertices lie on silhouettes, where the surface is seen edge-on and its depth changes by
// centimetres within a cell, and on the fitted faces 10–30 % of the candidates came out wrong
// compared with the ray test, which moved the fitted pose by up to 2°.
#pragma once

#include <facerelight/export.h>

#include <Eigen/Core>

#include <array>
#include <vector>

namespace facerelight {

/// True if the ray from `origin` toward +z hits triangle (a, b, c) at a distance t > 1e-4
/// (Möller & Trumbore 1997, as eos's ray_triangle_intersect: no culling, ε = 1e-6).
FACERELIGHT_API bool ray_hits_triangle(const Eigen::Vector3f& origin, const Eigen::Vector3f& a,
                                       const Eigen::Vector3f& b, const Eigen::Vector3f& c);

class FACERELIGHT_API DepthBuffer {
public:
    /// Rasterises the triangles of `points` (3 × N, camera-aligned: x right, y up, z towards
    /// the viewer; any unit) into a grid with `resolution` cells along the longer side of the
    /// points' xy bounding box. Both windings count (no culling). With `only`, just the cells
    /// that hold one of those vertices are filled (all that visible() of those vertices reads).
    void rasterise(const Eigen::Matrix3Xf& points, const std::vector<std::array<int, 3>>& triangles,
                   int resolution, const std::vector<int>* only = nullptr);
    /// True if no triangle other than v's own lies in front of vertex `v`, i.e. on the ray
    /// from points.col(v) toward +z (t > 1e-4). `points` and `triangles` are those given to
    /// rasterise(), and v one of `only` if that was given.
    bool visible(int v, const Eigen::Matrix3Xf& points,
                 const std::vector<std::array<int, 3>>& triangles) const;

    float cell_size() const { return m_cell; }
    int width() const { return m_width; }
    int height() const { return m_height; }
    /// The largest z of the triangles overlapping cell (i, j); −infinity where there are none.
    float depth(int i, int j) const { return m_depth[index(i, j)]; }

private:
    std::size_t index(int i, int j) const
    {
        return std::size_t(j) * std::size_t(m_width) + std::size_t(i);
    }
    std::vector<float> m_depth;                   // per cell
    std::vector<int> m_start;                     // per cell + 1: offsets into m_list
    std::vector<int> m_list;                      // triangle indices, cell by cell
    std::vector<float> m_tri_zmax;                // per triangle
    std::vector<std::array<int, 4>> m_tri_cells;  // per triangle: cells i0, i1, j0, j1
    std::vector<int> m_scratch;
    std::vector<int> m_touching;                     // triangles overlapping a wanted cell
    std::vector<std::array<int, 2>> m_vertex_cells;  // per vertex
    std::vector<char> m_wanted;                      // per cell: filled
    int m_width = 0, m_height = 0;
    float m_x0 = 0, m_y0 = 0, m_cell = 1;
};

}  // namespace facerelight
