// Shared internals of the albedo methods (albedo_common.h).
#include "albedo_common.h"

#include <facerelight/parallel.h>

#include <algorithm>
#include <cmath>

namespace facerelight::albedo_detail {

float Prepared::weight(std::size_t i) const
{
    if (!mask_as_weight || !mask) return 1.0f;
    return std::clamp(mask[i], 0.0f, 1.0f);
}

void Prepared::basis(std::size_t i, double b[9]) const
{
    const float* n = normal.data() + 3 * i;
    sh_basis<double>(n[0], n[1], n[2], b);
}

Prepared prepare(const AlbedoInputs& src, const AlbedoOptions& options)
{
    Prepared p;
    p.count = src.count;
    p.width = src.width;
    p.height = src.height;
    p.x0 = src.x0;
    p.y0 = src.y0;
    for (int c = 0; c < 3; ++c) p.rgb[c] = src.rgb[c];
    p.mask = src.mask;
    p.mask_as_weight = options.mask_as_weight;
    p.normal.assign(3 * src.count, 0.0f);
    p.flags.assign(src.count, 0);

    struct Counts {
        std::size_t face = 0, bad = 0;
    };
    const Counts counts = parallel_reduce(
        0, std::int64_t(src.count), kGrain, Counts{},
        [&](std::int64_t b, std::int64_t e) {
            Counts k;
            for (std::int64_t ii = b; ii < e; ++ii) {
                const auto i = std::size_t(ii);
                const float m = src.mask ? src.mask[i] : 1.0f;
                if (!(m > 0.0f)) continue;
                const double x = src.normal[0][i], y = src.normal[1][i], z = src.normal[2][i];
                const double len = std::sqrt(x * x + y * y + z * z);
                if (!std::isfinite(len) || !(len > 1e-12)) continue;
                float* n = p.normal.data() + 3 * i;
                n[0] = float(x / len);
                n[1] = float(y / len);
                n[2] = float(z / len);
                std::uint8_t f = kOutput;
                bool finite = true;
                float vmax = -1.0f;
                for (int c = 0; c < 3; ++c) {
                    const float v = src.rgb[c][i];
                    if (!std::isfinite(v)) {
                        finite = false;
                        continue;
                    }
                    vmax = std::max(vmax, v);
                    if (v < options.black_level) f |= std::uint8_t(kBlackR << c);
                }
                if (!finite) {
                    f |= kBadInput;
                    ++k.bad;
                } else {
                    if (m > options.mask_threshold) {
                        f |= kFace;
                        ++k.face;
                    }
                    if (vmax >= options.saturation) f |= kSaturated;
                }
                if (n[2] < options.grazing_nz) f |= kGrazing;
                p.flags[i] = f;
            }
            return k;
        },
        [](Counts& acc, const Counts& part) {
            acc.face += part.face;
            acc.bad += part.bad;
        });
    p.face_pixels = counts.face;
    p.bad_input_pixels = counts.bad;
    return p;
}

double median_of(std::vector<double> v)
{
    if (v.empty()) return 0.0;
    const std::size_t mid = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(mid), v.end());
    const double hi = v[mid];
    if (v.size() % 2) return hi;
    const double lo = *std::max_element(v.begin(), v.begin() + std::ptrdiff_t(mid));
    return 0.5 * (lo + hi);
}

std::array<LogStats, 3> log_albedo_stats(const Prepared& p, const ShLight& light,
                                         const std::array<double, 3>& eps, double sigma_floor)
{
    const std::size_t step =
        std::max<std::size_t>(1, (p.face_pixels + kStatsSamples - 1) / kStatsSamples);
    // Face pixels in index order, every step-th: the sample does not depend on the thread count.
    std::vector<std::size_t> sample;
    sample.reserve(p.face_pixels / step + 1);
    std::size_t seen = 0;
    for (std::size_t i = 0; i < p.count; ++i)
        if (p.flags[i] & kFace) {
            if (seen % step == 0) sample.push_back(i);
            ++seen;
        }
    std::array<LogStats, 3> out;
    std::vector<double> logs(sample.size());
    for (int c = 0; c < 3; ++c) {
        const float* I = p.rgb[c];
        const float* row = light.row(c);
        parallel_for(0, std::int64_t(sample.size()), kGrain, [&](std::int64_t b, std::int64_t e) {
            for (std::int64_t k = b; k < e; ++k) {
                const std::size_t i = sample[std::size_t(k)];
                double v = std::nan("");
                if (solve_eligible(p, i, c) && I[i] > 0.0f) {
                    double basis[9];
                    p.basis(i, basis);
                    double s = 0.0;
                    for (int t = 0; t < 9; ++t) s += basis[t] * row[t];
                    if (s > eps[std::size_t(c)]) v = std::log(double(I[i]) / s);
                }
                logs[std::size_t(k)] = v;
            }
        });
        std::vector<double> finite;
        finite.reserve(logs.size());
        for (double v : logs)
            if (!std::isnan(v)) finite.push_back(v);
        LogStats& st = out[std::size_t(c)];
        st.sigma = sigma_floor;
        if (finite.empty()) continue;
        st.median = median_of(finite);
        for (double& v : finite) v = std::abs(v - st.median);
        st.sigma = std::max(1.4826 * median_of(std::move(finite)), sigma_floor);
    }
    return out;
}

std::array<double, 3> mean_shading(const Prepared& p, const ShLight& light)
{
    struct Acc {
        std::array<double, 3> sum{};
        std::int64_t n = 0;
    };
    const Acc a = parallel_reduce(
        0, std::int64_t(p.count), kGrain, Acc{},
        [&](std::int64_t b, std::int64_t e) {
            Acc k;
            for (std::int64_t ii = b; ii < e; ++ii) {
                const auto i = std::size_t(ii);
                if (!(p.flags[i] & kFace)) continue;
                double basis[9];
                p.basis(i, basis);
                for (int c = 0; c < 3; ++c) {
                    const float* row = light.row(c);
                    double s = 0.0;
                    for (int t = 0; t < 9; ++t) s += basis[t] * row[t];
                    k.sum[std::size_t(c)] += s;
                }
                ++k.n;
            }
            return k;
        },
        [](Acc& acc, const Acc& part) {
            for (std::size_t c = 0; c < 3; ++c) acc.sum[c] += part.sum[c];
            acc.n += part.n;
        });
    std::array<double, 3> out{};
    if (a.n > 0)
        for (std::size_t c = 0; c < 3; ++c) out[c] = a.sum[c] / double(a.n);
    return out;
}

void write_shading(const std::array<float*, 3>& shading, const Prepared& p, const ShLight& light)
{
    parallel_for(0, std::int64_t(p.count), kGrain, [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t ii = b; ii < e; ++ii) {
            const auto i = std::size_t(ii);
            if (!(p.flags[i] & kOutput)) {
                for (int c = 0; c < 3; ++c)
                    if (shading[c]) shading[c][i] = 0.0f;
                continue;
            }
            double basis[9];
            p.basis(i, basis);
            for (int c = 0; c < 3; ++c) {
                if (!shading[c]) continue;
                const float* row = light.row(c);
                double s = 0.0;
                for (int t = 0; t < 9; ++t) s += basis[t] * row[t];
                shading[c][i] = float(s);
            }
        }
    });
}

}  // namespace facerelight::albedo_detail
