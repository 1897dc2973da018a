// FitOptions::fixed_shape: a known identity (a shot's, decompose :identity=) is used as given
// and only the camera and expression are fitted.
#include <facerelight/error.h>
#include <facerelight/face_model.h>
#include <facerelight/fit.h>

#include "test_data.h"

#include <gtest/gtest.h>

#include <random>

using namespace facerelight;

namespace {

const FaceModel& sfm()
{
    static const FaceModel model = load_face_model(test::shared_path("models/sfm"));
    return model;
}

Eigen::VectorXf random_identity(const FaceModel& m, unsigned seed)
{
    std::mt19937 rng(seed);
    std::normal_distribution<float> g(0.0f, 0.7f);
    Eigen::VectorXf a(m.num_components());
    for (int k = 0; k < a.size(); ++k) a[k] = g(rng);
    return a;
}

// The mapped landmarks of a face (identity alpha, no expression) seen at a pose, with noise.
Eigen::Matrix2Xf landmarks(const FaceModel& m, const Eigen::VectorXf& alpha, const Camera& cam,
                           float noise_px, std::mt19937& rng)
{
    std::normal_distribution<float> n(0.0f, noise_px);
    const Eigen::VectorXf s = model_shape(m, alpha, Eigen::VectorXf::Zero(m.num_expressions()));
    Eigen::Matrix2Xf lm = Eigen::Matrix2Xf::Constant(2, 68, std::nanf(""));
    for (const auto& lv : m.landmark_vertices)
        lm.col(lv.landmark - 1) =
            cam.project(s.segment<3>(3 * lv.vertex)) + Eigen::Vector2f(n(rng), n(rng));
    return lm;
}

Camera camera_at(float yaw, float pitch)
{
    Camera c;
    c.rotation = rotation_from_pose(yaw, pitch, 0.0f);
    c.scale = 1.8f;
    c.translation = {320.0f, 300.0f};
    return c;
}

FitOptions landmark_only()
{
    FitOptions o;
    o.front_contour = false;
    o.occluding_contour = false;
    return o;
}

}  // namespace

TEST(FitFixedIdentity, SolvesOnlyCameraAndExpression)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModel& m = sfm();
    const FaceFitter fitter(m);
    const Eigen::VectorXf truth = random_identity(m, 4);
    std::mt19937 rng(1);
    const Camera cam = camera_at(-22, 6);
    const Eigen::Matrix2Xf lm = landmarks(m, truth, cam, 0.0f, rng);
    FitOptions o = landmark_only();
    o.fixed_shape = truth;
    const FitResult fixed = fitter.fit(lm, 640, 600, o);
    EXPECT_EQ(fixed.shape, truth);  // not solved: exactly the given coefficients
    EXPECT_LT(fixed.rms_px, 0.05f);
    EXPECT_LT((fixed.pose - pose_angles(cam.rotation)).cwiseAbs().maxCoeff(), 0.05f);
    EXPECT_NEAR(fixed.camera.scale, cam.scale, 1e-3f);
    const FitResult free = fitter.fit(lm, 640, 600, landmark_only());
    EXPECT_GT((free.shape - truth).norm(), 0.1f);  // a per-frame fit does not find it exactly
    // A prefix of the components is allowed; more than the model has, or NaN, is not.
    o.fixed_shape = truth.head(10);
    EXPECT_EQ(fitter.fit(lm, 640, 600, o).shape.size(), 10);
    o.fixed_shape = Eigen::VectorXf::Zero(m.num_components() + 1);
    EXPECT_THROW(fitter.fit(lm, 640, 600, o), Error);
    o.fixed_shape = Eigen::VectorXf::Constant(5, std::nanf(""));
    EXPECT_THROW(fitter.fit(lm, 640, 600, o), Error);
}
