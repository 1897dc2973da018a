// The default lighting + albedo method (albedo.h, AlbedoMethod::Robust).
//
// Why each step (measured on Extended Yale B with photometric-stereo normals, bench/yale):
//  - A face's normals cover a cap of the sphere (N.Z ≳ 0.4), where 1, z and 3z² − 1 are nearly
//    collinear (condition ~1e4–1e5): unconstrained least squares trades them off to explain albedo
//    that correlates with N.Z (eyes, brows, beard, hairline) and returns lights no scene can make
//    (band-2 z² above that of a single frontal light, or light from behind). Constraining the light
//    to a non-negative mix of ambient and directional lights removes most of that.
//  - The median prefilter keeps thin dark features out of the fit; Tukey IRLS removes large ones
//    (hair over the face) and highlights; the saturated / black / grazing exclusions remove pixels
//    whose value does not follow I = ρ·s at all.
//  - A subsampled grid costs nothing in accuracy at this window size and bounds the cost for large
//    faces (the median window is then sampled on the same grid).
#include "albedo_methods.h"

#include <facerelight/parallel.h>

#include <algorithm>
#include <cmath>

namespace facerelight::albedo_detail {
namespace {

struct Grid {
    int stride = 1;
    int ox = 0, oy = 0;               // first grid column and row of the input
    int radius = 0;                   // window half-width in grid steps
    std::vector<std::size_t> pixels;  // image index of each grid face pixel
    std::vector<std::array<double, 9>> basis;
    std::vector<std::int32_t> lookup;  // grid cell → position in pixels (−1: none)
    int gw = 0, gh = 0;
};

Grid make_grid(const Prepared& p, const AlbedoOptions& options)
{
    Grid g;
    int s = options.stride;
    if (s <= 0) {
        s = 1;
        const double budget = std::max(options.max_solve_pixels, 1);
        while (double(p.face_pixels) / double(s) / double(s) > budget) ++s;
    }
    g.stride = s;
    const double window = double(options.median_window) * std::sqrt(double(p.face_pixels));
    g.radius = int(std::lround(0.5 * window)) / s;
    g.ox = p.grid_origin(p.x0, s);
    g.oy = p.grid_origin(p.y0, s);
    g.gw = p.width > g.ox ? (p.width - g.ox + s - 1) / s : 0;
    g.gh = p.height > g.oy ? (p.height - g.oy + s - 1) / s : 0;
    g.lookup.assign(std::size_t(g.gw) * std::size_t(g.gh), -1);
    for (int gy = 0; gy < g.gh; ++gy)
        for (int gx = 0; gx < g.gw; ++gx) {
            const std::size_t i =
                std::size_t(g.oy + gy * s) * std::size_t(p.width) + std::size_t(g.ox + gx * s);
            if (!(p.flags[i] & kFace)) continue;
            g.lookup[std::size_t(gy) * std::size_t(g.gw) + std::size_t(gx)] =
                std::int32_t(g.pixels.size());
            g.pixels.push_back(i);
            std::array<double, 9> b;
            p.basis(i, b.data());
            g.basis.push_back(b);
        }
    return g;
}

// The value each grid pixel contributes for channel c: the median of the eligible pixels of its
// window (or the pixel itself without a window). NaN marks an ineligible grid pixel.
std::vector<double> grid_values(const Grid& g, const Prepared& p, int c, bool relaxed)
{
    const float* I = p.rgb[c];
    auto eligible = [&](std::size_t i) {
        return relaxed ? bool(p.flags[i] & kFace) : solve_eligible(p, i, c);
    };
    std::vector<double> y(g.pixels.size(), std::nan(""));
    parallel_for(0, std::int64_t(g.pixels.size()), 256, [&](std::int64_t b, std::int64_t e) {
        std::vector<double> window;
        for (std::int64_t k = b; k < e; ++k) {
            const std::size_t i = g.pixels[std::size_t(k)];
            if (!eligible(i)) continue;
            if (g.radius == 0) {
                y[std::size_t(k)] = I[i];
                continue;
            }
            const int gx = (int(i % std::size_t(p.width)) - g.ox) / g.stride;
            const int gy = (int(i / std::size_t(p.width)) - g.oy) / g.stride;
            window.clear();
            for (int dy = -g.radius; dy <= g.radius; ++dy) {
                const int yy = gy + dy;
                if (yy < 0 || yy >= g.gh) continue;
                for (int dx = -g.radius; dx <= g.radius; ++dx) {
                    const int xx = gx + dx;
                    if (xx < 0 || xx >= g.gw) continue;
                    const std::int32_t j =
                        g.lookup[std::size_t(yy) * std::size_t(g.gw) + std::size_t(xx)];
                    if (j < 0) continue;
                    const std::size_t pi = g.pixels[std::size_t(j)];
                    if (eligible(pi)) window.push_back(I[pi]);
                }
            }
            y[std::size_t(k)] = median_of(window);
        }
    });
    return y;
}

double tukey_weight(double u)
{
    return std::abs(u) < 1.0 ? (1.0 - u * u) * (1.0 - u * u) : 0.0;
}

}  // namespace

void run_robust(const std::array<float*, 3>& albedo, const Prepared& p,
                const AlbedoOptions& options, MethodOutput& out)
{
    StageTimer timer;
    const Grid g = make_grid(p, options);
    out.stride = g.stride;
    std::array<std::vector<double>, 3> values;
    std::array<bool, 3> relaxed{};
    const std::int64_t needed = std::max<std::int64_t>(4, options.min_solve_pixels / 4);
    for (int c = 0; c < 3; ++c) {
        values[std::size_t(c)] = grid_values(g, p, c, false);
        std::int64_t n = 0;
        for (double v : values[std::size_t(c)]) n += std::isnan(v) ? 0 : 1;
        if (n < needed && std::int64_t(g.pixels.size()) > n) {
            // Nearly everything is saturated, black or grazing: use what there is.
            values[std::size_t(c)] = grid_values(g, p, c, true);
            relaxed[std::size_t(c)] = true;
        }
    }
    if (relaxed[0] || relaxed[1] || relaxed[2]) {
        out.fallback = true;
        out.warn(
            "too few unsaturated, non-black, non-grazing face pixels: lighting solved on all "
            "face pixels");
    }
    out.grid_ms = timer.lap();

    const Eigen::MatrixXd atoms = light_atoms(options.light_directions, options.light_min_z);
    LightSolveOptions lso;
    lso.order = options.order;
    lso.max_condition = options.max_condition;
    lso.fallback = options.fallback;
    lso.regularization = options.regularization;
    lso.min_pixels = options.min_solve_pixels;
    lso.atoms = options.nonnegative_light ? &atoms : nullptr;
    const double tukey = std::max(double(options.tukey_c), 1e-6);
    const int passes = std::max(options.robust_iterations, 0);
    out.iterations = passes;

    for (int c = 0; c < 3; ++c) {
        const std::vector<double>& y = values[std::size_t(c)];
        std::vector<double> w(y.size(), 0.0);
        for (std::size_t k = 0; k < y.size(); ++k)
            if (!std::isnan(y[k])) w[k] = p.weight(g.pixels[k]);
        const std::vector<double> base = w;
        LightSolve ls;
        std::int64_t used = 0;
        for (int pass = 0; pass <= passes; ++pass) {
            const NormalEquations eq = parallel_reduce(
                0, std::int64_t(y.size()), kGrain, NormalEquations{},
                [&](std::int64_t b, std::int64_t e) {
                    NormalEquations part;
                    for (std::int64_t k = b; k < e; ++k)
                        part.add(g.basis[std::size_t(k)].data(), y[std::size_t(k)],
                                 w[std::size_t(k)]);
                    return part;
                },
                [](NormalEquations& acc, const NormalEquations& part) { acc.merge(part); });
            ls = solve_light(eq, lso);
            used = eq.pixels;
            if (pass == passes) break;
            // Tukey biweight of the log residual, in MAD units.
            std::vector<double> u(y.size(), std::nan(""));
            std::vector<double> finite;
            for (std::size_t k = 0; k < y.size(); ++k) {
                if (!(base[k] > 0.0)) continue;
                double s = 0.0;
                for (int t = 0; t < 9; ++t) s += g.basis[k][std::size_t(t)] * ls.coefficients(t);
                if (s > 1e-9 && y[k] > 0.0) {
                    u[k] = std::log(y[k] / s);
                    finite.push_back(u[k]);
                }
            }
            if (finite.empty()) break;
            const double med = median_of(finite);
            for (double& v : finite) v = std::abs(v - med);
            const double sigma = std::max(1.4826 * median_of(finite), 1e-3);
            for (std::size_t k = 0; k < y.size(); ++k)
                w[k] =
                    std::isnan(u[k]) ? 0.0 : base[k] * tukey_weight((u[k] - med) / (tukey * sigma));
        }
        out.record(c, ls);
        out.solve_pixels = std::max(out.solve_pixels, std::size_t(used));
        for (int t = 0; t < 9; ++t) out.light.at(c, t) = float(ls.coefficients(t));
    }
    // Scale convention: mean shading over the face is 1 in each channel.
    const std::array<double, 3> mean = mean_shading(p, out.light);
    for (int c = 0; c < 3; ++c)
        if (mean[std::size_t(c)] > 1e-12)
            for (int t = 0; t < 9; ++t)
                out.light.at(c, t) = float(out.light.at(c, t) / mean[std::size_t(c)]);
    out.lighting_ms = timer.lap();

    // ρ = I / s, clamped to [0, exp(median + k·σ)]; where s ≈ 0, the face's median albedo.
    const double eps = 1e-3;
    const std::array<LogStats, 3> stats = log_albedo_stats(p, out.light, {eps, eps, eps}, 0.1);
    for (int c = 0; c < 3; ++c) {
        const LogStats& st = stats[std::size_t(c)];
        const bool any_light = mean[std::size_t(c)] > 1e-12;
        const double typical = any_light ? std::exp(st.median) : 0.0;
        const double upper = options.highlight_sigma > 0.0f
                                 ? std::exp(st.median + double(options.highlight_sigma) * st.sigma)
                                 : HUGE_VAL;
        const float* I = p.rgb[c];
        const float* row = out.light.row(c);
        float* rho = albedo[std::size_t(c)];
        parallel_for(0, std::int64_t(p.count), kGrain, [&](std::int64_t b, std::int64_t e) {
            for (std::int64_t ii = b; ii < e; ++ii) {
                const auto i = std::size_t(ii);
                if (!(p.flags[i] & kOutput) || (p.flags[i] & kBadInput)) {
                    rho[i] = 0.0f;
                    continue;
                }
                double basis[9];
                p.basis(i, basis);
                double s = 0.0;
                for (int t = 0; t < 9; ++t) s += basis[t] * row[t];
                const double v = s > eps ? std::clamp(double(I[i]) / s, 0.0, upper) : typical;
                rho[i] = std::isfinite(v) ? float(v) : 0.0f;
            }
        });
    }
    out.albedo_ms = timer.lap();
}

}  // namespace facerelight::albedo_detail
