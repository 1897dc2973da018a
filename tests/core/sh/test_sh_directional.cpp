// Directional lights against a brute-force projection of the clamped cosine, and the error
// bounds of DESIGN §4.
#include <facerelight/sh.h>

#include <gtest/gtest.h>

#include <cmath>

#include "sh_test_util.h"

using namespace facerelight;

namespace {

constexpr double kPi = 3.14159265358979323846;

// f_lm = ∫ max(0, n·l) Y_lm(n) dω by the midpoint rule on a θ×φ grid (weights sinθ·dθ·dφ).
std::array<double, 9> project_clamped_cosine(const Eigen::Vector3d& l)
{
    const int nt = 720, np = 1440;
    std::array<double, 9> f{};
    for (int i = 0; i < nt; ++i) {
        const double t = (i + 0.5) * kPi / nt;
        const double w = std::sin(t) * (kPi / nt) * (2 * kPi / np);
        for (int j = 0; j < np; ++j) {
            const double p = (j + 0.5) * 2 * kPi / np;
            const Eigen::Vector3d n(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p),
                                    std::cos(t));
            const double v = std::max(0.0, n.dot(l));
            if (v == 0.0) continue;
            double y[9];
            test::textbook_sh9(n.x(), n.y(), n.z(), y);
            for (int k = 0; k < 9; ++k) f[std::size_t(k)] += w * v * y[k];
        }
    }
    return f;
}

struct ErrorStats {
    double max = 0, rms = 0;
};

// 9-term shading − max(0, n·l) over `normals` (uniform area samples).
ErrorStats clamped_cosine_error(const ShLight& light, const Eigen::Vector3d& l,
                                const std::vector<Eigen::Vector3d>& normals)
{
    ErrorStats s;
    for (const auto& n : normals) {
        const double e =
            light.shade(0, float(n.x()), float(n.y()), float(n.z())) - std::max(0.0, n.dot(l));
        s.max = std::max(s.max, std::abs(e));
        s.rms += e * e;
    }
    s.rms = std::sqrt(s.rms / double(normals.size()));
    return s;
}

}  // namespace

TEST(ShDirectional, MatchesNumericalProjectionOfClampedCosine)
{
    for (const auto& l0 : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.3, -0.5, 0.8),
                           Eigen::Vector3d(-0.9, 0.2, -0.4)}) {
        const Eigen::Vector3d l = l0.normalized();
        const std::array<double, 9> f = project_clamped_cosine(l);
        const ShLight light = sh_directional(l.cast<float>());
        // Band 0 of our basis is Y_00, bands 1, 2 are A_l·Y_lm with A_1 = 2π/3, A_2 = π/4, so
        // the coefficients are f_00, f_1m / A_1, f_2m / A_2.
        const double a[9] = {1,       2 * kPi / 3, 2 * kPi / 3, 2 * kPi / 3, kPi / 4,
                             kPi / 4, kPi / 4,     kPi / 4,     kPi / 4};
        for (int k = 0; k < 9; ++k) EXPECT_NEAR(light.at(0, k), f[std::size_t(k)] / a[k], 2e-5);
        // And its shading is the 9-term SH expansion Σ f_lm Y_lm(n).
        for (const auto& n : test::random_normals(200, 2, false)) {
            double y[9], s = 0;
            test::textbook_sh9(n.x(), n.y(), n.z(), y);
            for (int k = 0; k < 9; ++k) s += f[std::size_t(k)] * y[k];
            ASSERT_NEAR(light.shade(0, float(n.x()), float(n.y()), float(n.z())), s, 5e-5);
        }
    }
}

TEST(ShDirectional, ErrorBoundsOverTheSphereAndTheFrontHemisphere)
{
    const auto sphere = test::random_normals(400000, 17, false);
    const auto front = test::random_normals(200000, 18, true);
    for (const auto& ae :
         {std::array<float, 2>{0, 0}, std::array<float, 2>{40, 35}, std::array<float, 2>{-90, 0},
          std::array<float, 2>{150, 10}, std::array<float, 2>{105, -40}}) {
        const Eigen::Vector3f l = direction_from_azimuth_elevation(ae[0], ae[1]);
        const float k = 2.5f;
        const ShLight light = sh_directional(l, Eigen::Vector3f::Ones(), k);
        ShLight unit = light;
        unit *= 1.0f / k;
        const ErrorStats s = clamped_cosine_error(unit, l.cast<double>(), sphere);
        // DESIGN §4: at most 0.094·k, RMS 0.0361·k, the same for every direction (the exact
        // figures are 3/32 = 0.09375 on the terminator n ⊥ l, and 0.03608).
        EXPECT_LE(s.max, 0.094);
        EXPECT_GE(s.max, 0.093);
        EXPECT_NEAR(s.rms, 0.0361, 2e-4);
        const ErrorStats h = clamped_cosine_error(unit, l.cast<double>(), front);
        EXPECT_LE(h.max, 0.1);
        EXPECT_LE(h.rms, 0.04);
        // Colour and intensity scale the coefficients.
        const ShLight red = sh_directional(l, Eigen::Vector3f(1, 0, 0), k);
        EXPECT_FLOAT_EQ(red.at(0, 3), light.at(0, 3));
        EXPECT_EQ(red.at(1, 3), 0.0f);
    }
}

TEST(ShDirectional, FrontalLightHandValues)
{
    // l = +z: [π·Y_00, Y_10, 0, 0, Y_20, 0...] = [π/(2√π), √(3/4π), 0, 0, √(5/16π)·2, 0, ...]
    //       = [0.886227, 0.488603, 0, 0, 0.630783, 0, 0, 0, 0].
    const ShLight l = sh_directional(Eigen::Vector3f(0, 0, 2));  // length does not matter
    EXPECT_NEAR(l.at(0, 0), 0.886227f, 1e-6f);
    EXPECT_NEAR(l.at(0, 1), 0.488603f, 1e-6f);
    EXPECT_NEAR(l.at(0, 4), 0.630783f, 1e-6f);
    // Shading at n = l: 0.886227·0.282095 + 0.488603·1.023327 + 0.630783·0.495416
    //                 = 0.25 + 0.5 + 0.3125 = 1.0625 (= 1 + 3/32).
    EXPECT_NEAR(l.shade(0, 0, 0, 1), 1.0625f, 1e-5f);
    // Zero direction: no light.
    EXPECT_EQ(sh_directional(Eigen::Vector3f::Zero()), ShLight{});
}
