// The albedo step and the data weights of the geometry refinement (shading_weights.h).
#include "refine/shading_weights.h"

#include <facerelight/parallel.h>

#include <algorithm>
#include <cmath>

namespace facerelight::refine_detail {
namespace {

constexpr float kTiny = 1e-6f;

/// Centred-difference gradient magnitude of a plane defined where `ok`; one-sided at the edge of
/// the defined region, 0 where neither neighbour is defined.
float gradient_at(const Grid& g, const std::vector<float>& f, const std::vector<std::uint8_t>& ok,
                  int gx, int gy)
{
    auto val = [&](int x, int y, float& v) {
        if (x < 0 || y < 0 || x >= g.width || y >= g.height) return false;
        const std::size_t i = g.cell(x, y);
        if (!ok[i]) return false;
        v = f[i];
        return true;
    };
    float c = 0, a = 0, b = 0;
    if (!val(gx, gy, c)) return 0.0f;
    auto axis = [&](int dx, int dy) {
        const bool ha = val(gx - dx, gy - dy, a), hb = val(gx + dx, gy + dy, b);
        if (ha && hb) return 0.5f * (b - a);
        if (hb) return b - c;
        if (ha) return c - a;
        return 0.0f;
    };
    const float gx_ = axis(1, 0), gy_ = axis(0, 1);
    return std::sqrt(gx_ * gx_ + gy_ * gy_);
}

}  // namespace

Planes cell_shading(const Grid& grid, const Planes& normal, const ShLight& light)
{
    Planes s;
    for (auto& c : s) c.assign(grid.cells(), 0.0f);
    parallel_for(0, std::int64_t(grid.cells()), 4096, [&](std::int64_t b, std::int64_t e) {
        for (auto i = std::size_t(b); i < std::size_t(e); ++i) {
            if (!grid.face[i]) continue;
            for (int c = 0; c < 3; ++c)
                s[std::size_t(c)][i] = light.shade(c, normal[0][i], normal[1][i], normal[2][i]);
        }
    });
    return s;
}

Planes smooth_albedo(const Grid& grid, const Planes& shading, const std::vector<float>& weight,
                     double sigma)
{
    const std::size_t n = grid.cells();
    Planes albedo;
    for (int c = 0; c < 3; ++c) {
        const std::vector<float>& s = shading[std::size_t(c)];
        std::vector<double> num(n, 0.0), den(n, 0.0);
        double sum_num = 0, sum_den = 0;
        std::size_t faces = 0;
        for (std::size_t i = 0; i < n; ++i) {
            if (!grid.face[i] || !(weight[i] > 0) || !(s[i] > kTiny)) continue;
            num[i] = double(weight[i]) * grid.rgb[c][i] * s[i];
            den[i] = double(weight[i]) * s[i] * s[i];
            sum_num += num[i];
            sum_den += den[i];
        }
        for (std::size_t i = 0; i < n; ++i) faces += grid.face[i];
        double global = 0;
        if (sum_den > 0) {
            global = sum_num / sum_den;
        } else {  // no usable cell: the plain ratio of means
            double si = 0, ss = 0;
            for (std::size_t i = 0; i < n; ++i)
                if (grid.face[i] && s[i] > kTiny) {
                    si += grid.rgb[c][i] * s[i];
                    ss += double(s[i]) * s[i];
                }
            global = ss > 0 ? si / ss : 0.0;
        }
        const double prior = faces ? 0.01 * sum_den / double(faces) : 0.0;
        gaussian_blur(num, grid.width, grid.height, sigma);
        gaussian_blur(den, grid.width, grid.height, sigma);
        std::vector<float>& out = albedo[std::size_t(c)];
        out.assign(n, 0.0f);
        for (std::size_t i = 0; i < n; ++i) {
            if (!grid.face[i]) continue;
            const double d = den[i] + prior;
            out[i] = float(d > 0 ? (num[i] + prior * global) / d : global);
        }
    }
    return albedo;
}

std::vector<float> robust_weights(const Grid& grid, const Planes& albedo, const Planes& shading,
                                  const std::vector<float>& base, float scale, float floor)
{
    const std::size_t n = grid.cells();
    std::vector<float> w(n, 1.0f);
    if (!(scale > 0)) return w;
    std::vector<float> r(n, 0.0f);
    std::vector<std::uint8_t> ok(n, 0);
    std::vector<float> sample;
    for (std::size_t i = 0; i < n; ++i) {
        if (!grid.face[i]) continue;
        double I = 0, P = 0;
        for (int c = 0; c < 3; ++c) {
            I += grid.rgb[c][i];
            P += double(albedo[std::size_t(c)][i]) * shading[std::size_t(c)][i];
        }
        if (!(I > kTiny) || !(P > kTiny)) continue;
        r[i] = float(std::log(I / P));
        ok[i] = 1;
        if (base[i] > 0) sample.push_back(r[i]);
    }
    if (sample.empty()) return w;
    auto median = [](std::vector<float> v) {
        const std::size_t h = v.size() / 2;
        std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(h), v.end());
        return v[h];
    };
    const float m = median(sample);
    for (float& v : sample) v = std::abs(v - m);
    const float sigma = std::max(floor, 1.4826f * median(sample));
    const float c = scale * sigma;
    for (std::size_t i = 0; i < n; ++i) {
        if (!ok[i]) continue;
        const float t = (r[i] - m) / c;
        w[i] = 1.0f / (1.0f + t * t);
    }
    return w;
}

std::vector<float> albedo_edge_weights(const Grid& grid, const Planes& shading, float scale)
{
    const std::size_t n = grid.cells();
    std::vector<float> w(n, 1.0f);
    if (!(scale > 0)) return w;
    std::vector<float> ratio(n, 0.0f);
    std::array<std::vector<float>, 3> chroma;
    for (auto& c : chroma) c.assign(n, 0.0f);
    std::vector<std::uint8_t> ok(n, 0), ok_chroma(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
        if (!grid.face[i]) continue;
        double I = 0, S = 0;
        for (int c = 0; c < 3; ++c) {
            I += grid.rgb[c][i];
            S += shading[std::size_t(c)][i];
        }
        if (I > kTiny && S > kTiny) {
            ratio[i] = float(std::log(I / S));
            ok[i] = 1;
        }
        bool all = I > kTiny;
        for (int c = 0; c < 3; ++c) all = all && grid.rgb[c][i] > kTiny;
        if (all) {
            for (int c = 0; c < 3; ++c)
                chroma[std::size_t(c)][i] = float(std::log(grid.rgb[c][i] / I));
            ok_chroma[i] = 1;
        }
    }
    parallel_for(0, grid.height, 8, [&](std::int64_t y0, std::int64_t y1) {
        for (int gy = int(y0); gy < int(y1); ++gy)
            for (int gx = 0; gx < grid.width; ++gx) {
                const std::size_t i = grid.cell(gx, gy);
                if (!grid.face[i]) continue;
                float g = gradient_at(grid, ratio, ok, gx, gy);
                float gc = 0;
                for (int c = 0; c < 3; ++c) {
                    const float v = gradient_at(grid, chroma[std::size_t(c)], ok_chroma, gx, gy);
                    gc += v * v;
                }
                g = std::max(g, std::sqrt(gc));
                const float t = g / scale;
                w[i] = 1.0f / (1.0f + t * t);
            }
    });
    return w;
}

}  // namespace facerelight::refine_detail
