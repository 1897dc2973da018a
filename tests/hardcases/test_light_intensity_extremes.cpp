// Family: huge and tiny light intensities. Scene files allow intensity and colour up to 1e6 and
// exposure ±30 stops: the relit radiance can reach ~1e21 (finite in float, far beyond half) or
// fall to ~1e-39 (denormal). Relighting must stay linear in the light where nothing saturates,
// never produce Inf/NaN, and match_exposure must bring any rig back to the face's exposure (or
// leave an unmatchable, black one as given). The decomposition of a photo scaled by 1e6 or 1e-6
// must stay finite: its pixels are all "saturated" or all "near-black" for the display-range
// thresholds, which the solve reports instead of failing.
#include "hardcase_util.h"

#include <facerelight/aov.h>
#include <facerelight/lighting.h>
#include <facerelight/relight.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace facerelight;
using namespace facerelight::hardcase;

namespace {

Scene key_light(float intensity, float colour)
{
    Scene s;
    s.name = "key";
    Light l;
    l.type = LightType::Directional;
    l.direction = Eigen::Vector3f(0.3f, 0.4f, 0.866f).normalized();
    l.intensity = intensity;
    l.color = Eigen::Vector3f::Constant(colour);
    s.lights = {l};
    return s;
}

}  // namespace

TEST(LightIntensityExtremes, HugeAndTinyLightsRelightLinearlyAndFinitely)
{
    SyntheticAovOptions so;
    so.width = so.height = 96;
    const Image aov = make_synthetic_aov(so);
    RelightOptions ro;
    ro.feather_px = 0.0f;  // every face pixel fully relit: relit = ρ·s_new exactly
    const Image unit = relight_twice(aov, key_light(1.0f, 1.0f), ro);
    const float* mask = aov.find("mask.A")->data();
    const float* r1 = unit.find("R")->data();
    struct Case {
        float intensity, colour, exposure;
    };
    for (const Case& c : {Case{1e6f, 1e6f, 30.0f}, Case{1e6f, 1.0f, 0.0f}, Case{1e-30f, 1.0f, 0.0f},
                          Case{1e-6f, 1e-6f, -30.0f}, Case{0.0f, 1.0f, 0.0f}}) {
        SCOPED_TRACE(c.intensity * c.colour);
        RelightOptions o = ro;
        o.exposure = c.exposure;
        const Image out = relight_twice(aov, key_light(c.intensity, c.colour), o);
        const double k = double(c.intensity) * c.colour * std::exp2(double(c.exposure));
        const float* r = out.find("R")->data();
        for (std::size_t i = 0; i < out.pixel_count(); ++i) {
            ASSERT_GE(r[i], 0.0f) << i;
            if (mask[i] == 1.0f && r1[i] > 1e-3f && k > 1e-30) {
                // Linear in the light, to float precision (k·ρ·s may leave float's normal range).
                const double expect = k * double(r1[i]);
                if (expect < 1e30 && expect > 1e-30) {
                    ASSERT_NEAR(r[i] / expect, 1.0, 1e-4) << i;
                }
            }
        }
        // shading.* carries the new light too.
        const float* s = out.find("shading.G")->data();
        for (std::size_t i = 0; i < out.pixel_count(); ++i) {
            ASSERT_TRUE(std::isfinite(s[i]));
        }
    }
}

TEST(LightIntensityExtremes, MatchExposureTamesHugeLightsAndKeepsBlackOnes)
{
    SyntheticAovOptions so;
    so.width = so.height = 96;
    const Image aov = make_synthetic_aov(so);
    RelightOptions ro;
    ro.match_exposure = true;
    ro.feather_px = 0.0f;  // fully relit wherever mask.A = 1
    RelightResult big, small, black;
    const Image a = relight_twice(aov, key_light(1e6f, 1e6f), ro, &big);
    const Image b = relight_twice(aov, key_light(1e-30f, 1.0f), ro, &small);
    const Image c = relight_twice(aov, key_light(0.0f, 1.0f), ro, &black);
    EXPECT_LT(big.exposure_gain, 1e-9f);
    EXPECT_GT(big.exposure_gain, 0.0f);
    // Matched: the face is as bright as before, whatever the rig's scale.
    for (const char* ch : {"R", "G", "B"}) {
        EXPECT_TRUE(channel_within(a, ch, 0.0f, 4.0f));
        EXPECT_TRUE(channel_within(b, ch, 0.0f, 4.0f));
    }
    // A black rig cannot be matched: left black (gain 1), not divided by 0.
    EXPECT_EQ(black.exposure_gain, 1.0f);
    std::vector<float> inside(aov.pixel_count());
    for (std::size_t i = 0; i < inside.size(); ++i)
        inside[i] = aov.find("mask.A")->data()[i] == 1.0f ? 1.0f : 0.0f;
    EXPECT_EQ(masked_mean(c, "R", inside.data()), 0.0);
}

TEST(LightIntensityExtremes, PhotoScaledByAMillionOrAMillionthDecomposesFinitely)
{
    for (float k : {1e6f, 1e-6f, 1e30f}) {
        SCOPED_TRACE(k);
        AlbedoCase s = sphere_case(96, 0.3f, Eigen::Vector3f(0.3f, 0.3f, 0.9f), 0.2f, 0.5f);
        for (int c = 0; c < 3; ++c)
            for (float& v : s.rgb[c]) v *= k;
        for (AlbedoMethod m : {AlbedoMethod::Robust, AlbedoMethod::Thesis}) {
            AlbedoOptions o;
            o.method = m;
            const AlbedoResult r = s.solve_twice(o);
            EXPECT_TRUE(s.outputs_valid(r));
            if (m == AlbedoMethod::Robust) {
                EXPECT_FALSE(r.warning.empty()) << "saturated / black pixels must be reported";
            }
        }
    }
}
