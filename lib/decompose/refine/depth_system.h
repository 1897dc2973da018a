// The depth update of the geometry refinement (refine.h, step 3): the Gauss–Newton system of the
// height change d on the corners of the solve grid, assembled with a fixed sparsity pattern and
// solved with Eigen's SimplicialLDLT (analysed once, factorised per step).
#pragma once

#include "refine/refine_grid.h"

#include <facerelight/export.h>
#include <facerelight/refine.h>
#include <facerelight/sh.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace facerelight::refine_detail {

/// What a depth step needs besides the geometry: per cell the albedo of each channel and the
/// data weight, the lighting and the intensity scale Ī (mean face intensity).
struct ShadingModel {
    std::array<std::vector<float>, 3> albedo;
    std::vector<float> weight;
    ShLight light;
    double intensity_scale = 1.0;
};

class FACERELIGHT_API DepthSystem {
public:
    /// Indexes the free corners (all four neighbouring cells are face cells) and builds the
    /// regulariser λ_s·F²·LᵀL + λ_0/F²·diag(μ) (L the 5-point Laplacian at every corner that is
    /// free or has a free 4-neighbour; μ = 1 + 1e4·(1 − smoothstep(0, band, dist))² with dist the
    /// corner's distance to the matte edge) and the pattern of the full system.
    DepthSystem(const Grid& grid, const RefineOptions& options, float band_px);
    ~DepthSystem();
    DepthSystem(const DepthSystem&) = delete;
    DepthSystem& operator=(const DepthSystem&) = delete;

    int unknowns() const;
    /// The height change per corner in grid px (pixels / step), 0 at fixed corners.
    const std::vector<double>& change() const;
    /// Unit normals of the face cells for the current change (0 outside the face).
    void cell_normals(std::array<std::vector<float>, 3>& normal) const;
    /// Weighted RMS of (ρ_c·s_c − I_c) / Ī over the cells with weight > 0 (0 if none).
    double residual(const ShadingModel& model) const;
    /// One damped Gauss–Newton step of E(d) (refine.h). Adds to the timings.
    void step(const ShadingModel& model, double damping, RefineTimings& timings);
    /// "SimplicialLDLT", or "ConjugateGradient" once a factorisation failed.
    const std::string& solver() const;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace facerelight::refine_detail
