// confidence.Y of the decomposition (DESIGN §5; the factors are listed in albedo.h).
//
// Every factor is 1 on well-lit diffuse skin and falls to 0 where the Lambertian model with a
// face-typical albedo does not explain the pixel:
//  - saturation: any input channel ≥ saturation → 0;
//  - near-black: ramps from 0 at black_level to 1 at twice black_level (brightest channel);
//  - grazing: ramps from 0 at N.Z = grazing_nz/2 to 1 at 1.5·grazing_nz;
//  - shading: ramps from 0 at 5 % to 1 at 20 % of the face's mean shading (attached shadow: the
//    division I/s is unreliable);
//  - robust residual: Tukey biweight of (log(I/s) − median)/(tukey_c·σ) against the face's log
//    albedo statistics (cast shadows are far below, highlights far above); σ is floored at 0.1 so
//    that a perfectly uniform albedo does not make every small model error an outlier;
//  - clamp residual: 1 − |I − ρ·s| / I where the albedo was clamped or blended.
// The channel factors are combined by their minimum.
#include "albedo_common.h"

#include <facerelight/parallel.h>

#include <algorithm>
#include <cmath>

namespace facerelight::albedo_detail {

void write_confidence(float* confidence, const Prepared& p, const ShLight& light,
                      const std::array<const float*, 3>& albedo, const AlbedoOptions& options)
{
    if (!confidence) return;
    constexpr double kSigmaFloor = 0.1;
    const std::array<double, 3> s_ref = mean_shading(p, light);
    std::array<double, 3> eps{};
    for (std::size_t c = 0; c < 3; ++c) eps[c] = 0.05 * std::abs(s_ref[c]);
    const std::array<LogStats, 3> stats = log_albedo_stats(p, light, eps, kSigmaFloor);
    const double black = options.black_level;
    const double graze = options.grazing_nz;
    const double tukey = std::max(double(options.tukey_c), 1e-6);

    parallel_for(0, std::int64_t(p.count), kGrain, [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t ii = b; ii < e; ++ii) {
            const auto i = std::size_t(ii);
            const std::uint8_t f = p.flags[i];
            if (!(f & kOutput) || (f & (kBadInput | kSaturated))) {
                confidence[i] = 0.0f;
                continue;
            }
            double conf = 1.0;
            double vmax = 0.0;
            for (int c = 0; c < 3; ++c) vmax = std::max(vmax, double(p.rgb[c][i]));
            if (black > 0.0) conf *= std::clamp(vmax / black - 1.0, 0.0, 1.0);
            const double nz = p.normal[3 * i + 2];
            conf *= graze > 0.0 ? std::clamp((nz - 0.5 * graze) / graze, 0.0, 1.0)
                                : (nz > 0.0 ? 1.0 : 0.0);
            double basis[9];
            p.basis(i, basis);
            double channel_min = 1.0;
            for (int c = 0; c < 3 && conf > 0.0; ++c) {
                const float* row = light.row(c);
                double s = 0.0;
                for (int t = 0; t < 9; ++t) s += basis[t] * row[t];
                const double ref = s_ref[std::size_t(c)];
                const double fs = ref > 0.0 ? std::clamp((s / ref - 0.05) / 0.15, 0.0, 1.0) : 0.0;
                double fc = fs;
                const double I = p.rgb[c][i];
                if (fc > 0.0) {
                    if (I > 0.0) {
                        const LogStats& st = stats[std::size_t(c)];
                        const double u = (std::log(I / s) - st.median) / (tukey * st.sigma);
                        fc *= std::abs(u) < 1.0 ? (1.0 - u * u) * (1.0 - u * u) : 0.0;
                    } else {
                        fc = 0.0;
                    }
                }
                if (fc > 0.0 && albedo[std::size_t(c)]) {
                    const double rho = albedo[std::size_t(c)][i];
                    const double res = std::abs(I - rho * s) / std::max({I, black, 1e-6});
                    fc *= 1.0 - std::clamp(res, 0.0, 1.0);
                }
                channel_min = std::min(channel_min, fc);
            }
            conf *= channel_min;
            confidence[i] = std::isfinite(conf) ? float(std::clamp(conf, 0.0, 1.0)) : 0.0f;
        }
    });
}

}  // namespace facerelight::albedo_detail
