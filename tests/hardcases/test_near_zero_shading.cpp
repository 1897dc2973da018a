// Family: near-zero shading under the source light. The albedo is ρ = I / (B·L): where B·L → 0
// (attached shadow, the terminator, a light that barely reaches a normal) the ratio explodes
// unless it is guarded. Both methods must give a finite, bounded albedo and zero confidence there,
// and the ratio relight mode (I · s_new / s_old) must fall back to the albedo mode where the
// source shading is ~0, whatever its absolute scale.
#include "hardcase_util.h"

#include <facerelight/aov.h>
#include <facerelight/relight.h>
#include <facerelight/sh.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace facerelight;
using namespace facerelight::hardcase;

TEST(NearZeroShading, SideLitSphereTerminatorGivesBoundedAlbedo)
{
    // A light at 85° to the side: half the sphere is in attached shadow, the rest has B·L from
    // 0 up; ambient 0 so that the shadowed pixels are exactly 0 and the terminator's are tiny.
    AlbedoCase s = sphere_case(128, 0.0f, Eigen::Vector3f(0.996f, 0.0f, 0.087f), 0.0f, 0.5f);
    for (AlbedoMethod m : {AlbedoMethod::Robust, AlbedoMethod::Thesis}) {
        AlbedoOptions o;
        o.method = m;
        const AlbedoResult r = s.solve_twice(o);
        EXPECT_TRUE(s.outputs_valid(r));
        const float hi = m == AlbedoMethod::Thesis ? 1.0f : 5.0f;
        for (int c = 0; c < 3; ++c)
            for (std::size_t i = 0; i < s.count(); ++i) {
                ASSERT_LE(s.albedo[c][i], hi) << i;
            }
        // Where the estimated shading is below 5 % of the face's mean, confidence is 0.
        double mean = 0.0, n = 0.0;
        for (std::size_t i = 0; i < s.count(); ++i)
            if (s.mask[i] > 0.0f) {
                mean += s.shading[1][i];
                n += 1.0;
            }
        mean /= n;
        for (std::size_t i = 0; i < s.count(); ++i)
            if (s.mask[i] > 0.0f && s.shading[1][i] < 0.05 * mean) {
                ASSERT_EQ(s.confidence[i], 0.0f) << i;
            }
    }
}

TEST(NearZeroShading, BrightPixelsWhereTheLightCannotReachAreClamped)
{
    // Inconsistent on purpose: pixels facing away from a frontal-left light still show 0.8 (a
    // second, unmodelled source). I / (B·L) there is huge or undefined.
    AlbedoCase s = sphere_case(128, 0.0f, Eigen::Vector3f(-0.7f, 0.0f, 0.7f), 0.0f, 0.5f);
    for (std::size_t i = 0; i < s.count(); ++i)
        if (s.mask[i] > 0.0f && s.normal[0][i] > 0.6f)
            for (int c = 0; c < 3; ++c) s.rgb[c][i] = 0.8f;
    for (AlbedoMethod m : {AlbedoMethod::Robust, AlbedoMethod::Thesis}) {
        AlbedoOptions o;
        o.method = m;
        o.nonnegative_light = false;  // plain least squares: B·L may pass through 0 and below
        const AlbedoResult r = s.solve_twice(o);
        EXPECT_TRUE(s.outputs_valid(r));
        const float hi = m == AlbedoMethod::Thesis ? 1.0f : 10.0f;
        for (int c = 0; c < 3; ++c)
            for (std::size_t i = 0; i < s.count(); ++i) {
                ASSERT_LE(s.albedo[c][i], hi) << i;
            }
    }
}

TEST(NearZeroShading, RatioModeFallsBackWhereTheSourceShadingVanishes)
{
    SyntheticAovOptions so;
    so.width = so.height = 96;
    const Image base = make_synthetic_aov(so);
    const Scene scene = scene_from_sh(sh_directional(Eigen::Vector3f(0.3f, 0.5f, 0.8f)), "key");
    // s_old = 0 on the left half of the face, and s_old scaled to 1e-30 everywhere (a face whose
    // shading layer is ~0 in absolute terms: its ratio guard would be ~1e-31).
    for (float scale : {1.0f, 1e-30f}) {
        SCOPED_TRACE(scale);
        Image aov = base;
        for (const char* c : {"shading.R", "shading.G", "shading.B"}) {
            float* s = aov.find(c)->mutable_data();
            for (std::size_t i = 0; i < aov.pixel_count(); ++i) {
                s[i] *= scale;
                if (i % std::size_t(so.width) < std::size_t(so.width / 2)) s[i] = 0.0f;
            }
        }
        RelightOptions ro;
        ro.mode = RelightMode::Ratio;
        const Image out = relight_twice(aov, scene, ro);
        // Bounded by the albedo-mode result where the ratio is not trusted: ρ·s_new ≤ 0.8·1.1.
        for (const char* c : {"R", "G", "B"}) {
            EXPECT_TRUE(channel_within(out, c, 0.0f, 2.0f));
        }
    }
}
