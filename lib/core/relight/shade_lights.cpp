#include "relight/shade_lights.h"

#include "relight/pass_counters.h"

#include <facerelight/parallel.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace facerelight::relight_detail {
namespace {

constexpr std::int64_t kRows = 8;

void point_of(const FaceFrame& f, std::size_t g, float p[3])
{
    const float* const* P = f.layers.position;
    if (P[0]) {
        p[0] = P[0][g];
        p[1] = P[1][g];
        p[2] = P[2][g];
    } else {
        p[0] = p[1] = p[2] = 0.0f;
    }
}

float diffuse_term(float nl, float wrap)
{
    return wrap > 0.0f ? std::max(0.0f, (nl + wrap) / (1.0f + wrap)) : std::max(0.0f, nl);
}

// Calls fn(local index, global index, normal) for each face pixel of the box.
template <class Fn>
void for_face_pixels(const FaceFrame& f, const Fn& fn)
{
    const float* const* N = f.layers.normal;
    parallel_for(0, f.height, kRows, [&](std::int64_t j0, std::int64_t j1) {
        for (std::int64_t j = j0; j < j1; ++j)
            for (int i = 0; i < f.width; ++i) {
                const std::size_t g = f.global(i, int(j));
                const float n[3] = {N[0][g], N[1][g], N[2][g]};
                if (n[0] == 0.0f && n[1] == 0.0f && n[2] == 0.0f) continue;
                fn(std::size_t(j) * std::size_t(f.width) + std::size_t(i), g, n);
            }
    });
}

}  // namespace

void shade_sh(ShadingBuffers& out, const FaceFrame& frame, const ShLight& light)
{
    count_pass_execution(PassKind::DiffuseSh);
    const ShLight L = light;
    const float* const* N = frame.layers.normal;
    // One row at a time through the SH module's kernel: dst_c += B(n)·L_c where the normal is
    // not (0, 0, 0), the old value kept bit for bit outside the face.
    parallel_for(0, frame.height, kRows, [&](std::int64_t j0, std::int64_t j1) {
        for (std::int64_t j = j0; j < j1; ++j) {
            const std::size_t g = frame.global(0, int(j));
            const std::size_t k = std::size_t(j) * std::size_t(frame.width);
            sh_shade_span(out.shading[0].data() + k, out.shading[1].data() + k,
                          out.shading[2].data() + k, N[0] + g, N[1] + g, N[2] + g,
                          std::size_t(frame.width), L, ShadeMode::Accumulate);
        }
    });
}

void shade_exact(ShadingBuffers& out, const FaceFrame& frame, const ExactLight& light,
                 const float* visibility)
{
    count_pass_execution(PassKind::DiffuseExact);
    for_face_pixels(frame, [&](std::size_t k, std::size_t g, const float n[3]) {
        float p[3], l[3], falloff;
        point_of(frame, g, p);
        light.at(p, l, falloff);
        const float v = visibility ? visibility[k] : 1.0f;
        const float d =
            diffuse_term(n[0] * l[0] + n[1] * l[1] + n[2] * l[2], light.wrap) * falloff * v;
        for (int c = 0; c < 3; ++c) out.shading[c][k] += light.rgb[c] * d;
    });
}

void shade_specular(ShadingBuffers& out, const FaceFrame& frame, const ExactLight& light,
                    const float* visibility)
{
    count_pass_execution(PassKind::Specular);
    const float r = light.specular.roughness;
    const float a2 = (r * r) * (r * r);  // α², α = r²
    const float k = light.specular.intensity;
    for_face_pixels(frame, [&](std::size_t idx, std::size_t g, const float n[3]) {
        float p[3], l[3], falloff;
        point_of(frame, g, p);
        light.at(p, l, falloff);
        const float nl = n[0] * l[0] + n[1] * l[1] + n[2] * l[2];
        const float nv = n[2];
        if (!(nl > 0.0f) || !(nv > 0.0f)) return;
        float h[3] = {l[0], l[1], l[2] + 1.0f};
        const float hl = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
        if (!(hl > 1e-6f)) return;
        const float nh = (n[0] * h[0] + n[1] * h[1] + n[2] * h[2]) / hl;
        const float q = nh * nh * (a2 - 1.0f) + 1.0f;
        const float D = a2 / (float(M_PI) * q * q);
        const float V = 0.5f / (nl * std::sqrt(nv * nv * (1.0f - a2) + a2) +
                                nv * std::sqrt(nl * nl * (1.0f - a2) + a2));
        const float vis = visibility ? visibility[idx] : 1.0f;
        const float s = k * D * V * nl * falloff * vis;
        for (int c = 0; c < 3; ++c) out.specular[c][idx] += light.rgb[c] * s;
    });
}

CollapseError collapse_error(const FaceFrame& frame, const ShLight& sh,
                             const std::vector<ExactLight>& lights)
{
    count_pass_execution(PassKind::CollapseCheck);
    struct Acc {
        double max = 0.0, sum2 = 0.0;
        long count = 0;
    };
    const float* const* N = frame.layers.normal;
    const Acc acc = parallel_reduce(
        0, frame.height, kRows, Acc{},
        [&](std::int64_t j0, std::int64_t j1) {
            Acc a;
            for (std::int64_t j = j0; j < j1; ++j)
                for (int i = 0; i < frame.width; ++i) {
                    const std::size_t g = frame.global(i, int(j));
                    const float n[3] = {N[0][g], N[1][g], N[2][g]};
                    if (n[0] == 0.0f && n[1] == 0.0f && n[2] == 0.0f) continue;
                    float b[9];
                    sh_basis(n[0], n[1], n[2], b);
                    float exact[3] = {0.0f, 0.0f, 0.0f};
                    for (const ExactLight& light : lights) {
                        float p[3], l[3], falloff;
                        point_of(frame, g, p);
                        light.at(p, l, falloff);
                        const float d =
                            diffuse_term(n[0] * l[0] + n[1] * l[1] + n[2] * l[2], light.wrap) *
                            falloff;
                        for (int c = 0; c < 3; ++c) exact[c] += light.rgb[c] * d;
                    }
                    for (int c = 0; c < 3; ++c) {
                        float s = 0.0f;
                        for (int t = 0; t < 9; ++t) s += b[t] * sh.at(c, t);
                        const double diff = std::fabs(double(s) - double(exact[c]));
                        a.max = std::max(a.max, diff);
                        a.sum2 += diff * diff;
                        ++a.count;
                    }
                }
            return a;
        },
        [](Acc& x, const Acc& y) {
            x.max = std::max(x.max, y.max);
            x.sum2 += y.sum2;
            x.count += y.count;
        });
    CollapseError e;
    e.max = float(acc.max);
    e.rms = acc.count ? float(std::sqrt(acc.sum2 / double(acc.count))) : 0.0f;
    return e;
}

}  // namespace facerelight::relight_detail
