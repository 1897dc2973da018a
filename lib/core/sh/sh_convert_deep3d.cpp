// Deep3DFaceRecon (Deng et al. 2019) ↔ our SH basis; definitions and frame in sh_convert.h.
#include "sh/sh_basis_map.h"
#include "sh/sh_real.h"

#include <facerelight/sh_convert.h>

#include <cmath>

namespace facerelight {

namespace {

using namespace sh_detail;

// compute_color's default init_lit, added to k = 0 of every row before shading.
constexpr double kInitLit = 0.8;

// models/bfm.py compute_color's Y; its normal frame is ours (x right, y up, z to the camera).
void deep3d_basis(double x, double y, double z, double out[9])
{
    const double a[3] = {kPi, 2.0 * kPi / std::sqrt(3.0), 2.0 * kPi / std::sqrt(8.0)};
    const double c[3] = {1.0 / std::sqrt(4.0 * kPi), std::sqrt(3.0) / std::sqrt(4.0 * kPi),
                         3.0 * std::sqrt(5.0) / std::sqrt(12.0 * kPi)};
    out[0] = a[0] * c[0];
    out[1] = -a[1] * c[1] * y;
    out[2] = a[1] * c[1] * z;
    out[3] = -a[1] * c[1] * x;
    out[4] = a[2] * c[2] * x * y;
    out[5] = -a[2] * c[2] * y * z;
    out[6] = 0.5 * a[2] * c[2] / std::sqrt(3.0) * (3.0 * z * z - 1.0);
    out[7] = -a[2] * c[2] * x * z;
    out[8] = 0.5 * a[2] * c[2] * (x * x - y * y);
}

const ShBasisFit& deep3d_fit()
{
    static const ShBasisFit fit = fit_sh_basis_map(&deep3d_basis, ShDomain::Sphere);
    return fit;
}

}  // namespace

ShLight sh_from_deep3d(const std::array<float, 27>& gamma, Deep3dGamma kind)
{
    std::array<double, 27> rows = to_double(gamma);
    if (kind == Deep3dGamma::NetworkOutput)
        for (std::size_t c = 0; c < 3; ++c) rows[c * 9] += kInitLit;
    return to_light(map_rows(deep3d_fit().to_ours, rows));
}

std::array<float, 27> sh_to_deep3d(const ShLight& light, Deep3dGamma kind)
{
    std::array<double, 27> rows = map_rows(deep3d_fit().from_ours, to_double(light.c));
    if (kind == Deep3dGamma::NetworkOutput)
        for (std::size_t c = 0; c < 3; ++c) rows[c * 9] -= kInitLit;
    return to_float(rows);
}

}  // namespace facerelight
