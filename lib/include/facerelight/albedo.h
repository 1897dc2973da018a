// Albedo + SH lighting of a face from one image and its normal map (DESIGN §3 "sh, albedo").
//
// Model: a Lambertian face under distant lighting, I_c = ρ_c · s_c with the shading
// s_c = B(n)·L_c of DESIGN §4 (lambert9 basis, camera space: +x image right, +y up, +z towards
// the viewer), solved per channel c ∈ {R, G, B} of a *linear* image in the working space. The
// separation of ρ and s from one image has a scale ambiguity per channel; each method documents
// how it fixes it.
//
// Methods:
//  - AlbedoMethod::Thesis — Algorithm 1 of the seed thesis (Ch. 3.2, after Zou et al. and Suh et
//    al.), exactly as its appendix code runs it, on UNIT normals: ρ0 = mean face intensity;
//    L0 = argmin ‖I − ρ0·B·L‖²; then `iterations` times { ρ̂ = clamp(I / (B·L), 0, 1); ρ = ρ̂ if
//    ρ̂ < e, else α·ρ̂ + (1 − α)·ρ_prev with α = 1 − (ρ̂ − e)/(1 − e); L = argmin ‖I − ρ·B·L‖² },
//    and, as the appendix code does after its loop, one last albedo update against the final L.
//    So iterations = 2 (the thesis's "at least two") solves the lighting 3 times and updates the
//    albedo 3 times; the albedo of the docs/REFERENCE_FIGURES.md script (two albedo updates) is
//    iterations = 1 here. Scale: that of the thesis (mean of B·L0 over the face = 1; ρ ≤ 1).
//    Where B·L ≤ 1e-6, ρ̂ = 0 (the appendix's clamp of a negative ratio, without its NaN at 0).
//  - AlbedoMethod::Robust (the default) — measured better on Extended Yale B (bench/yale):
//      1. the lighting is solved only on pixels the model can explain: not saturated (any channel
//         ≥ `saturation`), not near-black (< `black_level`), not grazing (N.Z < `grazing_nz`);
//      2. on a subsampled grid (`stride`), optionally against a robust low-frequency version of
//         the image: the median of each channel over a window of `median_window`·sqrt(face
//         pixels) (Suh et al.'s median-filter idea: shading explains the smooth part, albedo
//         keeps the detail). Off by default: it helps with exact (photometric-stereo) normals
//         but costs 0.0015 on the fitted geometry of the real pipeline (bench/accuracy);
//      3. the light is constrained to be physically realisable: a non-negative combination of an
//         ambient term and directional lights (`light_directions` on the sphere with direction z ≥
//         `light_min_z`), found by non-negative least squares (Lawson & Hanson) on the 9×9 normal
//         equations; this removes the 1/z/z² ambiguity of faces, whose normals cover a cap only;
//      4. iteratively reweighted (`robust_iterations`, Tukey biweight with c = `tukey_c` times the
//         MAD scale of log(I / s)): hair, cast shadows, highlights leave the solve;
//      5. ρ = I / s, clamped to [0, exp(median + `highlight_sigma`·σ)] of the face's log albedo
//         (specular highlights do not become albedo); where s ≤ 1e-3 (attached shadow), the
//         face's median albedo.
//    Scale: L_c is normalised so that the mean shading over the face is 1 in each channel (so the
//    albedo is close to the image intensity, as in the thesis's initialisation); the light's
//    colour therefore goes into the albedo, as it must with one image.
//    Extended Yale B, mean si-RMSE of 28 relit targets over 4 subjects (docs/accuracy.md,
//    scripts/accuracy.sh): through the real pipeline (fitted geometry) thesis 0.0969, default
//    0.0953 (identity 0.1324); on photometric-stereo normals thesis 0.0844, default 0.0727.
//    The defaults median_window = 0, highlight_sigma = 1.5 and robust_iterations = 2 were chosen
//    on that sweep (before: 0.14, 2.5 and 8, which gave 0.1013 through the pipeline and 0.0716 on
//    PS normals). With a light learned from another person's photo, thesis 0.1146, default 0.1190.
//
// Conditioning: the normal matrix BᵀWB of every lighting solve is accumulated in double through
// parallel_reduce (bit-identical for any thread count; never a dense pixels×9 QR). Its condition
// number (eigenvalue ratio) is recorded per channel. When it exceeds `max_condition`, the solve
// falls back (with a warning) to order 1, then order 0 (`Fallback::LowerOrder`), or adds the
// Tikhonov ridge that brings the condition number down to max_condition (`Fallback::Tikhonov`).
// With fewer than `min_solve_pixels` usable pixels, order 2 is not attempted (order 1 needs a
// quarter of them, order 0 one). The Robust method, when nearly every pixel is excluded
// (saturated, black), solves on all face pixels instead, with a warning. Non-finite input pixels
// are ignored (albedo and confidence 0). No output is ever NaN or Inf.
//
// confidence.Y ∈ [0, 1] (DESIGN §5): the product of factors that fall to 0 where the model does
// not explain the pixel: saturation (any input channel ≥ `saturation`), near-black input,
// grazing normals, predicted shading near 0, robust residual of log(ρ̂) against the face's albedo
// distribution (cast shadows: the shading predicts light but the pixel is dark; highlights) and the
// relative residual |I − ρ·s| / I left by clamping.
#pragma once

#include <facerelight/export.h>
#include <facerelight/sh.h>

#include <array>
#include <cstddef>
#include <string>

namespace facerelight {

enum class AlbedoMethod { Thesis, Robust };

/// "thesis" | "robust" (also "default" for Robust). Throws Error on anything else.
FACERELIGHT_API AlbedoMethod albedo_method_from_name(const std::string& name);
FACERELIGHT_API const char* albedo_method_name(AlbedoMethod method);

struct AlbedoOptions {
    AlbedoMethod method = AlbedoMethod::Robust;
    /// SH order of the lighting: 1 (4 terms, band 2 stored as 0) or 2 (9 terms).
    int order = 2;
    /// Thesis: the loop count of Algorithm 1 (see above; ≥ 0, the thesis uses 2).
    int iterations = 2;
    /// Thesis: the blend threshold e of Algorithm 1.
    float e = 0.75f;

    /// Pixels with mask > mask_threshold (and finite input, non-zero normal) are face pixels used
    /// in solves; outputs are written wherever mask > 0. With mask_as_weight, the mask value is
    /// also the weight of the pixel in the solves.
    float mask_threshold = 0.5f;
    bool mask_as_weight = false;

    /// Exclusions from the Robust lighting solve; also drive the confidence of both methods.
    float saturation = 0.98f;   // any channel ≥ this: saturated
    float black_level = 0.03f;  // a channel < this: near-black (for display-range linear data)
    float grazing_nz = 0.2f;    // N.Z below this: grazing

    /// Robust: IRLS passes after the first solve, and the Tukey constant in MAD units.
    int robust_iterations = 2;
    float tukey_c = 4.685f;
    /// Robust: median window as a fraction of sqrt(face pixel count); 0 (the default) disables the
    /// prefilter (0.14 was the earlier default, see above).
    float median_window = 0.0f;
    /// Lighting solve on every stride-th pixel in x and y; 0 = automatic for Robust (smallest
    /// stride giving at most max_solve_pixels grid pixels), 1 for Thesis.
    int stride = 0;
    int max_solve_pixels = 4096;
    /// Robust: physically realisable light (non-negative ambient + directional lights). false:
    /// plain (weighted) least squares.
    bool nonnegative_light = true;
    int light_directions = 256;  // Fibonacci-sphere samples before the z cut
    float light_min_z = -0.25f;  // lights behind the face beyond this cannot light it
    /// Robust: albedo upper clamp in robust σ of log albedo above the median; 0 disables.
    float highlight_sigma = 1.5f;

    /// Conditioning and fallbacks (both methods).
    enum class Fallback { LowerOrder, Tikhonov };
    double max_condition = 1e6;
    Fallback fallback = Fallback::LowerOrder;
    /// Tikhonov ridge λ·trace(M)/terms always added to the normal matrix when > 0.
    double regularization = 0.0;
    int min_solve_pixels = 64;
};

struct AlbedoTimings {
    double prepare_ms = 0;     // validity, unit normals, exclusions
    double grid_ms = 0;        // subsampling and median prefilter (Robust)
    double lighting_ms = 0;    // normal equations, solves, IRLS
    double albedo_ms = 0;      // shading and albedo images
    double confidence_ms = 0;  // confidence.Y
    double total_ms = 0;
};

struct AlbedoResult {
    ShLight light;
    /// Condition number of BᵀWB of the final lighting solve (of the requested order, before any
    /// regularisation or fallback), per channel, and the worst (facerelight:shCondition). 1e30
    /// stands for singular.
    std::array<double, 3> condition{};
    double worst_condition = 0;
    /// The order actually solved (0, 1 or 2) per channel, and whether any fallback (lower order or
    /// Tikhonov) was used; `warning` says why (empty when none).
    std::array<int, 3> order_used{};
    bool fallback_used = false;
    std::string warning;
    /// Thesis: loop iterations run. Robust: IRLS passes run (max over channels).
    int iterations = 0;
    int stride = 1;
    std::size_t face_pixels = 0;   // mask > threshold and valid
    std::size_t solve_pixels = 0;  // used in the final lighting solve (max over channels)
    AlbedoTimings timings;
};

/// Non-owning planar inputs: `count` = width × height pixels, row-major, top row first.
struct AlbedoInputs {
    const float* rgb[3] = {nullptr, nullptr, nullptr};     // linear working-space R, G, B
    const float* normal[3] = {nullptr, nullptr, nullptr};  // camera-space N.X, N.Y, N.Z
    const float* mask = nullptr;  // coverage in [0, 1]; nullptr: every pixel with a normal
    std::size_t count = 0;
    int width = 0, height = 0;
    /// Image position of input pixel (0, 0) when the inputs are a crop of a larger image (e.g.
    /// the face's box): the solve grid (`stride`) sits on image multiples of the stride, so a
    /// crop that holds every pixel with mask > 0 solves on the same pixels as the whole frame.
    int x0 = 0, y0 = 0;
};

/// Non-owning planar outputs (count floats each): albedo.R/G/B, shading.R/G/B, confidence.Y.
/// Written everywhere: 0 where mask ≤ 0 or the input is unusable. Any pointer may be nullptr.
struct AlbedoOutputs {
    float* albedo[3] = {nullptr, nullptr, nullptr};
    float* shading[3] = {nullptr, nullptr, nullptr};
    float* confidence = nullptr;
};

/// Estimates the lighting, albedo, shading and confidence of a face. Throws Error on
/// inconsistent sizes, missing inputs or invalid options.
FACERELIGHT_API AlbedoResult estimate_albedo(const AlbedoOutputs& dst, const AlbedoInputs& src,
                                             const AlbedoOptions& options = {});

}  // namespace facerelight
