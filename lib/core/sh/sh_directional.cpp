// Projection of a directional light onto the basis of DESIGN §4.
//
// The clamped cosine max(0, n·l) has the SH expansion Σ A_l Y_lm(l) Y_lm(n) with A_0 = π,
// A_1 = 2π/3, A_2 = π/4 (Ramamoorthi & Hanrahan 2001). Our basis already contains A_1·Y_1m and
// A_2·Y_2m, and band 0 lacks A_0, so the coefficients are [π·Y_00(l), Y_1m(l), Y_2m(l)].
#include "sh/sh_real.h"

#include <facerelight/sh.h>

#include <cmath>

namespace facerelight {

ShLight sh_directional(const Eigen::Vector3f& direction, const Eigen::Vector3f& rgb,
                       float intensity)
{
    Eigen::Vector3d l = direction.cast<double>();
    const double len = l.norm();
    ShLight out;
    if (!(len > 0.0) || !std::isfinite(len)) return out;
    l /= len;
    double coeff[9];
    sh_detail::real_sh9(l.x(), l.y(), l.z(), coeff);
    coeff[0] *= sh_detail::kPi;
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 9; ++k)
            out.at(c, k) = float(double(intensity) * double(rgb[c]) * coeff[k]);
    return out;
}

}  // namespace facerelight
