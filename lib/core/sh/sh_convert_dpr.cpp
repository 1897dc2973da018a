// DPR (Zhou et al. 2019) ↔ our SH basis; definitions and frame documented in sh_convert.h.
#include "sh/sh_basis_map.h"
#include "sh/sh_real.h"

#include <facerelight/sh_convert.h>

#include <cmath>

namespace facerelight {

namespace {

using namespace sh_detail;

// utils_SH.py SH_basis, evaluated at the normal given in our frame.
void dpr_basis(double x, double y, double z, double out[9])
{
    // Our frame → DPR's: X = x (right), Y = −z (away from the viewer), Z = y (up).
    const double nx = x, ny = -z, nz = y;
    const double att[3] = {kPi, kPi * 2.0 / 3.0, kPi / 4.0};
    const double sp = std::sqrt(kPi);
    out[0] = 0.5 / sp * att[0];
    out[1] = std::sqrt(3.0) / 2.0 / sp * ny * att[1];
    out[2] = std::sqrt(3.0) / 2.0 / sp * nz * att[1];
    out[3] = std::sqrt(3.0) / 2.0 / sp * nx * att[1];
    out[4] = std::sqrt(15.0) / 2.0 / sp * ny * nx * att[2];
    out[5] = std::sqrt(15.0) / 2.0 / sp * ny * nz * att[2];
    out[6] = std::sqrt(5.0) / 4.0 / sp * (3.0 * nz * nz - 1.0) * att[2];
    out[7] = std::sqrt(15.0) / 2.0 / sp * nx * nz * att[2];
    out[8] = std::sqrt(15.0) / 4.0 / sp * (nx * nx - ny * ny) * att[2];
}

const ShBasisFit& dpr_fit()
{
    static const ShBasisFit fit = fit_sh_basis_map(&dpr_basis, ShDomain::Sphere);
    return fit;
}

}  // namespace

ShLight sh_from_dpr(const std::array<float, 27>& dpr)
{
    return to_light(map_rows(dpr_fit().to_ours, to_double(dpr)));
}

ShLight sh_from_dpr_gray(const std::array<float, 9>& dpr)
{
    std::array<float, 27> rows{};
    for (std::size_t c = 0; c < 3; ++c)
        for (std::size_t k = 0; k < 9; ++k) rows[c * 9 + k] = dpr[k];
    return sh_from_dpr(rows);
}

std::array<float, 27> sh_to_dpr(const ShLight& light)
{
    return to_float(map_rows(dpr_fit().from_ours, to_double(light.c)));
}

}  // namespace facerelight
