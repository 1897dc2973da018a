// The default method (AlbedoMethod::Robust) and confidence.Y on synthetic Lambertian scenes.
#include <facerelight/albedo.h>
#include <facerelight/error.h>

#include <gtest/gtest.h>

#include "synthetic_scene.h"

#include <cmath>

using namespace facerelight;
using facerelight::test::make_scene;
using facerelight::test::Outputs;
using facerelight::test::Scene;
using facerelight::test::SceneOptions;

namespace {

AlbedoOptions method(AlbedoMethod m)
{
    AlbedoOptions o;
    o.method = m;
    return o;
}

// Mean scale-invariant error of albedo × SH-9 of a few new lights against the truth
// ρ·max(0, n·l), over the pixels `use` selects.
template <class Use>
double relight_error(const Scene& s, const std::vector<float>& albedo, Use use)
{
    const Eigen::Vector3f lights[] = {{0.6f, 0.2f, 0.77f}, {-0.7f, -0.1f, 0.7f},
                                      {0.0f, 0.6f, 0.8f},  {0.3f, -0.5f, 0.8f},
                                      {0.0f, 0.0f, 1.0f},  {-0.4f, 0.4f, 0.82f}};
    double sum = 0;
    for (const Eigen::Vector3f& l0 : lights) {
        const Eigen::Vector3f l = l0.normalized();
        const ShLight sh = sh_directional(l);
        std::vector<float> relit(s.count()), truth(s.count());
        for (std::size_t i = 0; i < s.count(); ++i) {
            relit[i] = albedo[i] * sh.shade(0, s.nx[i], s.ny[i], s.nz[i]);
            truth[i] =
                s.albedo[i] * std::max(0.0f, s.nx[i] * l.x() + s.ny[i] * l.y() + s.nz[i] * l.z());
        }
        sum += test::si_rmse(relit, truth, use);
    }
    return sum / 6.0;
}

}  // namespace

TEST(AlbedoRobust, RecoversShadingAndUniformAlbedoOfALambertianSphere)
{
    SceneOptions so;
    so.size = 96;
    const Scene s = make_scene(so);
    Outputs out(s.count());
    const AlbedoResult r = estimate_albedo(out.dst, test::inputs_of(s, s.image), AlbedoOptions{});
    EXPECT_FALSE(r.fallback_used) << r.warning;
    // The SH-9 shading of a clamped-cosine light is off by up to 0.094 (RMS 0.036) of the light:
    // on the lit part (true shading ≥ 0.5) the relative shading error stays within a few percent.
    auto lit = [&](std::size_t i) { return s.mask[i] > 0.5f && s.shading[i] >= 0.5f; };
    double mean_true = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < s.count(); ++i)
        if (lit(i)) {
            mean_true += s.shading[i];
            ++n;
        }
    mean_true /= double(n);
    EXPECT_LT(test::si_rmse(out.shading[0], s.shading, lit) / mean_true, 0.04);
    // Albedo: uniform up to the scale of albedo.h (mean shading over the face = 1).
    double sum = 0, sum2 = 0;
    for (std::size_t i = 0; i < s.count(); ++i)
        if (lit(i)) {
            sum += out.albedo[0][i];
            sum2 += double(out.albedo[0][i]) * out.albedo[0][i];
        }
    const double mean = sum / double(n);
    EXPECT_LT(std::sqrt(std::max(0.0, sum2 / double(n) - mean * mean)) / mean, 0.04);
    double mean_shading = 0;
    std::size_t face = 0;
    for (std::size_t i = 0; i < s.count(); ++i)
        if (s.mask[i] > 0.5f) {
            mean_shading += out.shading[2][i];
            ++face;
        }
    EXPECT_NEAR(mean_shading / double(face), 1.0, 1e-4);
}

TEST(AlbedoRobust, BeatsTheThesisWithCastShadowsOnAFaceLikeCap)
{
    // A cap of normals (N.Z ≥ 0.35, as on a face), albedo patches, a cast shadow and a highlight.
    SceneOptions so;
    so.size = 128;
    so.min_nz = 0.35f;
    so.patches = true;
    so.cast_shadow = true;
    so.specular = true;
    const Scene s = make_scene(so);
    Outputs thesis(s.count()), robust(s.count());
    estimate_albedo(thesis.dst, test::inputs_of(s, s.image), method(AlbedoMethod::Thesis));
    estimate_albedo(robust.dst, test::inputs_of(s, s.image), method(AlbedoMethod::Robust));
    auto clean = [&](std::size_t i) { return s.mask[i] > 0.5f && !s.shadow[i] && !s.highlight[i]; };
    auto face = [&](std::size_t i) { return s.mask[i] > 0.5f; };
    const double e_thesis = relight_error(s, thesis.albedo[0], clean);
    const double e_robust = relight_error(s, robust.albedo[0], clean);
    EXPECT_LE(e_robust, e_thesis);
    // The estimated shading against the true (shadow-free) shading, over the whole face.
    const double s_thesis = test::si_rmse(thesis.shading[0], s.shading, face);
    const double s_robust = test::si_rmse(robust.shading[0], s.shading, face);
    EXPECT_LE(s_robust, s_thesis);
    RecordProperty("relight_thesis", std::to_string(e_thesis));
    RecordProperty("relight_robust", std::to_string(e_robust));
}

TEST(AlbedoConfidence, LowInCastShadowAndHighlightForBothMethods)
{
    SceneOptions so;
    so.size = 128;
    so.cast_shadow = true;
    so.specular = true;
    const Scene s = make_scene(so);
    const Eigen::Vector3f l = so.light.normalized();
    for (AlbedoMethod m : {AlbedoMethod::Robust, AlbedoMethod::Thesis}) {
        Outputs out(s.count());
        estimate_albedo(out.dst, test::inputs_of(s, s.image), method(m));
        double c_shadow = 0, c_high = 0, c_lit = 0;
        std::size_t n_shadow = 0, n_high = 0, n_lit = 0;
        for (std::size_t i = 0; i < s.count(); ++i) {
            const float c = out.confidence[i];
            ASSERT_GE(c, 0.0f);
            ASSERT_LE(c, 1.0f);
            if (s.mask[i] <= 0.0f) {
                ASSERT_EQ(c, 0.0f);
                continue;
            }
            if (s.shadow[i]) {
                c_shadow += c;
                ++n_shadow;
            } else if (s.highlight[i]) {
                c_high += c;
                ++n_high;
            } else if (s.nx[i] * l.x() + s.ny[i] * l.y() + s.nz[i] * l.z() > 0.5f) {
                c_lit += c;
                ++n_lit;
            }
        }
        ASSERT_GT(n_shadow, 50u);
        ASSERT_GT(n_high, 10u);
        c_shadow /= double(n_shadow);
        c_high /= double(n_high);
        c_lit /= double(n_lit);
        const std::string name = albedo_method_name(m);
        RecordProperty(name + "_lit", std::to_string(c_lit));
        RecordProperty(name + "_shadow", std::to_string(c_shadow));
        RecordProperty(name + "_highlight", std::to_string(c_high));
        EXPECT_GT(c_lit, 0.6) << albedo_method_name(m);
        EXPECT_LT(c_shadow, 0.5 * c_lit) << albedo_method_name(m);
        EXPECT_LT(c_high, 0.5 * c_lit) << albedo_method_name(m);
    }
}

TEST(AlbedoConfidence, ZeroWhereSaturatedAndAtGrazingNormals)
{
    SceneOptions so;
    so.size = 96;
    const Scene s = make_scene(so);
    std::vector<float> image = s.image;
    std::size_t saturated = 0;
    for (std::size_t i = 0; i < s.count(); i += 7)
        if (s.mask[i] > 0.5f) {
            image[i] = 0.99f;
            ++saturated;
        }
    // One channel saturated is enough.
    std::vector<float> blue = image, red = s.image;
    AlbedoInputs in = test::inputs_of(s, red);
    in.rgb[2] = blue.data();
    Outputs out(s.count());
    estimate_albedo(out.dst, in, AlbedoOptions{});
    for (std::size_t i = 0; i < s.count(); ++i) {
        if (s.mask[i] <= 0.5f) continue;
        if (blue[i] >= 0.98f) {
            EXPECT_EQ(out.confidence[i], 0.0f) << i;
        }
        if (s.nz[i] < 0.1f) {
            EXPECT_EQ(out.confidence[i], 0.0f) << i;
        }
    }
    EXPECT_GT(saturated, 100u);
}

TEST(AlbedoRobust, OrderOneStoresBandTwoAsZero)
{
    SceneOptions so;
    so.size = 64;
    const Scene s = make_scene(so);
    for (AlbedoMethod m : {AlbedoMethod::Robust, AlbedoMethod::Thesis}) {
        AlbedoOptions o = method(m);
        o.order = 1;
        Outputs out(s.count());
        const AlbedoResult r = estimate_albedo(out.dst, test::inputs_of(s, s.image), o);
        for (int c = 0; c < 3; ++c) {
            EXPECT_EQ(r.order_used[std::size_t(c)], 1);
            for (int t = 4; t < 9; ++t) EXPECT_EQ(r.light.at(c, t), 0.0f);
            EXPECT_NE(r.light.at(c, 1), 0.0f);
        }
    }
}

TEST(AlbedoRobust, MethodNames)
{
    EXPECT_EQ(albedo_method_from_name("thesis"), AlbedoMethod::Thesis);
    EXPECT_EQ(albedo_method_from_name("robust"), AlbedoMethod::Robust);
    EXPECT_EQ(albedo_method_from_name("default"), AlbedoMethod::Robust);
    EXPECT_STREQ(albedo_method_name(AlbedoMethod::Thesis), "thesis");
    EXPECT_THROW(albedo_method_from_name("magic"), Error);
}
