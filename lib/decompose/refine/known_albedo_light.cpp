// The lighting of the geometry refinement when the albedo is known (shading_weights.h): the
// weighted least-squares SH lighting of I_c = ρ_c · B(n) · L_c over the face cells.
#include "refine/shading_weights.h"

#include <Eigen/Dense>

#include <cmath>

namespace facerelight::refine_detail {

ShLight known_albedo_light(const Grid& grid, const Planes& normal, const std::vector<float>& weight)
{
    ShLight light;
    for (int c = 0; c < 3; ++c) {
        Eigen::Matrix<double, 9, 9> A = Eigen::Matrix<double, 9, 9>::Zero();
        Eigen::Matrix<double, 9, 1> b = Eigen::Matrix<double, 9, 1>::Zero();
        double sum_w = 0;
        for (std::size_t i = 0; i < grid.cells(); ++i) {  // fixed order: deterministic
            const double w = weight[i];
            if (!grid.face[i] || !(w > 0)) continue;
            const double rho = grid.albedo[std::size_t(c)][i];
            double basis[9];
            sh_basis<double>(normal[0][i], normal[1][i], normal[2][i], basis);
            Eigen::Map<const Eigen::Matrix<double, 9, 1>> row(basis);
            A.noalias() += (w * rho * rho) * row * row.transpose();
            b.noalias() += (w * rho * grid.rgb[std::size_t(c)][i]) * row;
            sum_w += w;
        }
        if (!(sum_w > 0)) continue;
        // A small ridge (relative to the mean diagonal) keeps directions the face's normals do
        // not span (a frontal face says little about light from behind) at zero.
        const double ridge = 1e-6 * A.trace() / 9.0;
        A.diagonal().array() += ridge > 0 ? ridge : 1e-12;
        const Eigen::Matrix<double, 9, 1> x = A.ldlt().solve(b);
        for (int k = 0; k < 9; ++k)
            if (std::isfinite(x[k])) light.at(c, k) = float(x[k]);
    }
    return light;
}

}  // namespace facerelight::refine_detail
