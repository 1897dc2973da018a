// The scale-invariant RMSE of the Yale protocol (shared/docs/REFERENCE_FIGURES.md), shared by the
// Yale, refinement and accuracy benchmarks: sqrt(mean((s·a − b)²)) with s = Σab / Σaa, the
// least-squares scale of the estimate `a` onto the reference `b` (0 for an empty list).
#pragma once

#include <cmath>
#include <vector>

namespace facerelight::bench {

inline double si_rmse(const std::vector<double>& a, const std::vector<double>& b)
{
    double ab = 0, aa = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        ab += a[i] * b[i];
        aa += a[i] * a[i];
    }
    const double scale = aa > 0 ? ab / aa : 0.0;
    double e = 0;
    for (std::size_t i = 0; i < a.size(); ++i) e += (scale * a[i] - b[i]) * (scale * a[i] - b[i]);
    return a.empty() ? 0.0 : std::sqrt(e / double(a.size()));
}

}  // namespace facerelight::bench
