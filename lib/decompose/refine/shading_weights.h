// The albedo step and the data weights of the geometry refinement (refine.h, step 2): a smooth
// local least-squares albedo, the robust weight of albedo features it cannot explain, and the
// albedo-edge weight.
#pragma once

#include "refine/refine_grid.h"

#include <facerelight/export.h>
#include <facerelight/sh.h>

#include <array>
#include <vector>

namespace facerelight::refine_detail {

using Planes = std::array<std::vector<float>, 3>;

/// With a known albedo (Grid::albedo): the weighted least-squares SH lighting of
/// I_c = ρ_c · B(n)·L_c over the face cells with weight > 0 (known_albedo_light.cpp).
FACERELIGHT_API ShLight known_albedo_light(const Grid& grid, const Planes& normal,
                                           const std::vector<float>& weight);

/// Shading s_c = B(n)·L_c of the face cells (0 elsewhere).
Planes cell_shading(const Grid& grid, const Planes& normal, const ShLight& light);

/// ρ_c = G_σ∗(w·I_c·s_c) / G_σ∗(w·s_c²) over the face cells (σ in cells), pulled toward the
/// face's global least-squares albedo where the local weight is small (1% of its mean), so that
/// regions without usable pixels get the face's albedo. 0 outside the face.
FACERELIGHT_API Planes smooth_albedo(const Grid& grid, const Planes& shading,
                                     const std::vector<float>& weight, double sigma);

/// Cauchy weight 1 / (1 + ((r − m) / (scale·σ))²) of r = log(Σ_c I_c / Σ_c ρ_c·s_c) per face cell,
/// with m the median and σ = 1.4826 × the median absolute deviation of r over the cells whose
/// `base` weight is > 0 (σ floored at `floor`); 1 where r is undefined (no signal either way);
/// scale ≤ 0: all 1.
FACERELIGHT_API std::vector<float> robust_weights(const Grid& grid, const Planes& albedo,
                                                  const Planes& shading,
                                                  const std::vector<float>& base, float scale,
                                                  float floor);

/// 1 / (1 + (g / scale)²) with g the larger of the gradient magnitudes (centred differences per
/// cell) of log(Σ_c I_c / Σ_c s_c) and of the log chromaticity log(I_c / Σ I). scale ≤ 0: all 1.
FACERELIGHT_API std::vector<float> albedo_edge_weights(const Grid& grid, const Planes& shading,
                                                       float scale);

}  // namespace facerelight::refine_detail
