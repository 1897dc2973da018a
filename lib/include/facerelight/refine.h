// Shading-based refinement of the fitted face geometry: shape from shading with the fitted face
// as the reference shape (facerelight::decompose).
//
// The 3448-vertex morphable model cannot carry the nose, lips, eye sockets and cheek shape of a
// real face; the image can. In the spirit of Kemelmacher-Shlizerman & Basri, "3D face
// reconstruction from a single image using a single reference face shape" (PAMI 33(2), 2011), the
// refinement alternates, on a grid over the face (the "solve grid", optionally coarser than the
// image), for `iterations` rounds:
//   1. lighting: the SH lighting and confidence of the current normals (estimate_albedo on the
//      grid, Robust method: cast shadows, highlights, saturation and near-black pixels get a low
//      confidence and leave the depth update);
//   2. albedo: a smooth albedo ρ_c = G_σ∗(w·I_c·s_c) / G_σ∗(w·s_c²) (a local least-squares albedo,
//      Gaussian of σ = `albedo_sigma` × face size), so that shading detail is left for the
//      geometry and albedo features (brows, eyes, lips, stubble) are outliers of ρ·s;
//   3. depth: `depth_steps` Gauss–Newton steps on the height change d of the surface,
//        E(d) = Σ_i w_i Σ_c ((ρ_c s_c(n_i(d)) − I_c) / Ī_c)²        shading explains the image
//             + λ_s Σ_j (Δd)_j² · F²                                  smooth change (curvature)
//             + λ_0 Σ_j μ_j d_j² / F²                                 toward the fitted shape
//      with s_c(n) = B(n)·L_c linearised around the current depth, F the face size on the grid
//      (so the weights do not depend on the grid's resolution), Ī_c the mean face intensity,
//      w_i = confidence × robust weight (Cauchy, on log(I / ρ·s): albedo features that the smooth
//      albedo cannot explain) × albedo-edge weight (gradients of log(I / s) and of chromaticity:
//      brows, lips, stubble) × a fade to 0 in a band along the matte's edge, and μ_j = 1 plus a
//      large weight in that band (the surface is held to the fit there). The sparse system is
//      solved with Eigen's SimplicialLDLT (symbolic analysis once, a numeric factorisation per
//      step; ConjugateGradient with an incomplete-Cholesky preconditioner as the fallback).
//
// Geometry and frames (DESIGN §4, §5). Heights are P.Z (px, towards the viewer). The unknown d
// lives on the CORNERS of the grid cells; a cell's slope (∂h/∂x, ∂h/∂y, image x right, y down) is
// the centred difference of its four corners, so its normal is n ∝ (−∂h/∂x, ∂h/∂y, 1) in camera
// space (+y up). The fitted slopes are those of the fitted (interpolated vertex) normals, not
// finite differences of the piecewise-planar raster P.Z (which would show the triangles).
// At full resolution the change is interpolated with Catmull–Rom (C¹) together with its exact
// derivatives, so the refined surface is integrable and N, P.Z and Z stay consistent:
//   P.Z' = P.Z + Δh,   N' = normalize(N + N.Z·(−∂Δh/∂x, ∂Δh/∂y, 0)),   Z' = max(P.Z') + 1 − P.Z'
// (N' is exactly the normal of the surface whose slopes are the fitted slopes plus those of Δh).
// The change is bounded: |Δh| < max_change_mm × scale (px/mm), by a C¹ soft clamp (identity up
// to half the bound) whose derivative enters N' too.
//
// Stability: no NaN or Inf is ever written; pixels outside the matte (mask = 0) are untouched;
// in the band along the matte edge (≥ 3 px) and where confidence is low (dark pixels, shadows,
// highlights) the data term has no weight, so the smoothness term interpolates the change there
// instead of turning noise into spikes. Determinism: per-pixel work runs through parallel_for
// with thread-count-independent blocks and every sum is taken in a fixed order; the sparse
// factorisation is single-threaded, so results are bit-identical whatever thread_count() is.
#pragma once

#include <facerelight/albedo.h>
#include <facerelight/export.h>
#include <facerelight/image.h>
#include <facerelight/sh.h>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace facerelight {

struct RefineOptions {
    /// Rounds of lighting → albedo → depth (≥ 1).
    int iterations = 3;
    /// Gauss–Newton steps of the depth update per round (≥ 1).
    int depth_steps = 1;
    /// The longer side of the face's bounding box on the solve grid, in grid cells: the grid step
    /// is max(1, round(longer side in px / solve_size)) pixels. 0 = full resolution.
    int solve_size = 80;
    /// λ_s: curvature of the change (bi-Laplacian), in face-size units.
    float smoothness = 2e-4f;
    /// λ_0: pull toward the fitted height, in face-size units.
    float fidelity = 2.0f;
    /// Levenberg–Marquardt damping of each step on the change of the cells' slopes, relative to
    /// the data term's mean curvature per unit slope.
    float damping = 0.05f;
    /// σ of the smooth albedo, as a fraction of the face size (sqrt of the matte's area).
    float albedo_sigma = 0.03f;
    /// Cauchy scale of the robust weight on r = log(I / ρ·s), in robust standard deviations of r
    /// (1.4826 × its median absolute deviation over the weighted cells); 0 disables.
    float robust_scale = 2.5f;
    /// Floor of that robust standard deviation: the shading errors the geometry itself causes
    /// (a missing nose: tens of percent) must not be outliers on a clean image; albedo features
    /// (brows, lips: log ratios near −1) stay outliers.
    float robust_floor = 0.1f;
    /// Albedo-edge weight 1 / (1 + (g / edge_scale)²), g the gradient magnitude of log(I / s) and
    /// of log chromaticity per grid cell (0 disables).
    float edge_scale = 0.3f;
    /// The lighting's confidence enters the data weight as confidence^confidence_power (0: not
    /// at all; saturated, near-black and flat pixels are excluded either way).
    float confidence_power = 0.5f;
    /// Width of the band along the matte edge where the surface is held to the fit, as a fraction
    /// of the face size (at least 3 px plus one grid step).
    float edge_band = 0.05f;
    /// Bound of the change from the fitted surface, in mm (times the face's scale in px/mm).
    float max_change_mm = 10.0f;
    /// Pixels with mask > mask_threshold are face pixels of the solve.
    float mask_threshold = 0.5f;
    /// The lighting solves of step 1 (its mask_threshold is the one above).
    AlbedoOptions lighting;
    /// A known lighting (working space, DESIGN §4) instead of step 1's estimate; the confidence is
    /// then that of this light.
    std::optional<ShLight> known_light;
    /// Keep the solve grid's planes of the last round in RefineResult::diagnostics.
    bool diagnostics = false;
};

/// Non-owning planar inputs, `width` × `height` pixels each, row-major, top row first (DESIGN §5).
struct RefineInputs {
    const float* rgb[3] = {nullptr, nullptr, nullptr};     // linear working-space R, G, B
    const float* normal[3] = {nullptr, nullptr, nullptr};  // fitted unit N.X, N.Y, N.Z
    const float* position_z = nullptr;                     // fitted P.Z (px)
    const float* mask = nullptr;                           // matte coverage in [0, 1]
    /// Optional: a known linear albedo (R, G, B; e.g. from a multi-light capture or a scan), used
    /// instead of step 2's smooth albedo; pixels where it is ≤ 0 or not finite carry no data
    /// weight. With it, step 1's lighting (unless RefineOptions::known_light) is the weighted
    /// least-squares SH lighting of I = albedo · B(n) · L over the face, and the robust weight
    /// against the known albedo replaces the lighting's confidence and the albedo-edge weight.
    /// All three planes or none.
    const float* albedo[3] = {nullptr, nullptr, nullptr};
    int width = 0, height = 0;
    /// The face's scale in px/mm (facerelight:camera), for the bound on the change (> 0).
    float scale = 0.0f;
};

/// Non-owning planar outputs (width × height each): refined N.X/N.Y/N.Z, P.Z and Z. Written only
/// where mask > 0 (other pixels keep their values); each may be the corresponding input buffer
/// (in-place refinement). Any pointer may be nullptr.
struct RefineOutputs {
    float* normal[3] = {nullptr, nullptr, nullptr};
    float* position_z = nullptr;
    float* depth = nullptr;
};

struct RefineTimings {
    double grid_ms = 0;      // downsampling, weights, distance to the matte edge
    double lighting_ms = 0;  // lighting solves (estimate_albedo on the grid)
    double albedo_ms = 0;    // smooth albedo and robust weights
    double system_ms = 0;    // linearisation and assembly of the sparse systems
    double solve_ms = 0;     // sparse factorisations and solves
    double output_ms = 0;    // full-resolution interpolation, normals, P.Z, Z, statistics
    double total_ms = 0;
};

struct RefineResult {
    int grid_width = 0, grid_height = 0;  // cells of the solve grid
    int grid_step = 1;                    // pixels per grid cell side
    int unknowns = 0;                     // free corners of the depth system
    int iterations = 0;                   // rounds run
    std::string solver;                   // "SimplicialLDLT" or "ConjugateGradient"
    std::size_t pixels = 0;               // pixels written (mask > 0)
    /// Height change |Δh| over the written pixels: mean and max in px, max in mm (÷ scale).
    float mean_change_px = 0, max_change_px = 0, max_change_mm = 0;
    /// Pixels where the soft clamp of the bound reduced the change by more than 1%.
    std::size_t clamped_pixels = 0;
    /// Angle between fitted and refined normals (degrees): mean and max over the written pixels,
    /// max within 3 px of the matte edge (distance to the nearest pixel with mask ≤ 0.5), and max
    /// over dark pixels (every channel below lighting.black_level).
    float mean_normal_change_deg = 0, max_normal_change_deg = 0, edge_normal_change_deg = 0;
    float dark_normal_change_deg = 0;
    /// RMS of the relative shading residual (ρ·s − I) / Ī over weighted grid cells, before the
    /// first and after the last depth update (same weights).
    float residual_before = 0, residual_after = 0;
    /// The lighting of the last round (working space, DESIGN §4).
    ShLight light;
    /// With RefineOptions::diagnostics: planes of grid_width × grid_height cells (row-major; cell
    /// (0, 0) covers the pixels from (grid_x0, grid_y0)) of the last round: the data weight w_i,
    /// the lighting's confidence, the albedo-edge and robust weights, the smooth albedo and the
    /// image (means over R, G, B), and the height change (px) at the cells' centres.
    struct Diagnostics {
        int grid_x0 = 0, grid_y0 = 0;
        std::vector<float> weight, confidence, edge, robust, albedo, image, change;
    } diagnostics;
    RefineTimings timings;
    std::string warning;  // why nothing was refined, or what fell back (empty when none)
};

/// Refines the fitted geometry of one face from its image (see the top of this file). Throws
/// Error on missing inputs, sizes ≤ 0, scale ≤ 0 or options out of range. A face too small (fewer
/// than 256 face cells on the solve grid, about 18 × 18) or too dark to refine is left exactly
/// as fitted (with `warning` set).
FACERELIGHT_API RefineResult refine_geometry(const RefineOutputs& dst, const RefineInputs& src,
                                             const RefineOptions& options = {});

/// Refines face `face` (1 = unprefixed) of an AOV image in place: reads R, G, B, N, P.Z and mask.A
/// (aov.h), rewrites N, P.Z and Z. `scale` (px/mm) ≤ 0 reads it from facerelight:camera (the norm
/// of the first row of its 3×3 part). Throws Error naming a missing layer or attribute.
FACERELIGHT_API RefineResult refine_aov(Image& aov, int face, const RefineOptions& options = {},
                                        float scale = 0.0f);

}  // namespace facerelight
