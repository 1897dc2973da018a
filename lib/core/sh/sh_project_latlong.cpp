// Projection of a lat-long environment map onto radiance SH with exact per-pixel solid angles.
//
// OpenEXR's lat-long convention (ImfEnvmap.h/.cpp, LatLongMap::direction) puts the pixel CENTRES
// on the poles and on the ±π meridian: for a W×H map, pixel (u, v) has
//   latitude  θ_v = π/2 − π·v/(H−1),   longitude φ_u = π − 2π·u/(W−1),
//   direction (sin φ·cos θ, sin θ, cos φ·cos θ).
// Each pixel stands for the cell of half a step around its centre, clipped at the poles and at
// φ = ±π, whose solid angle ∫∫ cos θ dθ dφ is Δφ_u·(sin θ_hi − sin θ_lo) with Δφ_u = 2π/(W−1)
// (half of it in the first and last columns, which both sample the ±π meridian). The cells tile
// the sphere, so the weights sum to 4π exactly.
#include "sh/sh_real.h"

#include <facerelight/error.h>
#include <facerelight/parallel.h>
#include <facerelight/sh.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace facerelight {

namespace {

using Acc = std::array<double, 27>;
constexpr std::int64_t kRowsPerBlock = 8;

}  // namespace

ShLight sh_project_latlong(const float* r, const float* g, const float* b, int width, int height,
                           float rotate_deg)
{
    using sh_detail::kPi;
    if (!r || !g || !b) throw Error("sh_project_latlong: null channel pointer");
    if (width < 2 || height < 2)
        throw Error("sh_project_latlong: lat-long map of " + std::to_string(width) + "x" +
                    std::to_string(height) + " is too small (needs at least 2x2)");
    if (!std::isfinite(rotate_deg))
        throw Error("sh_project_latlong: rotation is not a finite number of degrees");

    const double dlat = kPi / double(height - 1), dlon = 2.0 * kPi / double(width - 1);
    // Turning the map by α about +y (right-handed) maps the direction at longitude φ to φ + α.
    const double alpha = double(rotate_deg) * kPi / 180.0;
    const std::size_t w = static_cast<std::size_t>(width);
    std::vector<double> sin_lon(w), cos_lon(w), col_weight(w);
    for (int u = 0; u < width; ++u) {
        const double lon = kPi - dlon * u + alpha;
        sin_lon[std::size_t(u)] = std::sin(lon);
        cos_lon[std::size_t(u)] = std::cos(lon);
        col_weight[std::size_t(u)] = (u == 0 || u == width - 1) ? 0.5 * dlon : dlon;
    }
    const float* channels[3] = {r, g, b};

    const Acc sum = parallel_reduce(
        0, std::int64_t(height), kRowsPerBlock, Acc{},
        [&](std::int64_t v0, std::int64_t v1) {
            Acc acc{};
            for (std::int64_t v = v0; v < v1; ++v) {
                const double lat = 0.5 * kPi - dlat * double(v);
                const double hi = std::min(lat + 0.5 * dlat, 0.5 * kPi);
                const double lo = std::max(lat - 0.5 * dlat, -0.5 * kPi);
                const double row_weight = std::sin(hi) - std::sin(lo);
                const double y = std::sin(lat), cos_lat = std::cos(lat);
                for (std::size_t u = 0; u < w; ++u) {
                    double basis[9];
                    sh_detail::real_sh9(sin_lon[u] * cos_lat, y, cos_lon[u] * cos_lat, basis);
                    const double weight = row_weight * col_weight[u];
                    for (int c = 0; c < 3; ++c) {
                        const float value = channels[c][std::size_t(v) * w + u];
                        if (!std::isfinite(value))
                            throw Error("sh_project_latlong: non-finite value at pixel (" +
                                        std::to_string(u) + ", " + std::to_string(v) + ")");
                        const double wv = weight * double(value);
                        for (int k = 0; k < 9; ++k) acc[std::size_t(c * 9 + k)] += wv * basis[k];
                    }
                }
            }
            return acc;
        },
        [](Acc& total, const Acc& part) {
            for (std::size_t i = 0; i < total.size(); ++i) total[i] += part[i];
        });

    std::array<float, 27> radiance{};
    for (std::size_t i = 0; i < 27; ++i) radiance[i] = float(sum[i]);
    return sh_from_radiance(radiance);
}

}  // namespace facerelight
