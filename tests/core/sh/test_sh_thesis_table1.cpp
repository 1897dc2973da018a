// The thesis's Table 1 ("Under Light") in our basis (DESIGN §4).
#include <facerelight/sh.h>
#include <facerelight/sh_convert.h>

#include <gtest/gtest.h>

#include <cmath>

#include "sh_test_util.h"

using namespace facerelight;

namespace {

// The thesis's shading formula, written from its appendix: the normal map holds, as colour
// channels (0, 1, 2) = (blue, green, red) = (|n′_z|, (1 + n′_y)/2, (1 + n′_x)/2) of the
// screen-space normal n′ = (n_x, −n_y, n_z) (image y down), and A.1 evaluates DESIGN §4's
// constants on (nx, ny, nz) = channels (0, 1, 2).
double thesis_shading(const Eigen::Vector3d& n, const float* row)
{
    const Eigen::Vector3d screen(n.x(), -n.y(), n.z());
    const double nx = std::abs(screen.z()), ny = (1 + screen.y()) / 2, nz = (1 + screen.x()) / 2;
    const double b[9] = {0.282094792,
                         1.02332671 * nz,
                         1.02332671 * ny,
                         1.02332671 * nx,
                         0.247707956 * (3 * nz * nz - 1),
                         0.858085531 * (ny * nz),
                         0.858085531 * (nx * nz),
                         0.858085531 * (nx * ny),
                         0.429042765 * (nx * nx - ny * ny)};
    double s = 0;
    for (int k = 0; k < 9; ++k) s += b[k] * row[k];
    return s;
}

}  // namespace

TEST(ShThesisTable1, MatrixReproducesTheThesisFormulaOnTheFrontHemisphere)
{
    const Eigen::Matrix<double, 9, 9> m = sh_thesis_table1_matrix();
    const ShLight converted = sh_from_thesis_table1(kThesisTable1UnderLight);
    for (const auto& n : test::random_normals(10000, 21, true)) {
        double b[9];
        sh_basis(n.x(), n.y(), n.z(), b);
        for (int c = 0; c < 3; ++c) {
            const float* row = kThesisTable1UnderLight.data() + c * 9;
            const double expected = thesis_shading(n, row);
            Eigen::Matrix<double, 9, 1> t;
            for (int k = 0; k < 9; ++k) t[k] = row[k];
            const Eigen::Matrix<double, 9, 1> ours = m * t;
            double s = 0;
            for (int k = 0; k < 9; ++k) s += b[k] * ours[k];
            ASSERT_LE(std::abs(s - expected), 1e-6 * std::max(std::abs(expected), 1e-3))
                << "channel " << c << " n = " << n.transpose();
            // The float ShLight carries it to float precision.
            ASSERT_NEAR(converted.shade(c, float(n.x()), float(n.y()), float(n.z())), expected,
                        1e-5 * std::max(std::abs(expected), 1.0));
        }
    }
}

TEST(ShThesisTable1, UnderLightRowsOfDesign)
{
    // clang-format off
    const float expected[27] = {
        4.1309f, -0.4937f, -0.2772f, -0.2990f, 1.4283f, -0.9375f, 0.4474f,  0.0417f, -0.3957f,
        3.4486f, -0.2012f, -0.1802f, -0.2260f, 1.2600f, -0.9362f, 0.3572f, -0.0480f, -0.3579f,
        2.5653f,  0.3345f, -0.2653f, -0.1912f, 0.4575f, -0.5206f, 0.2904f, -0.0350f, -0.2362f};
    // clang-format on
    const ShLight under = sh_from_thesis_table1(kThesisTable1UnderLight);
    for (std::size_t i = 0; i < 27; ++i)
        EXPECT_NEAR(under.c[i], expected[i], 5.01e-5f) << "coefficient " << i;
}

TEST(ShThesisTable1, LitFromBelow)
{
    const ShLight under = sh_from_thesis_table1(kThesisTable1UnderLight);
    const float h = std::sqrt(0.5f);
    // Tilted 45° down (0, −h, h) vs 45° up (0, h, h), red channel: ≈ 1.67 vs ≈ 0.47.
    EXPECT_NEAR(under.shade(0, 0, -h, h), 1.6726f, 5e-4f);
    EXPECT_NEAR(under.shade(0, 0, h, h), 0.4671f, 5e-4f);
    // The same from the thesis formula directly: the map is not needed to see it.
    EXPECT_NEAR(thesis_shading(Eigen::Vector3d(0, -h, h), kThesisTable1UnderLight.data()), 1.6726,
                5e-4);
}

TEST(ShThesisTable1, RoundTrip)
{
    const std::array<float, 27> back =
        sh_to_thesis_table1(sh_from_thesis_table1(kThesisTable1UnderLight));
    for (std::size_t i = 0; i < 27; ++i) EXPECT_NEAR(back[i], kThesisTable1UnderLight[i], 2e-5f);
    // A directional light expressed in the thesis's encoding shades the same front normals.
    const ShLight d = sh_directional(Eigen::Vector3f(0.3f, 0.4f, 0.866f));
    const std::array<float, 27> t = sh_to_thesis_table1(d);
    for (const auto& n : test::random_normals(200, 4, true))
        ASSERT_NEAR(thesis_shading(n, t.data()),
                    d.shade(0, float(n.x()), float(n.y()), float(n.z())), 2e-5);
}
