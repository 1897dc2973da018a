// Least-squares fit of the 9×9 map from a foreign SH basis to ours (see sh_basis_map.h).
#include "sh/sh_basis_map.h"

#include "sh/sh_real.h"

#include <facerelight/error.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace facerelight::sh_detail {

namespace {

// 1024 samples: far more than the 9 unknowns, evenly spread (golden-angle spiral in z).
constexpr int kSamples = 1024;

}  // namespace

ShBasisFit fit_sh_basis_map(ForeignBasis foreign, ShDomain domain)
{
    Eigen::MatrixXd b(kSamples, 9), f(kSamples, 9);
    const double golden = kPi * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < kSamples; ++i) {
        const double t = (i + 0.5) / kSamples;
        const double z = domain == ShDomain::Sphere ? 1.0 - 2.0 * t : t;
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        const double x = r * std::cos(golden * i), y = r * std::sin(golden * i);
        double ours[9], theirs[9];
        sh_basis(x, y, z, ours);
        foreign(x, y, z, theirs);
        for (int k = 0; k < 9; ++k) {
            b(i, k) = ours[k];
            f(i, k) = theirs[k];
        }
    }
    ShBasisFit fit;
    fit.to_ours = b.colPivHouseholderQr().solve(f);
    fit.max_residual = (b * fit.to_ours - f).cwiseAbs().maxCoeff();
    if (!(fit.max_residual < 1e-9))
        throw Error("SH basis conversion: foreign basis is not a degree-2 polynomial basis");
    fit.from_ours = fit.to_ours.inverse();
    return fit;
}

std::array<double, 27> map_rows(const ShMatrix9d& m, const std::array<double, 27>& rows)
{
    std::array<double, 27> out{};
    for (int c = 0; c < 3; ++c)
        for (int i = 0; i < 9; ++i) {
            double s = 0.0;
            for (int k = 0; k < 9; ++k) s += m(i, k) * rows[std::size_t(c * 9 + k)];
            out[std::size_t(c * 9 + i)] = s;
        }
    return out;
}

std::array<double, 27> to_double(const std::array<float, 27>& rows)
{
    std::array<double, 27> out{};
    for (std::size_t i = 0; i < 27; ++i) out[i] = rows[i];
    return out;
}

ShLight to_light(const std::array<double, 27>& rows)
{
    ShLight out;
    for (std::size_t i = 0; i < 27; ++i) out.c[i] = float(rows[i]);
    return out;
}

std::array<float, 27> to_float(const std::array<double, 27>& rows)
{
    std::array<float, 27> out{};
    for (std::size_t i = 0; i < 27; ++i) out[i] = float(rows[i]);
    return out;
}

}  // namespace facerelight::sh_detail
