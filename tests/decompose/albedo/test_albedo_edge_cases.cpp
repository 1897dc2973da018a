// Ill-conditioned and hostile inputs for both methods, and determinism across thread counts.
#include <facerelight/albedo.h>
#include <facerelight/error.h>
#include <facerelight/parallel.h>

#include <gtest/gtest.h>

#include "synthetic_scene.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

using namespace facerelight;
using facerelight::test::make_scene;
using facerelight::test::Outputs;
using facerelight::test::Scene;
using facerelight::test::SceneOptions;

namespace {

void expect_all_finite(const Outputs& out, const AlbedoResult& r, const char* what)
{
    for (int c = 0; c < 3; ++c)
        for (std::size_t i = 0; i < out.albedo[c].size(); ++i) {
            ASSERT_TRUE(std::isfinite(out.albedo[c][i])) << what << " albedo " << i;
            ASSERT_TRUE(std::isfinite(out.shading[c][i])) << what << " shading " << i;
        }
    for (float v : out.confidence) {
        ASSERT_TRUE(std::isfinite(v)) << what;
        ASSERT_GE(v, 0.0f) << what;
        ASSERT_LE(v, 1.0f) << what;
    }
    for (float v : r.light.c) ASSERT_TRUE(std::isfinite(v)) << what;
    for (double v : r.condition) {
        ASSERT_TRUE(std::isfinite(v)) << what;
        ASSERT_GE(v, 1.0) << what;
    }
    ASSERT_TRUE(std::isfinite(r.worst_condition)) << what;
}

AlbedoOptions method(AlbedoMethod m)
{
    AlbedoOptions o;
    o.method = m;
    return o;
}

class AlbedoEdge : public ::testing::TestWithParam<AlbedoMethod> {};

}  // namespace

TEST_P(AlbedoEdge, AllNormalsEqual)
{
    Scene s = make_scene(SceneOptions{});
    for (std::size_t i = 0; i < s.count(); ++i) {
        s.nx[i] = 0.0f;
        s.ny[i] = 0.0f;
        s.nz[i] = 1.0f;
        s.mask[i] = 1.0f;
        s.image[i] = 0.4f;
    }
    Outputs out(s.count());
    const AlbedoResult r =
        estimate_albedo(out.dst, test::inputs_of(s, s.image), method(GetParam()));
    expect_all_finite(out, r, "equal normals");
    EXPECT_GE(r.worst_condition, 1e12);  // singular, recorded (1e30 stands for singular)
    EXPECT_TRUE(r.fallback_used);
    EXPECT_NE(r.warning.find("ill-conditioned"), std::string::npos) << r.warning;
    EXPECT_EQ(r.order_used[0], 0);
    // Order 0 explains a constant image exactly.
    for (std::size_t i = 0; i < s.count(); ++i)
        ASSERT_NEAR(out.albedo[0][i] * out.shading[0][i], 0.4f, 1e-4f);
}

TEST_P(AlbedoEdge, TinyFaceOfTwentyPixels)
{
    Scene s = make_scene(SceneOptions{});
    std::size_t kept = 0;
    for (std::size_t i = 0; i < s.count(); ++i) {
        if (s.mask[i] > 0.5f && kept < 20 && (i / std::size_t(s.width)) % 9 == 0 &&
            (i % std::size_t(s.width)) % 11 == 0)
            ++kept;
        else
            s.mask[i] = 0.0f;
    }
    ASSERT_EQ(kept, 20u);
    Outputs out(s.count());
    const AlbedoResult r =
        estimate_albedo(out.dst, test::inputs_of(s, s.image), method(GetParam()));
    expect_all_finite(out, r, "tiny face");
    EXPECT_EQ(r.face_pixels, 20u);
    EXPECT_TRUE(r.fallback_used);
    EXPECT_NE(r.warning.find("usable pixels"), std::string::npos) << r.warning;
    EXPECT_LE(r.order_used[0], 1);
    EXPECT_GT(r.worst_condition, 0.0);
}

TEST_P(AlbedoEdge, AllBlack)
{
    Scene s = make_scene(SceneOptions{});
    std::vector<float> black(s.count(), 0.0f);
    Outputs out(s.count());
    const AlbedoResult r = estimate_albedo(out.dst, test::inputs_of(s, black), method(GetParam()));
    expect_all_finite(out, r, "black");
    EXPECT_TRUE(r.fallback_used);
    EXPECT_FALSE(r.warning.empty());
    for (std::size_t i = 0; i < s.count(); ++i) {
        EXPECT_EQ(out.albedo[0][i], 0.0f);
        EXPECT_EQ(out.confidence[i], 0.0f);
    }
}

TEST_P(AlbedoEdge, AllWhite)
{
    Scene s = make_scene(SceneOptions{});
    std::vector<float> white(s.count(), 1.0f);
    Outputs out(s.count());
    const AlbedoResult r = estimate_albedo(out.dst, test::inputs_of(s, white), method(GetParam()));
    expect_all_finite(out, r, "white");
    EXPECT_NE(r.warning.find("saturated"), std::string::npos) << r.warning;
    for (float c : out.confidence) EXPECT_EQ(c, 0.0f);
    if (GetParam() == AlbedoMethod::Robust) {
        EXPECT_TRUE(r.fallback_used);
        EXPECT_NE(r.warning.find("all face pixels"), std::string::npos);
    }
}

TEST_P(AlbedoEdge, NonFinitePixelsAndNormals)
{
    SceneOptions so;
    so.patches = true;
    Scene s = make_scene(so);
    std::vector<float> image = s.image;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    std::vector<std::size_t> bad;
    for (std::size_t i = 0; i < s.count(); ++i) {
        if (s.mask[i] <= 0.5f) continue;
        if (i % 37 == 0) {
            image[i] = nan;
            bad.push_back(i);
        } else if (i % 41 == 0) {
            image[i] = inf;
            bad.push_back(i);
        } else if (i % 43 == 0) {
            s.nx[i] = nan;  // an unusable normal: treated as outside the face
        }
    }
    Outputs out(s.count());
    const AlbedoResult r = estimate_albedo(out.dst, test::inputs_of(s, image), method(GetParam()));
    expect_all_finite(out, r, "nan");
    EXPECT_NE(r.warning.find("non-finite"), std::string::npos) << r.warning;
    EXPECT_FALSE(r.fallback_used);
    for (std::size_t i : bad) {
        EXPECT_EQ(out.albedo[0][i], 0.0f);
        EXPECT_EQ(out.confidence[i], 0.0f);
    }
}

TEST_P(AlbedoEdge, BitIdenticalAcrossThreadCounts)
{
    SceneOptions so;
    so.size = 256;  // 65536 pixels: several blocks of every reduction
    so.patches = true;
    so.cast_shadow = true;
    so.specular = true;
    const Scene s = make_scene(so);
    auto run = [&](int threads) {
        set_thread_count(threads);
        auto out = std::make_unique<Outputs>(s.count());
        const AlbedoResult r =
            estimate_albedo(out->dst, test::inputs_of(s, s.image), method(GetParam()));
        return std::make_pair(std::move(out), r);
    };
    const auto a = run(1);
    const auto b = run(2);
    set_thread_count(0);
    EXPECT_EQ(a.second.light, b.second.light);
    EXPECT_EQ(a.second.worst_condition, b.second.worst_condition);
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(0, std::memcmp(a.first->albedo[c].data(), b.first->albedo[c].data(),
                                 s.count() * sizeof(float)));
        EXPECT_EQ(0, std::memcmp(a.first->shading[c].data(), b.first->shading[c].data(),
                                 s.count() * sizeof(float)));
    }
    EXPECT_EQ(0, std::memcmp(a.first->confidence.data(), b.first->confidence.data(),
                             s.count() * sizeof(float)));
}

TEST_P(AlbedoEdge, TikhonovFallbackBoundsTheCondition)
{
    Scene s = make_scene(SceneOptions{});
    AlbedoOptions o = method(GetParam());
    o.fallback = AlbedoOptions::Fallback::Tikhonov;
    o.max_condition = 10.0;  // a hemisphere of normals is ~500: force the ridge
    Outputs out(s.count());
    const AlbedoResult r = estimate_albedo(out.dst, test::inputs_of(s, s.image), o);
    expect_all_finite(out, r, "tikhonov");
    EXPECT_TRUE(r.fallback_used);
    EXPECT_NE(r.warning.find("Tikhonov"), std::string::npos) << r.warning;
    EXPECT_EQ(r.order_used[0], 2);
    EXPECT_GT(r.worst_condition, 10.0);  // recorded before regularisation
}

INSTANTIATE_TEST_SUITE_P(Methods, AlbedoEdge,
                         ::testing::Values(AlbedoMethod::Thesis, AlbedoMethod::Robust),
                         [](const auto& param_info) {
                             return std::string(albedo_method_name(param_info.param));
                         });

TEST(AlbedoInputsCheck, RejectsInconsistentInputsAndOptions)
{
    const Scene s = make_scene(SceneOptions{});
    Outputs out(s.count());
    AlbedoInputs in = test::inputs_of(s, s.image);
    in.count += 1;
    EXPECT_THROW(estimate_albedo(out.dst, in, {}), Error);
    in = test::inputs_of(s, s.image);
    in.normal[1] = nullptr;
    EXPECT_THROW(estimate_albedo(out.dst, in, {}), Error);
    in = test::inputs_of(s, s.image);
    AlbedoOptions o;
    o.order = 3;
    EXPECT_THROW(estimate_albedo(out.dst, in, o), Error);
    o = {};
    o.e = 1.5f;
    EXPECT_THROW(estimate_albedo(out.dst, in, o), Error);
    // Null outputs are allowed.
    AlbedoOutputs none;
    EXPECT_NO_THROW(estimate_albedo(none, in, {}));
}
