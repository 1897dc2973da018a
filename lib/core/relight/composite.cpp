#include "relight/composite.h"

#include "relight/pass_counters.h"

#include <facerelight/parallel.h>

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>

namespace facerelight::relight_detail {
namespace {

// Version 2: the floor of the old shading's luminance in the ratio beyond the face's core, as a
// fraction of its mean over the face (the extension's albedo uses the same floor).
constexpr double kPortraitRatioFloor = 0.1;
// Version 2: beyond the face the gain s_new/s_old rolls off smoothly toward this many times
// (two stops). The old light there is extrapolated from the face: where it is underestimated
// (a surface turned away from the face's light — a car seat, a shoulder in the dark) the plain
// ratio multiplies by up to 1/floor and blows the pixel out.
constexpr float kPortraitMaxGain = 4.0f;

// Gain above 1 compressed toward kPortraitMaxGain (continuous, slope 1 at 1).
float soft_gain(float g)
{
    if (!(g > 1.0f)) return g;
    const float room = kPortraitMaxGain - 1.0f;
    return 1.0f + room * (1.0f - std::exp(-(g - 1.0f) / room));
}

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
    // Hair (hair.A of a version-2 file) is relit by the ratio in either mode: its geometry is
    // only approximate, and the ratio keeps its texture and highlights; hair.A itself is the
    // continuous weight between the two modes. Speculars are toned down on it (a skin lobe is
    // not hair's).
    const float* hair = f.layers.hair;
    const bool portrait = in.albedo_weight != nullptr;
    float guard[3] = {0.0f, 0.0f, 0.0f};
    // Version 2: the old light's colour over the face (its mean shading per channel, relative to
    // its luminance) and the floor of the old luminance in the ratio beyond the face's core.
    float colour[3] = {1.0f, 1.0f, 1.0f}, floor_y = kMinRatioGuard;
    if (ratio || hair || portrait) {
        const std::array<double, 3> m = mean_source_shading(f);
        for (int c = 0; c < 3; ++c) {
            // A face whose mean source shading is ≤ 0 is relit in the albedo mode (guard 0).
            const float g = float(double(in.ratio_guard) * m[std::size_t(c)]);
            guard[c] = g > 0.0f ? std::max(g, kMinRatioGuard) : 0.0f;
        }
        const double my = 0.2126 * m[0] + 0.7152 * m[1] + 0.0722 * m[2];
        if (my > 0.0) {
            for (int c = 0; c < 3; ++c)
                colour[c] = float(std::max(m[std::size_t(c)], 1e-3 * my) / my);
            floor_y = std::max(kMinRatioGuard, float(kPortraitRatioFloor * my));
        }
    }
    const aov::FaceLayers& src = f.layers;
    parallel_for(0, f.height, 8, [&](std::int64_t j0, std::int64_t j1) {
        for (std::int64_t j = j0; j < j1; ++j)
            for (int i = 0; i < f.width; ++i) {
                const std::size_t k = std::size_t(j) * std::size_t(f.width) + std::size_t(i);
                const std::size_t g = f.global(i, int(j));
                // The new shading is stored last: shading_out may be the source's own planes (a
                // relight in place, relight.h), which the pixel's relight below still reads.
                float shading_new[3];
                for (int c = 0; c < 3; ++c)
                    shading_new[c] = (1.0f - t) * src.shading[c][g] + t * L.shading[c][k];
                const float w = t * weight[k];
                if (!(w > 0.0f)) {
                    for (int c = 0; c < 3; ++c) shading_out[c][g] = shading_new[c];
                    continue;
                }
                const float a = f.alpha ? f.alpha[g] : 1.0f;
                const float h = hair ? std::clamp(hair[g], 0.0f, 1.0f) : 0.0f;
                const float ratio_weight = ratio ? 1.0f : h;
                // Version 2: beyond the face's core the person's change of light is added to
                // the pixel, I + A·ρ·(s_new − s_old) — the compositing of a relit foreground,
                // exact for any coverage (hair strands, the outline mix the person with the
                // background; ρ is the person's albedo there) and the ratio relight
                // I·s_new/s_old on a fully covered one; it passes continuously into the
                // mode's result inside the face (albedo_weight: 0 at mask.A's edge, 1 inside).
                const float aw = in.albedo_weight ? (*in.albedo_weight)[k] : 1.0f;
                const float s_old_y = 0.2126f * src.shading[0][g] + 0.7152f * src.shading[1][g] +
                                      0.0722f * src.shading[2][g];
                const bool solid = src.mask[g] > 0.0f || !src.matte || src.matte[g] >= 0.98f;
                // The roll-off of the gain beyond the face, on its luminance (the same factor for
                // every channel keeps the new light's colour).
                float gain_scale = 1.0f;
                if (aw < 1.0f) {
                    const float y_new =
                        std::max(0.2126f * L.shading[0][k] + 0.7152f * L.shading[1][k] +
                                     0.0722f * L.shading[2][k],
                                 0.0f);
                    const float gy = y_new / std::max(s_old_y, floor_y);
                    if (gy > 1.0f) gain_scale = soft_gain(gy) / gy;
                }
                for (int c = 0; c < 3; ++c) {
                    const float s_new = L.shading[c][k];
                    float relit = a * src.albedo[c][g] * s_new;
                    if (ratio_weight > 0.0f && guard[c] > 0.0f && aw > 0.0f) {
                        // Trust I·s_new/s_old only where s_old is well above 0; blend smoothly
                        // to the albedo result below (REFERENCE_FIGURES: the unguarded ratio
                        // explodes where the estimated shading is ~0 or negative).
                        const float s_old = src.shading[c][g];
                        const float lo = 0.5f * guard[c];
                        const float alpha = ratio_weight * smoothstep(lo, guard[c], s_old);
                        if (alpha > 0.0f) {
                            const float r = src.rgb[c][g] * s_new / std::max(s_old, lo);
                            relit = alpha * r + (1.0f - alpha) * relit;
                        }
                    }
                    if (aw < 1.0f) {
                        // The old light is only known on the face: beyond it (and on the
                        // face's rim, at normals it hardly saw) its channels drift apart, so
                        // the ratio divides by its luminance (floored) in the face's mean light
                        // colour. The foreground is the pixel itself where the person covers
                        // it, the person's albedo × that old light where the matte is
                        // fractional — never more than the pixel, never below 0 (the
                        // per-channel shading near the face can be negative: a green or
                        // magenta line along the jaw under a strong rim).
                        const float s_old = std::max(s_old_y, floor_y) * colour[c];
                        const float fg = solid ? src.rgb[c][g]
                                               : std::clamp(a * src.albedo[c][g] * s_old, 0.0f,
                                                            std::max(src.rgb[c][g], 0.0f));
                        const float delta =
                            src.rgb[c][g] +
                            fg * (gain_scale * std::max(s_new, 0.0f) / s_old - 1.0f);
                        relit = aw * relit + (1.0f - aw) * delta;
                    }
                    if (has_spec) relit += a * L.specular[c][k] * (1.0f - 0.8f * h);
                    // NaN fails the comparison and becomes 0; +Inf stops at FLT_MAX.
                    relit = relit >= 0.0f ? std::min(relit, FLT_MAX) : 0.0f;
                    const float in_c = src.rgb[c][g];
                    rgb_out[c][g] = (1.0f - w) * in_c + w * relit;
                }
                for (int c = 0; c < 3; ++c) shading_out[c][g] = shading_new[c];
            }
    });
}

}  // namespace facerelight::relight_detail
