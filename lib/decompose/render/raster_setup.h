// Setup stage of rasterize(): projection of the vertices, per-triangle edge equations in fixed
// point, the sub-sample pattern and the binning of triangles into bands of image rows.
//
// Edge equations. A triangle is stored in "raster order" v0, v1, v2 such that, in image
// coordinates (y down) and fixed point (kSubpixelOne units per pixel),
//   w_k(p) = a_k·(p.x − v_i.x) + b_k·(p.y − v_i.y),   (i, j) = (k + 1, k + 2) mod 3,
//   a_k = −(v_j.y − v_i.y),  b_k = v_j.x − v_i.x,
// is ≥ 0 inside for all three edges k and w_0 + w_1 + w_2 = area2 > 0; w_k / area2 is the
// barycentric of v_k. Every product is exact in int64 (|coordinates| ≤ 2^21 px, see limits), so
// two triangles sharing an edge compute exactly opposite values on it; the top-left rule (a sample
// on an edge belongs to the triangle only if the edge is a top or left edge) then assigns each
// sample to exactly one of them. `bias` folds the rule in: inside ⇔ w_k − bias_k ≥ 0 for all k.
#pragma once

#include <facerelight/image.h>
#include <facerelight/mesh.h>
#include <facerelight/rasterize.h>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace facerelight::render {

inline constexpr int kSubpixelBits = 8;
inline constexpr std::int64_t kSubpixelOne = std::int64_t(1) << kSubpixelBits;
/// Vertices farther than this from the image origin (px) invalidate their triangles.
inline constexpr double kMaxVertexCoordinate = 2097152.0;  // 2^21
/// Largest output width or height.
inline constexpr int kMaxImageSize = 1 << 20;
/// Largest sub-samples per axis (n × n ≤ 64 bits of coverage mask).
inline constexpr int kMaxCoverageSamples = 8;

/// ⌊a / b⌋ and ⌈a / b⌉ for b > 0 (C++ division truncates towards zero).
inline std::int64_t floor_div(std::int64_t a, std::int64_t b)
{
    const std::int64_t q = a / b;
    return (a % b != 0 && a < 0) ? q - 1 : q;
}
inline std::int64_t ceil_div(std::int64_t a, std::int64_t b)
{
    return -floor_div(-a, b);
}

/// The n × n sub-sample grid of a pixel and the order in which they stand in for the centre.
struct SamplePattern {
    int n = 1;
    /// Per-axis offsets from the pixel centre in fixed point: round(((i + ½)/n − ½)·256).
    std::int64_t offset[kMaxCoverageSamples] = {};
    /// rank_sample[r] for r = 1 .. n²: the sub-sample index (j·n + i, bit of the coverage mask)
    /// r-th nearest to the centre (ties by index); rank 0 is the centre itself.
    int rank_sample[kMaxCoverageSamples * kMaxCoverageSamples + 1] = {};
    std::uint64_t full_mask = 0;

    std::int64_t offset_x(int rank) const { return rank ? offset[rank_sample[rank] % n] : 0; }
    std::int64_t offset_y(int rank) const { return rank ? offset[rank_sample[rank] / n] : 0; }
};

SamplePattern make_sample_pattern(int n);

/// A vertex in the image.
struct ProjectedVertex {
    double x, y, h;       // image x, y and height P.Z (px)
    std::int64_t fx, fy;  // fixed-point x, y
    bool valid;           // finite and within kMaxVertexCoordinate
};

/// One triangle ready to rasterise (see the edge equations above).
struct RasterTriangle {
    bool valid = false;
    int index = -1;             // mesh triangle index
    bool front = false;         // counter-clockwise as the viewer sees it
    std::int64_t vx[3], vy[3];  // fixed-point image position, raster order
    std::int64_t a[3], b[3];    // edge coefficients
    std::int64_t bias[3];       // 1 unless the edge is top or left
    double inv_area2;
    double h[3];                  // height P.Z per raster vertex (px)
    int vertex[3];                // mesh vertex index per raster vertex
    std::uint8_t corner[3];       // mesh corner (0..2) per raster vertex
    int px0, py0, px1, py1;       // inclusive pixel box, clipped to the region
    Eigen::Vector3f face_normal;  // unit geometric normal, camera space

    /// Exact w_k at fixed-point sample position (px, py).
    std::int64_t edge(int k, std::int64_t px, std::int64_t py) const
    {
        const int i = (k + 1) % 3;
        return a[k] * (px - vx[i]) + b[k] * (py - vy[i]);
    }
};

/// Everything the bands need. Kept between calls by the caller (its vectors keep their capacity,
/// so a repeated rasterisation touches no fresh memory).
struct RasterSetup {
    Box2i region;                           // pixels to rasterise: frame ∩ ROI
    std::vector<ProjectedVertex> vertices;  // one per mesh vertex
    std::vector<RasterTriangle> triangles;  // one per mesh triangle (valid or not)
    Eigen::Matrix3Xf normals;               // camera-space vertex normals (3 × V)
    // Triangles of band b: band_list[i] for i in [band_begin[b], band_begin[b + 1]), ascending.
    std::vector<std::int32_t> band_begin;
    std::vector<std::int32_t> band_list;
    std::vector<std::int32_t> band_fill;  // scratch of the counting sort
    int band_rows = 16;
};

/// Validates the inputs (throws Error) and fills `dst` for bands of `band_rows` image rows.
void setup_raster(RasterSetup& dst, const Mesh& mesh, const Camera& camera,
                  const RasterOptions& options, int band_rows);

}  // namespace facerelight::render
