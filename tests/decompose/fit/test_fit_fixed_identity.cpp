// FitOptions::fixed_shape: a known identity (a shot's, decompose :identity=) is used as given
// and only the camera and expression are fitted.
#include <facerelight/error.h>
#include <facerelight/face_model.h>
#include <facerelight/fit.h>

#include "synthetic_landmarks.h"
#include "test_data.h"

#include <gtest/gtest.h>

#include <random>

using namespace facerelight;
using test::camera_at;
using test::landmark_only;
using test::random_identity;
using test::sfm;

TEST(FitFixedIdentity, SolvesOnlyCameraAndExpression)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModel& m = sfm();
    const FaceFitter fitter(m);
    const Eigen::VectorXf truth = random_identity(m, 4);
    std::mt19937 rng(1);
    const Camera cam = camera_at(-22, 6);
    const Eigen::Matrix2Xf lm = test::synthetic_landmarks(m, truth, cam, 0.0f, rng);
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
