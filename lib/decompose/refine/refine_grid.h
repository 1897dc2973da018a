// The solve grid of the geometry refinement (refine.h): the face's pixels averaged into square
// cells of `step` × `step` pixels, the distance to the matte's edge, and the Catmull–Rom
// interpolation of a corner field back to the pixels.
#pragma once

#include <facerelight/export.h>
#include <facerelight/refine.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace facerelight::refine_detail {

/// Cells (gx, gy), gx in [0, width), gy in [0, height), row-major. Cell (gx, gy) averages the
/// pixels x in [x0 + gx·step, x0 + (gx + 1)·step), y likewise; its corner (gx, gy) (of the
/// (width + 1) × (height + 1) corner grid) is the cell's top-left corner, at pixel position
/// (x0 + gx·step − ½, y0 + gy·step − ½). The grid has a margin of at least two non-face cells
/// on every side, so corners on its border are never free.
struct Grid {
    int width = 0, height = 0;
    int step = 1;
    int x0 = 0, y0 = 0;
    /// Per cell: mean R, G, B and unit mean normal of the face pixels (mask > threshold); the
    /// fitted slopes p = ∂h/∂x = −N.X/N.Z and q = ∂h/∂y = N.Y/N.Z (image y down, heights in
    /// px, so per grid step too); face = 1 for cells at least half covered by face pixels;
    /// dist_px = distance (px) from the cell centre to the nearest non-face cell centre.
    std::array<std::vector<float>, 3> rgb, normal;
    /// With RefineInputs::albedo: per face cell the mean known albedo of its pixels where it is
    /// known (> 0 and finite in every channel), and known_albedo = the fraction of its face
    /// pixels where it is; empty planes otherwise.
    std::array<std::vector<float>, 3> albedo;
    std::vector<float> known_albedo;
    std::vector<float> p_ref, q_ref;
    std::vector<std::uint8_t> face;
    /// Per face cell: the fraction of its face pixels that carry shading — not saturated (any
    /// channel ≥ saturation), not near-black (every channel < black_level) and not flat (the
    /// 3 × 3 neighbourhood has exactly one value in every channel: padding, letterboxing or
    /// clipping, which no surface under light produces).
    std::vector<float> valid;
    std::vector<float> dist_px;
    std::size_t face_cells = 0;
    /// sqrt(face cells): the face size in grid cells (F of refine.h).
    float face_size = 0;

    std::size_t cells() const { return std::size_t(width) * std::size_t(height); }
    std::size_t cell(int gx, int gy) const { return std::size_t(gy) * std::size_t(width) + gx; }
    int corner_width() const { return width + 1; }
    std::size_t corners() const { return std::size_t(width + 1) * std::size_t(height + 1); }
    std::size_t corner(int cx, int cy) const
    {
        return std::size_t(cy) * std::size_t(width + 1) + cx;
    }
};

/// The grid step for a face bounding box of `longer` px and the option solve_size.
FACERELIGHT_API int grid_step(int longer, int solve_size);

/// Builds the grid over the pixels with mask > 0. Returns a grid with face_cells = 0 when no
/// pixel has mask > threshold.
FACERELIGHT_API Grid make_grid(const RefineInputs& src, float mask_threshold, int solve_size,
                               float saturation, float black_level);

/// Chamfer (3-4) distance of every pixel of a width × height binary image to the nearest pixel
/// with inside == 0, in pixel units (≈ Euclidean within 8%); pixels outside get 0, and the image
/// border counts as outside.
FACERELIGHT_API std::vector<float> distance_to_outside(const std::vector<std::uint8_t>& inside,
                                                       int width, int height);

/// Catmull–Rom interpolation of a corner field (corner_width × corner_height, row-major) at the
/// continuous corner coordinate (u, v): the value and its derivatives d/du, d/dv. Indices beyond
/// the grid are clamped to its border.
struct Sample {
    double value = 0, du = 0, dv = 0;
};
FACERELIGHT_API Sample catmull_rom(const std::vector<double>& field, int corner_width,
                                   int corner_height, double u, double v);

/// Separable Gaussian blur of a grid plane (σ in cells, truncated at 3σ, zero outside the grid),
/// in place. Parallel over rows, deterministic.
void gaussian_blur(std::vector<double>& plane, int width, int height, double sigma);

}  // namespace facerelight::refine_detail
