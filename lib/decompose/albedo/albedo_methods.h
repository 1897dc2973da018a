// The two lighting + albedo methods behind estimate_albedo (albedo.h documents both).
#pragma once

#include "albedo_common.h"
#include "sh_normal_equations.h"

#include <array>
#include <string>
#include <vector>

namespace facerelight::albedo_detail {

/// What a method reports back to estimate_albedo.
struct MethodOutput {
    ShLight light;
    std::array<double, 3> condition{};
    std::array<int, 3> order_used{};
    bool fallback = false;
    std::vector<std::string> warnings;
    int iterations = 0;
    int stride = 1;
    std::size_t solve_pixels = 0;
    double grid_ms = 0, lighting_ms = 0, albedo_ms = 0;

    /// Records one channel's final solve (condition, order, fallback, warning).
    void record(int channel, const LightSolve& solve);
    void warn(const std::string& message);
};

/// Algorithm 1 of the thesis. Writes the albedo of every kOutput pixel (0 elsewhere).
void run_thesis(const std::array<float*, 3>& albedo, const Prepared& p,
                const AlbedoOptions& options, MethodOutput& out);

/// The default method. Writes the albedo of every kOutput pixel (0 elsewhere).
void run_robust(const std::array<float*, 3>& albedo, const Prepared& p,
                const AlbedoOptions& options, MethodOutput& out);

}  // namespace facerelight::albedo_detail
