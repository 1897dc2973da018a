// Rasterisation of the fitted face mesh into the geometric AOVs of DESIGN §5 (N, P, Z, mask),
// plus the triangle id and barycentrics of every pixel.
//
// Frames (DESIGN §4). Image: pixel (x, y), x right, y down, the centre of the top-left pixel at
// (0, 0); pixel (x, y) is the unit square [x − ½, x + ½] × [y − ½, y + ½]. Camera space: +x image
// right, +y image up, +z towards the viewer, in pixels. A model point X (mm) of the mesh lands at
// x = s·r1·X + tx, y = ty − s·r2·X with height P.Z = s·r3·X (Camera in mesh.h).
//
// Per pixel (W × H = the image's data window, all buffers planar, row-major, top row first):
//   N.X, N.Y, N.Z  unit camera-space normal: the model-space vertex normals rotated by the camera
//                  rotation, interpolated with the barycentrics and renormalised; 0 outside.
//   P.X, P.Y, P.Z  P.X = x, P.Y = H − 1 − y, P.Z = the surface height towards the viewer (s·z, px);
//                  0 outside.
//   Z              max(P.Z) + 1 − P.Z (≥ 1) on the face, kRasterFarDepth (1e30) outside.
//   mask           coverage: the fraction of the pixel's area covered by the rendered
//                  (front-facing) surface, measured on an n × n grid of sub-samples; exactly 1 in
//                  the interior, in (0, 1) at the silhouette, 0 outside. "Outside" is mask == 0.
//   triangle       index of the visible triangle, −1 outside.
//   bary0..2       barycentrics of the visible point w.r.t. the triangle's vertices in the mesh's
//                  order (sum 1, each in [0, 1]); −1 outside.
//
// Visibility: N, P and the triangle id are sampled at the pixel centre (x, y integer). The nearest
// surface towards the viewer (largest P.Z) wins; equal heights go to the lower triangle index. At
// a partially covered pixel whose centre is not covered, they come from the covered sub-sample
// nearest the centre (the visible surface there), so N and P are never 0 where mask > 0.
//
// Edges are decided in fixed point (1/256 px) with a top-left fill rule, so triangles sharing an
// edge leave no crack and no sample is covered twice: a closed or continuous mesh has mask exactly
// 1 in its interior.
//
// Vertex normals: angle-weighted by default, n_v = normalize(Σ_f α_f(v)·n_f) with α_f(v) the
// corner angle of face f at v (Thürmer & Wüthrich, "Computing vertex normals from polygonal
// facets", J. Graphics Tools 3(1), 1998; the seed thesis's Appendix A.1 weights face normals by
// corner angles, §3.1's text describes the unweighted sum, both offered). Unlike the thesis, which
// accumulates normals of projected vertices whose x, y are pixels and z millimetres (flattening
// them by s, DESIGN §4), normals are computed in model space (mm on every axis) and then rotated
// into camera space.
//
// Normals facing away: near a grazing silhouette the interpolated vertex normal of a front-facing
// triangle can tilt past 90° (vertex normals behind the limb blend in); it is turned towards the
// viewer until N.Z = RasterOptions::min_normal_z, so front-facing surface always has N.Z > 0.
//
// Threads and cost: parallel_for over bands of 16 image rows; each band rasterises the triangles
// binned to it in index order, so the output is bit-identical whatever thread_count() is. Work is
// proportional to the pixels the triangles reach plus one write of the outside values over the
// rest of the frame. Scratch memory is kept per thread between calls and a result reused at the
// same size is not reallocated, so repeated calls touch no fresh memory.
#pragma once

#include <facerelight/export.h>
#include <facerelight/image.h>
#include <facerelight/mesh.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace facerelight {

/// How face normals are weighted in a vertex normal.
enum class NormalWeighting {
    Angle,    ///< by the corner angle at the vertex (thesis Appendix A.1; the default)
    Area,     ///< by the triangle's area (the unnormalised cross product)
    Uniform,  ///< unweighted sum of unit face normals (thesis §3.1's text)
};

/// Per-vertex unit normals (3 × V, the mesh's model space). Face normals follow the
/// counter-clockwise winding (n = (B − A) × (C − A) for a triangle A, B, C). Triangles that are
/// degenerate (repeated or collinear vertices: sin of the corner angle at A below 1e-5) or have a
/// non-finite vertex are skipped; a vertex that no valid triangle touches gets (0, 0, 0). Every
/// column is unit length or zero, never NaN. Throws Error for a vertex index out of range.
FACERELIGHT_API Eigen::Matrix3Xf vertex_normals(const Mesh& mesh,
                                                NormalWeighting weighting = NormalWeighting::Angle);

/// Z outside the face (far, as compositing tools expect).
inline constexpr float kRasterFarDepth = 1e30f;

struct RasterOptions {
    /// Output size: the image's data window (1 .. 2^20 each).
    int width = 0;
    int height = 0;
    /// Region of interest in image pixels (e.g. the face's bounding box, grown by a margin).
    /// Only pixels inside it are rasterised; every other pixel gets the outside values, so the
    /// work is proportional to the region, not the frame. Empty (the default) = the whole frame.
    Box2i roi;
    /// Make the result cover only the region (frame ∩ roi) rather than the whole frame: its
    /// width × height are the region's, (x0, y0) its top-left pixel in the image. Coordinates
    /// (P.X, P.Y = height − 1 − y, bbox) stay those of the whole image. Saves filling the outside
    /// of 12 full-frame buffers (a 9 MP frame is 432 MB) when the caller only needs the face.
    bool crop_to_roi = false;
    /// Skip triangles that are clockwise as the viewer sees them.
    bool backface_culling = true;
    /// n: coverage is measured on n × n sub-samples per pixel (1 .. 8); 1 gives a binary mask
    /// from the pixel centre.
    int coverage_samples = 4;
    /// Weighting of the vertex normals when `model_normals` is not given.
    NormalWeighting normal_weighting = NormalWeighting::Angle;
    /// Optional precomputed model-space vertex normals (3 × V, unit); not owned.
    const Eigen::Matrix3Xf* model_normals = nullptr;
    /// Front-facing surface has N.Z ≥ this: an interpolated normal that tilts further away (near
    /// a grazing silhouette, where vertex normals behind the limb blend in) is turned, keeping
    /// its azimuth, until N.Z equals it. ≤ −1 disables; must be < 1.
    float min_normal_z = 0.01f;
};

/// The rasterised AOVs, full frame (width × height, row-major, top row first), or with
/// RasterOptions::crop_to_roi the region only, whose top-left pixel is image pixel (x0, y0).
struct RasterResult {
    int width = 0;
    int height = 0;
    int x0 = 0, y0 = 0;                                     // image position of buffer pixel (0, 0)
    std::vector<float> normal_x, normal_y, normal_z;        // N.X, N.Y, N.Z
    std::vector<float> position_x, position_y, position_z;  // P.X, P.Y, P.Z
    std::vector<float> depth;                               // Z
    std::vector<float> mask;                                // mask.A (coverage)
    std::vector<std::int32_t> triangle;                     // visible triangle, −1 outside
    std::vector<float> bary0, bary1, bary2;                 // barycentrics, −1 outside
    /// Bounding box of the pixels with mask > 0, image coordinates (empty when nothing is visible).
    Box2i bbox;
    /// max(P.Z) over the pixels with mask > 0 (0 when nothing is visible); Z = this + 1 − P.Z.
    float max_height = 0.0f;

    /// Buffer index of image pixel (x, y).
    std::size_t index(int x, int y) const
    {
        return std::size_t(y - y0) * std::size_t(width) + std::size_t(x - x0);
    }
};

/// Rasterises `mesh` (model space, mm; counter-clockwise front faces) under `camera` into `dst`,
/// reusing its buffers when the size matches. Triangles with a vertex that is not finite or lies
/// farther than 2^21 px from the image origin are skipped, as are triangles of zero projected area.
/// Throws Error for a bad size, sample count or min_normal_z, a non-finite camera or one with
/// scale ≤ 0, a vertex index out of range, or model_normals of the wrong size.
FACERELIGHT_API void rasterize(RasterResult& dst, const Mesh& mesh, const Camera& camera,
                               const RasterOptions& options);

/// Value-returning form of rasterize().
FACERELIGHT_API RasterResult rasterize(const Mesh& mesh, const Camera& camera,
                                       const RasterOptions& options);

}  // namespace facerelight
