// Cast shadows from the heightfield: on the side of an occluder away from the light.
#include "relight/cast_shadows.h"
#include "relight/face_matte.h"
#include "relight_test_util.h"

#include <facerelight/aov.h>
#include <facerelight/relight.h>

#include <gtest/gtest.h>

namespace facerelight {
namespace {

constexpr int kSize = 161;
constexpr int kC = 80;  // centre pixel

Image bump_plane()
{
    SyntheticAovOptions o;
    o.width = o.height = kSize;
    o.shape = SyntheticShape::BumpPlane;
    o.bump_height_px = 30.0f;
    o.bump_sigma_px = 8.0f;
    return make_synthetic_aov(o);
}

// A light 25° above the plane, from the image right (camera space: +x right, +z to the viewer).
Light low_light_from_right(float softness = 0.0f)
{
    Light l;
    l.type = LightType::Directional;
    l.direction = Eigen::Vector3f(std::cos(25.0f * float(M_PI) / 180), 0.0f,
                                  std::sin(25.0f * float(M_PI) / 180));
    l.name = "key";
    l.shadows = ShadowEffect{softness};
    return l;
}

float at(const Image& img, const char* ch, int x, int y)
{
    return test::plane(img, ch)[std::size_t(y) * kSize + std::size_t(x)];
}

TEST(RelightShadows, BumpShadowsTheSideAwayFromTheLight)
{
    const Image src = bump_plane();
    Image lit, unshadowed;
    RelightOptions o;
    o.feather_px = 0.0f;
    o.exact = true;  // the unshadowed light exact as well, not its SH-9 collapse
    relight(lit, src, test::scene_of({low_light_from_right()}), o);
    Light plain = low_light_from_right();
    plain.shadows.reset();
    relight(unshadowed, src, test::scene_of({plain}), o);

    const float flat = std::sin(25.0f * float(M_PI) / 180);  // n = +z on the plane: n·l
    // Far from the bump, both sides are lit as a plane.
    EXPECT_NEAR(at(lit, "shading.R", 10, kC), flat, 1e-4f);
    EXPECT_NEAR(at(lit, "shading.R", kC + 40, kC), flat, 1e-4f);
    // Image-left of the bump (away from the light): in shadow at 25 px and at 50 px.
    EXPECT_LT(at(lit, "shading.R", kC - 25, kC), 0.05f * flat);
    EXPECT_LT(at(lit, "shading.R", kC - 50, kC), 0.05f * flat);
    EXPECT_GT(at(unshadowed, "shading.R", kC - 50, kC),
              0.95f * flat);  // only the shadow darkens it
    // Beyond the shadow's reach (bump top 30 px, ray rising tan 25° = 0.466 px/px: ~64 px) lit.
    EXPECT_NEAR(at(lit, "shading.R", kC - 72, kC), flat, 1e-4f);
    // Image-right of the bump (facing the light) is lit, as is the plane above and below it.
    EXPECT_GT(at(lit, "shading.R", kC + 12, kC), flat);
    EXPECT_NEAR(at(lit, "shading.R", kC - 25, kC - 40), flat, 1e-4f);
    // The beauty follows the shading (albedo 0.8).
    EXPECT_LT(at(lit, "R", kC - 50, kC), 0.05f * 0.8f * flat);
}

TEST(RelightShadows, PointLightShadowsToo)
{
    const Image src = bump_plane();
    Light p;
    p.type = LightType::Point;
    p.position = Eigen::Vector3f(kC + 100.0f, float(kSize - 1 - kC), 45.0f);  // right, low
    p.shadows = ShadowEffect{0.0f};
    Image out;
    RelightOptions o;
    o.feather_px = 0.0f;
    relight(out, src, test::scene_of({p}), o);
    EXPECT_LT(at(out, "shading.R", kC - 25, kC), 0.02f);
    EXPECT_GT(at(out, "shading.R", kC - 25, kC - 45), 0.1f);
}

TEST(RelightShadows, SoftnessWidensThePenumbraSymmetrically)
{
    const Image src = bump_plane();
    const aov::FaceLayers layers = aov::face_layers(src, 1, aov::kAllLayers);
    relight_detail::FaceFrame frame = relight_detail::measure_face(src, layers, 1);
    relight_detail::ExactLight l;
    l.direction = low_light_from_right().direction;
    const std::vector<float> hard = relight_detail::cast_shadows(frame, l, 0.0f);
    const std::vector<float> soft = relight_detail::cast_shadows(frame, l, 8.0f);
    auto v = [&](const std::vector<float>& vis, int x, int y) {
        return vis[std::size_t(y - frame.y0) * std::size_t(frame.width) +
                   std::size_t(x - frame.x0)];
    };
    // Across the shadow's side edge (at x = kC − 40 the shadow spans y = kC ± 7.6):
    // the hard edge jumps within a few pixels, the soft one takes several.
    int hard_width = 0, soft_width = 0;
    for (int y = kC - 30; y <= kC; ++y) {
        const float h = v(hard, kC - 40, y), s = v(soft, kC - 40, y);
        hard_width += h > 0.1f && h < 0.9f;
        soft_width += s > 0.1f && s < 0.9f;
    }
    EXPECT_LE(hard_width, 3);
    EXPECT_GE(soft_width, 5);
    // The core of the shadow stays dark.
    EXPECT_LT(v(soft, kC - 40, kC), 0.1f);
}

TEST(RelightShadows, LightFromAboveCastsNone)
{
    const Image src = bump_plane();
    const aov::FaceLayers layers = aov::face_layers(src, 1, aov::kAllLayers);
    const relight_detail::FaceFrame frame = relight_detail::measure_face(src, layers, 1);
    relight_detail::ExactLight l;
    l.direction = Eigen::Vector3f(0, 0, 1);
    for (float v : relight_detail::cast_shadows(frame, l, 0.0f)) ASSERT_EQ(v, 1.0f);
}

}  // namespace
}  // namespace facerelight
