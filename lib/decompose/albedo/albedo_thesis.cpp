// Algorithm 1 of the seed thesis (Ch. 3.2 and its appendix A.1), on unit normals.
//
// The appendix runs: ρ = mean; L = solve(ρ); for k in 0..1 { ρ = update(ρ, L); L = solve(ρ) };
// ρ = update(ρ, L). `iterations` is that loop count. Each solve is min ‖I − ρ·B·L‖² over the face
// pixels, i.e. normal equations Σ w·ρ²·b·bᵀ and Σ w·ρ·I·b, accumulated in double.
#include "albedo_methods.h"

#include <facerelight/parallel.h>

#include <algorithm>
#include <cmath>

namespace facerelight::albedo_detail {
namespace {

constexpr double kShadingEpsilon = 1e-6;

struct ChannelState {
    const Prepared& p;
    int c;
    int stride;
    float* rho;
};

bool on_grid(const Prepared& p, std::size_t i, int stride)
{
    if (stride <= 1) return true;
    const int x = int(i % std::size_t(p.width)) + p.x0, y = int(i / std::size_t(p.width)) + p.y0;
    return x % stride == 0 && y % stride == 0;
}

NormalEquations accumulate(const ChannelState& st)
{
    const float* I = st.p.rgb[st.c];
    return parallel_reduce(
        0, std::int64_t(st.p.count), kGrain, NormalEquations{},
        [&](std::int64_t b, std::int64_t e) {
            NormalEquations eq;
            for (std::int64_t ii = b; ii < e; ++ii) {
                const auto i = std::size_t(ii);
                if (!(st.p.flags[i] & kFace) || !on_grid(st.p, i, st.stride)) continue;
                const double rho = st.rho[i];
                if (rho == 0.0) continue;  // a zero row: no information, not a pixel
                double a[9];
                st.p.basis(i, a);
                for (double& v : a) v *= rho;
                eq.add(a, I[i], st.p.weight(i));
            }
            return eq;
        },
        [](NormalEquations& acc, const NormalEquations& part) { acc.merge(part); });
}

// ρ̂ = clamp(I / (B·L), 0, 1), blended with the previous ρ above e (Suh et al.'s α).
void update_albedo(const ChannelState& st, const float* light_row, double e)
{
    const float* I = st.p.rgb[st.c];
    parallel_for(0, std::int64_t(st.p.count), kGrain, [&](std::int64_t b, std::int64_t end) {
        for (std::int64_t ii = b; ii < end; ++ii) {
            const auto i = std::size_t(ii);
            if (!(st.p.flags[i] & kOutput) || (st.p.flags[i] & kBadInput)) continue;
            double basis[9];
            st.p.basis(i, basis);
            double s = 0.0;
            for (int k = 0; k < 9; ++k) s += basis[k] * light_row[k];
            const double hat = s > kShadingEpsilon ? std::clamp(double(I[i]) / s, 0.0, 1.0) : 0.0;
            double rho = hat;
            if (hat >= e && e < 1.0) {
                const double alpha = 1.0 - (hat - e) / (1.0 - e);
                rho = alpha * hat + (1.0 - alpha) * double(st.rho[i]);
            }
            st.rho[i] = float(rho);
        }
    });
}

}  // namespace

void run_thesis(const std::array<float*, 3>& albedo, const Prepared& p,
                const AlbedoOptions& options, MethodOutput& out)
{
    StageTimer timer;
    const int stride = options.stride > 0 ? options.stride : 1;
    out.stride = stride;
    out.iterations = options.iterations;
    LightSolveOptions lso;
    lso.order = options.order;
    lso.max_condition = options.max_condition;
    lso.fallback = options.fallback;
    lso.regularization = options.regularization;
    lso.min_pixels = options.min_solve_pixels;

    for (int c = 0; c < 3; ++c) {
        ChannelState st{p, c, stride, albedo[std::size_t(c)]};
        // ρ0: the mean intensity of the face.
        struct Sum {
            double s = 0.0;
            std::int64_t n = 0;
        };
        const float* I = p.rgb[c];
        const Sum sum = parallel_reduce(
            0, std::int64_t(p.count), kGrain, Sum{},
            [&](std::int64_t b, std::int64_t e) {
                Sum k;
                for (std::int64_t ii = b; ii < e; ++ii) {
                    const auto i = std::size_t(ii);
                    if (!(p.flags[i] & kFace)) continue;
                    k.s += I[i];
                    ++k.n;
                }
                return k;
            },
            [](Sum& acc, const Sum& part) {
                acc.s += part.s;
                acc.n += part.n;
            });
        const float rho0 = sum.n > 0 ? float(sum.s / double(sum.n)) : 0.0f;
        parallel_for(0, std::int64_t(p.count), kGrain, [&](std::int64_t b, std::int64_t e) {
            for (std::int64_t ii = b; ii < e; ++ii) {
                const auto i = std::size_t(ii);
                st.rho[i] = ((p.flags[i] & kOutput) && !(p.flags[i] & kBadInput)) ? rho0 : 0.0f;
            }
        });

        float row[9] = {};
        auto solve = [&](bool final_solve) {
            const NormalEquations eq = accumulate(st);
            const LightSolve ls = solve_light(eq, lso);
            for (int k = 0; k < 9; ++k) row[k] = float(ls.coefficients(k));
            if (ls.fallback && !final_solve) out.warn(ls.warning);
            if (final_solve) {
                out.record(c, ls);
                out.solve_pixels = std::max(out.solve_pixels, std::size_t(eq.pixels));
            }
        };
        solve(options.iterations == 0);
        for (int k = 0; k < options.iterations; ++k) {
            update_albedo(st, row, options.e);
            solve(k + 1 == options.iterations);
        }
        update_albedo(st, row, options.e);
        for (int k = 0; k < 9; ++k) out.light.at(c, k) = row[k];
    }
    out.lighting_ms = timer.lap();
}

}  // namespace facerelight::albedo_detail
