// Family: denormals. Values below FLT_MIN (1.2e-38) — in pixels, normals, the mask, the source
// shading, the albedo and the light — are legal floats that naive code turns into Inf (1/x) or
// into a "positive" guard that guards nothing. Every stage must give finite, bounded results, and
// the same bits with 1 and 2 threads (denormal arithmetic is as deterministic as any other).
#include "hardcase_util.h"

#include <facerelight/aov.h>
#include <facerelight/lighting.h>
#include <facerelight/relight.h>
#include <facerelight/sh.h>

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>

using namespace facerelight;
using namespace facerelight::hardcase;

namespace {

constexpr float kDenormal = 1e-40f;
static_assert(kDenormal < FLT_MIN && kDenormal > 0.0f, "a denormal");

}  // namespace

TEST(Denormals, DenormalPixelsNormalsAndMaskInTheAlbedoSolve)
{
    AlbedoCase s = sphere_case(96, 0.2f, Eigen::Vector3f(0.3f, 0.3f, 0.9f), 0.2f, 0.5f);
    for (std::size_t i = 0; i < s.count(); ++i) {
        if (s.mask[i] == 0.0f) {
            s.mask[i] = kDenormal;  // > 0: an output pixel, not a face pixel
            s.normal[2][i] = kDenormal;
            continue;
        }
        if (i % 3 == 0)
            for (int c = 0; c < 3; ++c) s.rgb[c][i] = kDenormal;
        if (i % 5 == 0) s.normal[0][i] = kDenormal;
    }
    for (AlbedoMethod m : {AlbedoMethod::Robust, AlbedoMethod::Thesis}) {
        AlbedoOptions o;
        o.method = m;
        const AlbedoResult r = s.solve_twice(o);
        EXPECT_TRUE(s.outputs_valid(r));
        EXPECT_LT(r.worst_condition, 1e30);
    }
    // An image that is denormal everywhere: nothing to see, nothing may blow up.
    for (int c = 0; c < 3; ++c)
        for (float& v : s.rgb[c]) v = kDenormal;
    const AlbedoResult r = s.solve_twice(AlbedoOptions{});
    EXPECT_TRUE(s.outputs_valid(r));
}

TEST(Denormals, DenormalSourceShadingAlbedoAndLightInTheRelight)
{
    SyntheticAovOptions so;
    so.width = so.height = 96;
    const Image base = make_synthetic_aov(so);
    const ShLight key = sh_directional(Eigen::Vector3f(0.3f, 0.5f, 0.8f));
    struct Case {
        const char* layer;
        bool ratio;
    };
    for (const Case& c :
         {Case{"shading", true}, Case{"albedo", false}, Case{"mask", false}, Case{"P", false}}) {
        SCOPED_TRACE(c.layer);
        Image aov = base;
        const std::string layer = c.layer;
        for (Channel& ch : aov.channels()) {
            if (ch.name().rfind(layer + ".", 0) != 0) continue;
            float* p = ch.mutable_data();
            for (std::size_t i = 0; i < ch.size(); ++i)
                if (p[i] != 0.0f) p[i] = std::copysign(kDenormal, p[i]);
        }
        RelightOptions ro;
        if (c.ratio) ro.mode = RelightMode::Ratio;
        Scene scene = scene_from_sh(key, "key");
        Light shadowed;
        shadowed.type = LightType::Directional;
        shadowed.direction = Eigen::Vector3f(-0.5f, 0.2f, 0.8f).normalized();
        shadowed.shadows = ShadowEffect{1.0f};
        scene.lights.push_back(shadowed);
        const Image out = relight_twice(aov, scene, ro);
        for (const char* ch : {"R", "G", "B"}) {
            EXPECT_TRUE(channel_within(out, ch, 0.0f, 4.0f));
        }
    }
    // A light whose every coefficient is denormal, with and without match_exposure.
    ShLight tiny;
    for (auto& v : tiny.c) v = kDenormal;
    for (bool match : {false, true}) {
        RelightOptions ro;
        ro.match_exposure = match;
        const Image out = relight_twice(base, scene_from_sh(tiny, "tiny"), ro);
        for (const char* ch : {"R", "G", "B"}) {
            EXPECT_TRUE(channel_within(out, ch, 0.0f, 4.0f));
        }
    }
}
