// The lighting solve shared by the albedo methods: 9×9 normal equations accumulated in double,
// their condition number, and the solve with its fallbacks (albedo.h, "Conditioning").
#pragma once

#include <facerelight/albedo.h>
#include <facerelight/export.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>

namespace facerelight::albedo_detail {

/// Σ w·a·aᵀ and Σ w·a·y over pixels for a 9-vector a (the upper triangle is stored), plus the
/// number of pixels with w > 0. Plain data so parallel_reduce can copy and merge it; merging in
/// block order makes the sums bit-identical for any thread count.
struct NormalEquations {
    std::array<double, 45> m{};
    std::array<double, 9> r{};
    std::int64_t pixels = 0;

    void add(const double a[9], double y, double w)
    {
        if (!(w > 0.0)) return;
        int k = 0;
        for (int i = 0; i < 9; ++i) {
            const double wa = w * a[i];
            r[std::size_t(i)] += wa * y;
            for (int j = i; j < 9; ++j) m[std::size_t(k++)] += wa * a[j];
        }
        ++pixels;
    }
    void merge(const NormalEquations& o)
    {
        for (std::size_t i = 0; i < m.size(); ++i) m[i] += o.m[i];
        for (std::size_t i = 0; i < r.size(); ++i) r[i] += o.r[i];
        pixels += o.pixels;
    }
    Eigen::Matrix<double, 9, 9> matrix() const;
    Eigen::Matrix<double, 9, 1> rhs() const;
};

/// λmax / λmin of a symmetric positive semi-definite matrix; 1e30 when singular or not finite.
FACERELIGHT_API double condition_number(const Eigen::MatrixXd& m);

/// Ambient + directional "atoms": column j is the SH (DESIGN §4) of a unit directional light
/// from the j-th of `directions` Fibonacci-sphere points with z ≥ min_z; the last column is a
/// constant (ambient) light of shading 1. 9 × J.
FACERELIGHT_API Eigen::MatrixXd light_atoms(int directions, float min_z);

struct LightSolveOptions {
    int order = 2;
    double max_condition = 1e6;
    AlbedoOptions::Fallback fallback = AlbedoOptions::Fallback::LowerOrder;
    double regularization = 0.0;
    int min_pixels = 64;
    /// Non-null: the light is Σ atoms·x with x ≥ 0 (non-negative least squares).
    const Eigen::MatrixXd* atoms = nullptr;
};

struct LightSolve {
    Eigen::Matrix<double, 9, 1> coefficients = Eigen::Matrix<double, 9, 1>::Zero();
    double condition = 1e30;  // of the requested order's BᵀWB, before any regularisation
    int order_used = 0;
    bool fallback = false;
    std::string warning;  // empty, or why a fallback was taken
};

/// Solves min ‖W^½(y − A·L)‖² from its normal equations, with the fallbacks of albedo.h.
FACERELIGHT_API LightSolve solve_light(const NormalEquations& equations,
                                       const LightSolveOptions& options);

}  // namespace facerelight::albedo_detail
