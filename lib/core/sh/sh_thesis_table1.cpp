// The seed thesis's encoded-normal SH convention (its Table 1) ↔ our basis; see sh_convert.h.
//
// The thesis's appendix A.2 writes the normal map as colourbuffer = (blue, green, red) =
// (min(|n′_z|, 1), (clamp(n′_y) + 1)/2, (clamp(n′_x) + 1)/2) and A.1 reads (nx, ny, nz) =
// colourbuffer[0..2] into the constants of DESIGN §4. n′ is screen-space (y down): n′_x = n_x,
// n′_y = −n_y, n′_z = n_z ≥ 0 on the front hemisphere.
#include "sh/sh_basis_map.h"

#include <facerelight/sh_convert.h>

#include <cmath>

namespace facerelight {

namespace {

using namespace sh_detail;

void thesis_basis(double x, double y, double z, double out[9])
{
    sh_basis(std::abs(z), 0.5 * (1.0 - y), 0.5 * (1.0 + x), out);
}

const ShBasisFit& thesis_fit()
{
    static const ShBasisFit fit = fit_sh_basis_map(&thesis_basis, ShDomain::FrontHemisphere);
    return fit;
}

}  // namespace

Eigen::Matrix<double, 9, 9> sh_thesis_table1_matrix()
{
    return thesis_fit().to_ours;
}

ShLight sh_from_thesis_table1(const std::array<float, 27>& thesis)
{
    return to_light(map_rows(thesis_fit().to_ours, to_double(thesis)));
}

std::array<float, 27> sh_to_thesis_table1(const ShLight& light)
{
    return to_float(map_rows(thesis_fit().from_ours, to_double(light.c)));
}

}  // namespace facerelight
