// The hot per-pixel kernels beside their memory-bandwidth bounds, measured in the same run.
//
// BM_ShShade: sh_shade (sh.h) on a planar unit-normal map of size × size, and in the same
// iteration a plain copy of the same buffers (3 float planes read, 3 written: the traffic the
// shading pass cannot avoid). The counter shade_over_copy is the ratio of the two, each the
// median over the iterations (wall time; _cpu: process CPU time): the target is ≤ 2.
// Alternating the two inside every iteration keeps the ratio meaningful on a shared, noisy machine.
//
// BM_NormalEquations: the 9×9 normal equations of the lighting solve (Σ w·a·aᵀ, Σ w·a·y in
// double over the face's pixels, parallel_reduce in fixed blocks), as the albedo methods
// accumulate them, beside a plain sum of the same input planes (the read bound).
//
//   ./bench_kernels [--benchmark_filter=Shade]
#include <facerelight/parallel.h>
#include <facerelight/sh.h>

#include <benchmark/benchmark.h>

#include "bench_cpu.h"
#include "sh_normal_equations.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace {

using namespace facerelight;
using Clock = std::chrono::steady_clock;

/// A sphere's unit normals filling the square (0 outside the disc, as outside a face).
struct NormalMap {
    std::vector<float> x, y, z, intensity;
    explicit NormalMap(int size)
    {
        const std::size_t n = std::size_t(size) * std::size_t(size);
        x.assign(n, 0.0f);
        y.assign(n, 0.0f);
        z.assign(n, 0.0f);
        intensity.assign(n, 0.0f);
        const float r = 0.5f * float(size);
        for (int j = 0; j < size; ++j)
            for (int i = 0; i < size; ++i) {
                const float u = (float(i) + 0.5f - r) / r, v = (r - float(j) - 0.5f) / r;
                const float d = u * u + v * v;
                if (d >= 1.0f) continue;
                const std::size_t k = std::size_t(j) * std::size_t(size) + std::size_t(i);
                x[k] = u;
                y[k] = v;
                z[k] = std::sqrt(1.0f - d);
                intensity[k] = 0.2f + 0.6f * z[k];
            }
    }
};

ShLight test_light()
{
    ShLight l = sh_directional(direction_from_azimuth_elevation(40.0f, 30.0f),
                               Eigen::Vector3f(1.0f, 0.9f, 0.8f));
    for (int c = 0; c < 3; ++c) l.at(c, 0) += 0.2f;
    return l;
}

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

/// A wall-clock and a process-CPU stopwatch: on a shared machine the CPU time of a one-thread
/// kernel is what it costs; the wall time also counts the other users.
struct Stopwatch {
    Clock::time_point wall = Clock::now();
    double cpu = bench::process_cpu_clock_ms();
    void stop(std::vector<double>& wall_ms, std::vector<double>& cpu_ms) const
    {
        wall_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - wall).count());
        cpu_ms.push_back(bench::process_cpu_clock_ms() - cpu);
    }
};

void report(benchmark::State& state, const char* kernel, const char* bound,
            const std::vector<double>& kernel_wall, const std::vector<double>& kernel_cpu,
            const std::vector<double>& bound_wall, const std::vector<double>& bound_cpu)
{
    const double kw = median(kernel_wall), kc = median(kernel_cpu);
    const double bw = median(bound_wall), bc = median(bound_cpu);
    const std::string k = kernel, b = bound;
    state.counters[k + "_ms"] = kw;
    state.counters[b + "_ms"] = bw;
    state.counters[k + "_over_" + b] = bw > 0.0 ? kw / bw : 0.0;
    state.counters[k + "_over_" + b + "_cpu"] = bc > 0.0 ? kc / bc : 0.0;
}

/// The bound: the same 3 planes read and 3 written, in the same blocks through parallel_for.
void copy_planes(float* r, float* g, float* b, const NormalMap& m)
{
    const std::size_t n = m.x.size();
    parallel_for(0, std::int64_t(n), 16384, [&](std::int64_t b0, std::int64_t e) {
        const std::size_t k = std::size_t(e - b0);
        std::memcpy(r + b0, m.x.data() + b0, k * sizeof(float));
        std::memcpy(g + b0, m.y.data() + b0, k * sizeof(float));
        std::memcpy(b + b0, m.z.data() + b0, k * sizeof(float));
    });
}

void BM_ShShade(benchmark::State& state)
{
    const int size = int(state.range(0));
    set_thread_count(int(state.range(1)));
    const NormalMap m(size);
    const std::size_t n = m.x.size();
    std::vector<float> r(n), g(n), b(n);
    const ShLight light = test_light();
    std::vector<double> shade_ms, shade_cpu, copy_ms, copy_cpu;
    for (auto _ : state) {
        const Stopwatch c;
        copy_planes(r.data(), g.data(), b.data(), m);
        c.stop(copy_ms, copy_cpu);
        benchmark::DoNotOptimize(r.data());
        const Stopwatch s;
        sh_shade(r.data(), g.data(), b.data(), m.x.data(), m.y.data(), m.z.data(), n, light);
        s.stop(shade_ms, shade_cpu);
        benchmark::DoNotOptimize(r.data());
        benchmark::ClobberMemory();
    }
    report(state, "shade", "copy", shade_ms, shade_cpu, copy_ms, copy_cpu);
    const double c = median(copy_ms);
    state.counters["copy_GBps"] = c > 0.0 ? 6.0 * 4.0 * double(n) / (c * 1e6) : 0.0;
    state.counters["MP"] = double(n) / 1e6;
}

void BM_NormalEquations(benchmark::State& state)
{
    using albedo_detail::NormalEquations;
    const int size = int(state.range(0));
    set_thread_count(int(state.range(1)));
    const NormalMap m(size);
    const std::size_t n = m.x.size();
    std::vector<double> eq_ms, eq_cpu, sum_ms, sum_cpu;
    double check = 0.0;
    for (auto _ : state) {
        const Stopwatch t_sum;
        const double sum = parallel_reduce(
            0, std::int64_t(n), 16384, 0.0,
            [&](std::int64_t b, std::int64_t e) {
                double s = 0.0;
                for (std::int64_t i = b; i < e; ++i)
                    s += double(m.x[std::size_t(i)]) + double(m.y[std::size_t(i)]) +
                         double(m.z[std::size_t(i)]) + double(m.intensity[std::size_t(i)]);
                return s;
            },
            [](double& acc, double part) { acc += part; });
        t_sum.stop(sum_ms, sum_cpu);
        benchmark::DoNotOptimize(sum);
        const Stopwatch t_eq;
        const NormalEquations eq = parallel_reduce(
            0, std::int64_t(n), 16384, NormalEquations{},
            [&](std::int64_t b, std::int64_t e) {
                NormalEquations part;
                for (std::int64_t ii = b; ii < e; ++ii) {
                    const auto i = std::size_t(ii);
                    const double x = m.x[i], y = m.y[i], z = m.z[i];
                    if (x == 0.0 && y == 0.0 && z == 0.0) continue;
                    double a[9];
                    sh_basis(x, y, z, a);
                    part.add(a, m.intensity[i], 1.0);
                }
                return part;
            },
            [](NormalEquations& acc, const NormalEquations& part) { acc.merge(part); });
        t_eq.stop(eq_ms, eq_cpu);
        check = eq.m[0];
        benchmark::DoNotOptimize(check);
    }
    report(state, "accumulate", "read", eq_ms, eq_cpu, sum_ms, sum_cpu);
    state.counters["cpu_ns_per_px"] = 1e6 * median(eq_cpu) / double(n);
    state.counters["MP"] = double(n) / 1e6;
}

}  // namespace

BENCHMARK(BM_ShShade)
    ->ArgNames({"size", "threads"})
    ->Args({1024, 1})
    ->Args({3000, 1})
    ->Args({3000, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_NormalEquations)
    ->ArgNames({"size", "threads"})
    ->Args({1024, 1})
    ->Args({1024, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
