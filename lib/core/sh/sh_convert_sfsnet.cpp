// SfSNet (Sengupta et al. 2018) ↔ our SH basis; definitions and frame documented in sh_convert.h.
#include "sh/sh_basis_map.h"
#include "sh/sh_real.h"

#include <facerelight/sh_convert.h>

#include <cmath>

namespace facerelight {

namespace {

using namespace sh_detail;

// functions/normal_harmonics.m with lambertian_attenuation(3) = π·[1, 2/3, 1/4], evaluated at
// the normal given in our frame.
void sfsnet_basis(double x, double y, double z, double out[9])
{
    // Our frame → SfSNet's: X = −y (image down), Y = x (image right), Z = z (towards the viewer).
    const double nx = -y, ny = x, nz = z;
    const double a0 = kPi, a1 = kPi * 2.0 / 3.0, a2 = kPi / 4.0;
    const double band1 = a1 * std::sqrt(3.0 / (4.0 * kPi));
    const double c20 = a2 * 0.5 * std::sqrt(5.0 / (4.0 * kPi));
    const double c21 = a2 * 3.0 * std::sqrt(5.0 / (12.0 * kPi));
    const double c22 = a2 * 3.0 * std::sqrt(5.0 / (48.0 * kPi));
    out[0] = a0 / std::sqrt(4.0 * kPi);
    out[1] = band1 * nz;
    out[2] = band1 * nx;
    out[3] = band1 * ny;
    out[4] = c20 * (2.0 * nz * nz - nx * nx - ny * ny);
    out[5] = c21 * nx * nz;
    out[6] = c21 * ny * nz;
    out[7] = c22 * (nx * nx - ny * ny);
    out[8] = c21 * nx * ny;
}

const ShBasisFit& sfsnet_fit()
{
    static const ShBasisFit fit = fit_sh_basis_map(&sfsnet_basis, ShDomain::Sphere);
    return fit;
}

}  // namespace

ShLight sh_from_sfsnet(const std::array<float, 27>& sfsnet)
{
    return to_light(map_rows(sfsnet_fit().to_ours, to_double(sfsnet)));
}

std::array<float, 27> sh_to_sfsnet(const ShLight& light)
{
    return to_float(map_rows(sfsnet_fit().from_ours, to_double(light.c)));
}

}  // namespace facerelight
