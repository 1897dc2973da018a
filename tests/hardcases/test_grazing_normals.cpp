// Family: grazing normals (N.Z → 0). At the limb of a face the normal turns away from the camera:
// the SH basis there is nearly independent of z, the Lambertian ratio I / (B·L) divides by a
// shading close to 0, and a GGX lobe seen at n·v → 0 has its height-correlated visibility term
// divide by n·v. Every output must stay finite and in range, the lighting solve must report its
// conditioning and fall back (with a warning) when the normals do not determine 9 terms.
#include "hardcase_util.h"

#include <facerelight/aov.h>
#include <facerelight/lighting.h>
#include <facerelight/relight.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace facerelight;
using namespace facerelight::hardcase;

namespace {

// Normals of a thin ring at the limb: N.Z in [0, max_nz], azimuth all round.
AlbedoCase limb_ring(int size, float max_nz)
{
    AlbedoCase s(size, size);
    const Eigen::Vector3f l = Eigen::Vector3f(0.3f, 0.4f, 0.866f).normalized();
    const float r = 0.5f * float(size) - 1.0f;
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const float u = (float(x) - 0.5f * float(size - 1)) / r;
            const float v = -(float(y) - 0.5f * float(size - 1)) / r;
            const float rr = u * u + v * v;
            if (rr >= 1.0f) continue;
            const float nz = std::sqrt(1.0f - rr);
            if (nz > max_nz) continue;
            const std::size_t i = std::size_t(y) * std::size_t(size) + std::size_t(x);
            const Eigen::Vector3f n(u, v, nz);
            for (int c = 0; c < 3; ++c) {
                s.normal[c][i] = n[c];
                s.rgb[c][i] = 0.6f * (std::max(0.0f, n.dot(l)) + 0.1f);
            }
            s.mask[i] = 1.0f;
        }
    return s;
}

}  // namespace

TEST(GrazingNormals, RobustSolveOnALimbRingExcludesItAndFallsBack)
{
    AlbedoCase s = limb_ring(256, 0.15f);
    AlbedoOptions o;  // Robust: every pixel is grazing (N.Z < 0.2)
    const AlbedoResult r = s.solve_twice(o);
    EXPECT_TRUE(s.outputs_valid(r));
    EXPECT_GT(r.face_pixels, 1000u);
    EXPECT_TRUE(r.fallback_used);
    EXPECT_NE(r.warning.find("non-grazing"), std::string::npos) << r.warning;
    // Confidence falls to 0 below N.Z = grazing_nz / 2 = 0.1 (albedo.h).
    for (std::size_t i = 0; i < s.count(); ++i)
        if (s.mask[i] > 0.0f && s.normal[2][i] < 0.1f) {
            ASSERT_EQ(s.confidence[i], 0.0f) << i;
        }
}

TEST(GrazingNormals, ThesisSolveOnZeroZNormalsIsIllConditionedAndFallsBack)
{
    // N.Z = 0 exactly: the basis terms 1 and 3z² − 1 are collinear, B1 (z) and B5, B6 vanish.
    AlbedoCase s(160, 160);
    const float r = 79.0f;
    for (int y = 0; y < 160; ++y)
        for (int x = 0; x < 160; ++x) {
            const float u = (float(x) - 79.5f) / r, v = -(float(y) - 79.5f) / r;
            const float len = std::sqrt(u * u + v * v);
            if (len < 0.2f || len >= 1.0f) continue;
            const std::size_t i = std::size_t(y) * 160u + std::size_t(x);
            s.normal[0][i] = u / len;
            s.normal[1][i] = v / len;
            s.normal[2][i] = 0.0f;
            for (int c = 0; c < 3; ++c) s.rgb[c][i] = 0.3f + 0.2f * u / len;
            s.mask[i] = 1.0f;
        }
    AlbedoOptions o;
    o.method = AlbedoMethod::Thesis;
    const AlbedoResult r1 = s.solve_twice(o);
    EXPECT_TRUE(s.outputs_valid(r1));
    EXPECT_GT(r1.worst_condition, o.max_condition);  // recorded before the fallback
    EXPECT_TRUE(r1.fallback_used);
    EXPECT_NE(r1.warning.find("ill-conditioned"), std::string::npos) << r1.warning;
    for (int c = 0; c < 3; ++c) {
        EXPECT_LT(r1.order_used[std::size_t(c)], 2);
    }
    // Thesis albedo is clamped to [0, 1].
    for (int c = 0; c < 3; ++c)
        for (float v : s.albedo[c]) {
            ASSERT_LE(v, 1.0f);
        }

    // Tikhonov instead of a lower order: still order 2, conditioning brought to the limit.
    o.fallback = AlbedoOptions::Fallback::Tikhonov;
    const AlbedoResult r2 = s.solve_twice(o);
    EXPECT_TRUE(s.outputs_valid(r2));
    EXPECT_TRUE(r2.fallback_used);
    EXPECT_NE(r2.warning.find("Tikhonov"), std::string::npos) << r2.warning;
}

TEST(GrazingNormals, RelightWithZeroZNormalsSpecularAndShadowsStaysFinite)
{
    SyntheticAovOptions so;
    so.width = so.height = 96;
    Image aov = make_synthetic_aov(so);
    // Every face normal turned into the image plane (N.Z = 0), keeping its azimuth.
    float* N[3] = {aov.find("N.X")->mutable_data(), aov.find("N.Y")->mutable_data(),
                   aov.find("N.Z")->mutable_data()};
    for (std::size_t i = 0; i < aov.pixel_count(); ++i) {
        const float len = std::hypot(N[0][i], N[1][i]);
        if (N[2][i] == 0.0f) continue;
        if (len < 1e-6f) {
            N[0][i] = 1.0f;
            N[1][i] = 0.0f;
        } else {
            N[0][i] /= len;
            N[1][i] /= len;
        }
        N[2][i] = 0.0f;
    }
    Scene scene;
    Light key;
    key.type = LightType::Directional;
    key.direction = Eigen::Vector3f(0.7f, 0.2f, 0.1f).normalized();
    key.shadows = ShadowEffect{2.0f};
    key.specular = SpecularEffect{1.0f, 0.02f};  // the sharpest lobe the format allows
    Light point;
    point.type = LightType::Point;
    point.position = Eigen::Vector3f(48.0f, 48.0f, 0.0f);  // in the face's plane
    point.specular = SpecularEffect{};
    scene.lights = {key, point};
    for (RelightMode mode : {RelightMode::Albedo, RelightMode::Ratio}) {
        RelightOptions ro;
        ro.mode = mode;
        const Image out = relight_twice(aov, scene, ro);
        for (const char* c : {"R", "G", "B"}) {
            EXPECT_TRUE(channel_within(out, c, 0.0f, 1e6f));
        }
    }
    // A named rig style, as the CLI would use it.
    const Style style = find_style("rembrandt");
    RelightOptions ro;
    ro.match_exposure = true;
    const Image out = relight_twice(aov, style.scene, ro);
    for (const char* c : {"R", "G", "B"}) {
        EXPECT_TRUE(channel_within(out, c, 0.0f, 1e6f));
    }
}
