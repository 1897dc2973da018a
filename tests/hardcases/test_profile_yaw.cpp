// Family: extreme yaw (a profile). The landmarks of the Surrey Face Model's mean face seen at
// ±80° yaw (the far side hidden: those landmarks missing), a photo rendered from that geometry,
// and the real stages: the fit must find the profile, the rasteriser must keep N.Z > 0 on what it
// draws (half the face is seen edge-on), and the lighting solve — on normals that cover a narrow
// band of the sphere — must stay finite and report its conditioning.
#include "hardcase_util.h"

#include "test_data.h"

#include <facerelight/aov.h>
#include <facerelight/fit.h>
#include <facerelight/image_io.h>
#include <facerelight/lighting.h>
#include <facerelight/rasterize.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace facerelight;
using namespace facerelight::hardcase;

namespace {

constexpr int kSize = 360;

Camera profile_camera(float yaw)
{
    Camera cam;
    cam.rotation = rotation_from_pose(yaw, 0.0f, 0.0f);
    cam.scale = 1.6f;
    cam.translation = Eigen::Vector2f(kSize / 2.0f, kSize / 2.0f);
    return cam;
}

// The mapped landmarks of the mean face under `cam`; the rest (contour) far away = missing.
Landmarks project_landmarks(const FaceModel& model, const Camera& cam)
{
    Landmarks lm;
    for (auto& p : lm) p = Eigen::Vector2f::Constant(1e10f);
    for (const LandmarkVertex& lv : model.landmark_vertices) {
        const Eigen::Vector3f X = model.mean.segment<3>(3 * lv.vertex);
        lm[std::size_t(lv.landmark - 1)] = cam.project(X);
    }
    return lm;
}

// Lambertian render of the mean face: ρ = 0.6, a key light from the camera's left and ambient.
Image render(const FaceModel& model, const Camera& cam)
{
    Mesh mesh = model_mesh(model, model.mean);
    RasterOptions ro;
    ro.width = ro.height = kSize;
    const RasterResult r = rasterize(mesh, cam, ro);
    const Eigen::Vector3f l = Eigen::Vector3f(-0.5f, 0.3f, 0.8f).normalized();
    return make_photo(kSize, kSize, [&](int x, int y, float* rgb) {
        const std::size_t i = r.index(x, y);
        const float m = r.mask[i];
        const Eigen::Vector3f n(r.normal_x[i], r.normal_y[i], r.normal_z[i]);
        const float face = 0.6f * (std::max(0.0f, n.dot(l)) + 0.2f);
        for (int c = 0; c < 3; ++c) rgb[c] = m * face + (1.0f - m) * 0.05f;
    });
}

}  // namespace

TEST(ProfileYaw, EightyDegreesEitherWayFitsRastersAndSolves)
{
    FR_REQUIRE_SHARED(model_file, "models/sfm/sfm_shape_3448.bin");
    const Decomposer& d = shared_decomposer();
    for (float yaw : {80.0f, -80.0f}) {
        SCOPED_TRACE(yaw);
        const Camera cam = profile_camera(yaw);
        const Landmarks lm = project_landmarks(d.model(), cam);
        const std::string pts = test::scratch_dir() + "/profile.pts";
        write_pts(pts, lm, 1);
        const Image photo = render(d.model(), cam);
        for (AlbedoMethod m : {AlbedoMethod::Robust, AlbedoMethod::Thesis}) {
            DecomposeOptions o;
            o.landmarks_file = pts;
            o.albedo.method = m;
            const Image aov = decompose_twice(d, photo, o);
            const auto pose = aov::get_pose(aov, 1);
            ASSERT_TRUE(pose.has_value());
            EXPECT_GT(std::copysign(1.0f, yaw) * (*pose)[0], 45.0f) << (*pose)[0];
            const float* mask = aov.find("mask.A")->data();
            const float* nz = aov.find("N.Z")->data();
            std::size_t face = 0;
            for (std::size_t i = 0; i < aov.pixel_count(); ++i)
                if (mask[i] > 0.0f) {
                    ASSERT_GE(nz[i], 0.0099f) << i;  // RasterOptions::min_normal_z, as half
                    ++face;
                }
            EXPECT_GT(face, 2000u);
            EXPECT_TRUE(channel_within(aov, "albedo.R", 0.0f, 20.0f));
            EXPECT_TRUE(channel_within(aov, "confidence.Y", 0.0f, 1.0f));
            EXPECT_GE(*aov.metadata().get_float("facerelight:shCondition"), 1.0f);
            RelightOptions ro;
            ro.match_exposure = true;
            const Image relit = relight_twice(aov, find_style("split").scene, ro);
            EXPECT_TRUE(channel_within(relit, "R", 0.0f, 1e4f));
        }
    }
}

TEST(ProfileYaw, ExactProfileRasterKeepsNormalsFacingTheCamera)
{
    FR_REQUIRE_SHARED(model_file, "models/sfm/sfm_shape_3448.bin");
    const FaceModel& model = shared_decomposer().model();
    const Mesh mesh = model_mesh(model, model.mean);
    for (float yaw : {90.0f, -90.0f, 89.9f}) {
        RasterOptions ro;
        ro.width = ro.height = kSize;
        const RasterResult a =
            with_threads(1, [&] { return rasterize(mesh, profile_camera(yaw), ro); });
        const RasterResult b =
            with_threads(2, [&] { return rasterize(mesh, profile_camera(yaw), ro); });
        EXPECT_TRUE(bit_identical(a.normal_z.data(), b.normal_z.data(), a.normal_z.size()));
        EXPECT_TRUE(bit_identical(a.mask.data(), b.mask.data(), a.mask.size()));
        EXPECT_TRUE(bit_identical(a.depth.data(), b.depth.data(), a.depth.size()));
        std::size_t covered = 0;
        for (std::size_t i = 0; i < a.mask.size(); ++i) {
            ASSERT_TRUE(std::isfinite(a.normal_x[i]) && std::isfinite(a.normal_y[i]) &&
                        std::isfinite(a.normal_z[i]) && std::isfinite(a.position_z[i]) &&
                        std::isfinite(a.depth[i]))
                << i;
            if (a.mask[i] > 0.0f) {
                ++covered;
                ASSERT_GE(a.normal_z[i], ro.min_normal_z - 1e-6f) << i;
                const float len =
                    std::sqrt(a.normal_x[i] * a.normal_x[i] + a.normal_y[i] * a.normal_y[i] +
                              a.normal_z[i] * a.normal_z[i]);
                ASSERT_NEAR(len, 1.0f, 1e-4f) << i;
                ASSERT_GE(a.depth[i], 1.0f) << i;
            }
        }
        EXPECT_GT(covered, 1000u) << yaw;
    }
}
