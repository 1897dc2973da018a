// The lighting-solve internals: NNLS optimality, condition numbers, the light atoms.
#include "albedo/nnls.h"
#include "albedo/sh_normal_equations.h"

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <cmath>

using namespace facerelight;
using namespace facerelight::albedo_detail;

TEST(Nnls, SatisfiesKktOnRandomProblems)
{
    // Deterministic pseudo-random problems whose unconstrained solutions have negative entries.
    std::uint32_t seed = 12345;
    auto rnd = [&] {
        seed = seed * 1664525u + 1013904223u;
        return double(seed >> 8) / double(1u << 24) - 0.5;
    };
    for (int trial = 0; trial < 20; ++trial) {
        const int m = 30, n = 12;
        Eigen::MatrixXd A(m, n);
        Eigen::VectorXd b(m);
        for (int i = 0; i < m; ++i) {
            b(i) = rnd();
            for (int j = 0; j < n; ++j) A(i, j) = rnd();
        }
        const Eigen::MatrixXd G = A.transpose() * A;
        const Eigen::VectorXd h = A.transpose() * b;
        const Eigen::VectorXd x = nnls_gram(G, h);
        const Eigen::VectorXd grad = G * x - h;  // ∇(½xᵀGx − hᵀx)
        for (int j = 0; j < n; ++j) {
            ASSERT_GE(x(j), 0.0);
            if (x(j) > 0.0)
                EXPECT_NEAR(grad(j), 0.0, 1e-9) << trial;
            else
                EXPECT_GE(grad(j), -1e-9) << trial;
        }
        const Eigen::VectorXd unconstrained = G.ldlt().solve(h);
        if (trial == 0) {
            EXPECT_LT(unconstrained.minCoeff(), 0.0);
        }
    }
}

TEST(Nnls, KnownSolution)
{
    // min ½‖x − (1, −2, 3)‖²  with x ≥ 0  →  (1, 0, 3).
    const Eigen::MatrixXd G = Eigen::MatrixXd::Identity(3, 3);
    const Eigen::Vector3d h(1, -2, 3);
    const Eigen::VectorXd x = nnls_gram(G, h);
    EXPECT_NEAR(x(0), 1.0, 1e-10);
    EXPECT_EQ(x(1), 0.0);
    EXPECT_NEAR(x(2), 3.0, 1e-10);
}

TEST(ShNormalEquations, ConditionNumber)
{
    Eigen::MatrixXd d = Eigen::MatrixXd::Zero(3, 3);
    d.diagonal() << 4.0, 2.0, 0.5;
    EXPECT_NEAR(condition_number(d), 8.0, 1e-12);
    d(2, 2) = 0.0;
    EXPECT_EQ(condition_number(d), 1e30);
    d(0, 0) = std::nan("");
    EXPECT_EQ(condition_number(d), 1e30);
}

TEST(ShNormalEquations, AtomsAreDirectionalLightsAndAmbient)
{
    const Eigen::MatrixXd A = light_atoms(256, -0.25f);
    // Fibonacci points with z ≥ −0.25: 5/8 of 256, plus the ambient column.
    EXPECT_NEAR(double(A.cols() - 1), 256 * 0.625, 2.0);
    const Eigen::VectorXd amb = A.col(A.cols() - 1);
    double b[9];
    sh_basis<double>(0.3, -0.4, std::sqrt(0.75), b);
    double s = 0;
    for (int k = 0; k < 9; ++k) s += b[k] * amb(k);
    EXPECT_NEAR(s, 1.0, 1e-7);
    // Every directional atom has the band-0 coefficient of a unit light, π·Y00.
    for (Eigen::Index j = 0; j + 1 < A.cols(); ++j) EXPECT_NEAR(A(0, j), std::sqrt(M_PI) / 2, 1e-6);
}

TEST(ShNormalEquations, SolveReproducesAnExactFitAndRecordsFallbacks)
{
    // Normals over a hemisphere, y = B·L for a known L: the solve returns L.
    NormalEquations eq;
    Eigen::Matrix<double, 9, 1> L;
    L << 1.2, 0.4, -0.3, 0.2, 0.1, -0.05, 0.08, 0.02, -0.03;
    for (int i = 0; i < 2000; ++i) {
        const double z = 1.0 - (i + 0.5) / 2000.0, r = std::sqrt(1 - z * z);
        const double phi = M_PI * (1 + std::sqrt(5.0)) * i;
        double b[9];
        sh_basis<double>(r * std::cos(phi), r * std::sin(phi), z, b);
        double y = 0;
        for (int k = 0; k < 9; ++k) y += b[k] * L(k);
        eq.add(b, y, 1.0);
    }
    LightSolveOptions o;
    const LightSolve s = solve_light(eq, o);
    EXPECT_FALSE(s.fallback);
    EXPECT_EQ(s.order_used, 2);
    for (int k = 0; k < 9; ++k) EXPECT_NEAR(s.coefficients(k), L(k), 1e-9);
    o.max_condition = 2.0;
    const LightSolve f = solve_light(eq, o);
    EXPECT_TRUE(f.fallback);
    EXPECT_LT(f.order_used, 2);
    EXPECT_FALSE(f.warning.empty());
    for (int k = 4; k < 9; ++k) EXPECT_EQ(f.coefficients(k), 0.0);
}
