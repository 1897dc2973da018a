// Family: negative SH shading (ringing). Nine SH terms cannot carry a light from behind or a
// narrow lobe: their shading rings below 0 on part of the face. A relit colour must be clamped at
// 0 (shading.* keeps the signed value, relight.h), a negative source shading must not flip the
// ratio mode's sign, and an unconstrained solve that rings must still give albedo ≥ 0.
#include "hardcase_util.h"

#include <facerelight/aov.h>
#include <facerelight/lighting.h>
#include <facerelight/relight.h>
#include <facerelight/sh.h>

#include <gtest/gtest.h>

using namespace facerelight;
using namespace facerelight::hardcase;

TEST(NegativeShRinging, RelitColourIsClampedAtZeroShadingKeepsItsSign)
{
    SyntheticAovOptions so;
    so.width = so.height = 96;
    const Image aov = make_synthetic_aov(so);
    // A light 120° from the camera axis as SH-9: the clamped cosine's nine terms ring below 0
    // on the camera-facing normals (−0.04 per unit intensity at N = +z).
    const ShLight rim = sh_directional(Eigen::Vector3f(0.866f, 0.0f, -0.5f)) * 3.0f;
    const float centre = rim.shade(1, 0.0f, 0.0f, 1.0f);
    ASSERT_LT(centre, -0.05f);  // the ringing this case is about
    for (RelightMode mode : {RelightMode::Albedo, RelightMode::Ratio}) {
        RelightOptions ro;
        ro.mode = mode;
        const Image out = relight_twice(aov, scene_from_sh(rim, "rim-sh"), ro);
        for (const char* c : {"R", "G", "B"}) {
            EXPECT_TRUE(channel_within(out, c, 0.0f, 10.0f));
        }
        const float* s = out.find("shading.G")->data();
        const float* m = out.find("mask.A")->data();
        bool negative = false;
        for (std::size_t i = 0; i < out.pixel_count(); ++i)
            negative = negative || (m[i] > 0 && s[i] < 0);
        EXPECT_TRUE(negative) << "shading.* keeps the signed SH shading";
    }
    // The rim style (a rig, kept exact where SH-9 would ring).
    const Image out = relight_twice(aov, find_style("rim").scene, RelightOptions{});
    for (const char* c : {"R", "G", "B"}) {
        EXPECT_TRUE(channel_within(out, c, 0.0f, 10.0f));
    }
}

TEST(NegativeShRinging, NegativeSourceShadingDoesNotFlipTheRatio)
{
    SyntheticAovOptions so;
    so.width = so.height = 96;
    Image aov = make_synthetic_aov(so);
    // The decomposition's shading rang below 0 on the lower half of the face.
    for (const char* c : {"shading.R", "shading.G", "shading.B"}) {
        float* s = aov.find(c)->mutable_data();
        for (std::size_t i = aov.pixel_count() / 2; i < aov.pixel_count(); ++i)
            s[i] = -std::abs(s[i]);
    }
    RelightOptions ro;
    ro.mode = RelightMode::Ratio;
    const Image out = relight_twice(aov, find_style("loop").scene, ro);
    for (const char* c : {"R", "G", "B"}) {
        EXPECT_TRUE(channel_within(out, c, 0.0f, 10.0f));
    }
}

TEST(NegativeShRinging, UnconstrainedSolveOfABackLitFaceKeepsAlbedoNonNegative)
{
    // A light from behind-left (z < 0) lights only the limb; nine terms fitted to it ring.
    AlbedoCase s = sphere_case(128, 0.0f, Eigen::Vector3f(-0.8f, 0.1f, -0.6f), 0.02f, 0.5f);
    for (AlbedoMethod m : {AlbedoMethod::Robust, AlbedoMethod::Thesis}) {
        AlbedoOptions o;
        o.method = m;
        o.nonnegative_light = false;
        const AlbedoResult r = s.solve_twice(o);
        EXPECT_TRUE(s.outputs_valid(r));  // albedo ≥ 0, finite, confidence in [0, 1]
        bool rings = false;
        for (std::size_t i = 0; i < s.count(); ++i)
            rings = rings || (s.mask[i] > 0.0f && s.shading[1][i] < 0.0f);
        if (rings)
            for (std::size_t i = 0; i < s.count(); ++i)
                if (s.mask[i] > 0.0f && s.shading[1][i] <= 0.0f) {
                    ASSERT_EQ(s.confidence[i], 0.0f) << i;
                }
    }
}
