#include "relight/composite.h"

#include "relight/pass_counters.h"

#include <facerelight/parallel.h>

#include <algorithm>
#include <array>
#include <cfloat>

namespace facerelight::relight_detail {
namespace {

float smoothstep(float e0, float e1, float x)
{
    const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
    return t * t * (3.0f - 2.0f * t);
}

// Mean of the source shading per channel over the face (mask > 0.5), for the ratio guard.
std::array<double, 3> mean_source_shading(const FaceFrame& f)
{
    struct Acc {
        double sum[3] = {0.0, 0.0, 0.0};
        double n = 0.0;
    };
    const Acc a = parallel_reduce(
        0, f.height, 16, Acc{},
        [&](std::int64_t j0, std::int64_t j1) {
            Acc acc;
            for (std::int64_t j = j0; j < j1; ++j)
                for (int i = 0; i < f.width; ++i) {
                    const std::size_t g = f.global(i, int(j));
                    if (!(f.layers.mask[g] > 0.5f) || !f.on_face(g)) continue;
                    for (int c = 0; c < 3; ++c) acc.sum[c] += f.layers.shading[c][g];
                    acc.n += 1.0;
                }
            return acc;
        },
        [](Acc& x, const Acc& y) {
            for (int c = 0; c < 3; ++c) x.sum[c] += y.sum[c];
            x.n += y.n;
        });
    std::array<double, 3> m{0.0, 0.0, 0.0};
    if (a.n > 0.0)
        for (int c = 0; c < 3; ++c) m[std::size_t(c)] = a.sum[c] / a.n;
    return m;
}

}  // namespace

void composite(float* const rgb_out[3], float* const shading_out[3], const CompositeInputs& in)
{
    count_pass_execution(PassKind::Composite);
    const FaceFrame& f = *in.frame;
    const ShadingBuffers& L = *in.light;
    const std::vector<float>& weight = *in.weight;
    const bool ratio = in.mode == RelightMode::Ratio;
    const bool has_spec = !L.specular[0].empty();
    const float t = in.strength;
    float guard[3] = {0.0f, 0.0f, 0.0f};
    if (ratio) {
        const std::array<double, 3> m = mean_source_shading(f);
        for (int c = 0; c < 3; ++c) {
            // A face whose mean source shading is ≤ 0 is relit in the albedo mode (guard 0).
            const float g = float(double(in.ratio_guard) * m[std::size_t(c)]);
            guard[c] = g > 0.0f ? std::max(g, kMinRatioGuard) : 0.0f;
        }
    }
    const aov::FaceLayers& src = f.layers;
    parallel_for(0, f.height, 8, [&](std::int64_t j0, std::int64_t j1) {
        for (std::int64_t j = j0; j < j1; ++j)
            for (int i = 0; i < f.width; ++i) {
                const std::size_t k = std::size_t(j) * std::size_t(f.width) + std::size_t(i);
                const std::size_t g = f.global(i, int(j));
                for (int c = 0; c < 3; ++c)
                    shading_out[c][g] = (1.0f - t) * src.shading[c][g] + t * L.shading[c][k];
                const float w = t * weight[k];
                if (!(w > 0.0f)) continue;
                const float a = f.alpha ? f.alpha[g] : 1.0f;
                for (int c = 0; c < 3; ++c) {
                    const float s_new = L.shading[c][k];
                    float relit = a * src.albedo[c][g] * s_new;
                    if (ratio && guard[c] > 0.0f) {
                        // Trust I·s_new/s_old only where s_old is well above 0; blend smoothly
                        // to the albedo result below (REFERENCE_FIGURES: the unguarded ratio
                        // explodes where the estimated shading is ~0 or negative).
                        const float s_old = src.shading[c][g];
                        const float lo = 0.5f * guard[c];
                        const float alpha = smoothstep(lo, guard[c], s_old);
                        if (alpha > 0.0f) {
                            const float r = src.rgb[c][g] * s_new / std::max(s_old, lo);
                            relit = alpha * r + (1.0f - alpha) * relit;
                        }
                    }
                    if (has_spec) relit += a * L.specular[c][k];
                    // NaN fails the comparison and becomes 0; +Inf stops at FLT_MAX.
                    relit = relit >= 0.0f ? std::min(relit, FLT_MAX) : 0.0f;
                    const float in_c = src.rgb[c][g];
                    rgb_out[c][g] = (1.0f - w) * in_c + w * relit;
                }
            }
    });
}

}  // namespace facerelight::relight_detail
