// Shot-level stability (shot.h): the causal smoothing filter against its analytic properties
// (no lag at constant velocity; the noise gain of a least-squares line evaluated at its end),
// the light window, and the shot identity file.
#include <facerelight/error.h>
#include <facerelight/shot.h>

#include "test_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

using namespace facerelight;

namespace {

// A 4-vertex model with 2 identity components and 1 blendshape: enough for model_shape.
FaceModel tiny_model()
{
    FaceModel m;
    m.mean = Eigen::VectorXf::Zero(12);
    m.mean << 0, 0, 0, 10, 0, 0, 0, 10, 0, 0, 0, 10;
    m.basis = Eigen::MatrixXf::Zero(12, 2);
    m.basis(0, 0) = 1;
    m.basis(4, 1) = 1;
    m.eigenvalues = Eigen::VectorXf::Constant(2, 4.0f);
    m.rescaled_basis = 2.0f * m.basis;
    m.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 1}, {1, 3, 2}};
    m.expression_kind = ExpressionKind::Blendshapes;
    m.expressions = Eigen::MatrixXf::Zero(12, 1);
    m.expressions(11, 0) = 1;
    return m;
}

// A fit at pose (yaw, pitch, 0); yaw changing linearly in time is a constant angular velocity
// about the camera's y axis (R_i·R_tᵀ = Ry(yaw_i − yaw_t)).
FitResult make_fit(const FaceModel& m, float yaw, float pitch, float scale, Eigen::Vector2f t,
                   float psi)
{
    FitResult f;
    f.camera.rotation = rotation_from_pose(yaw, pitch, 0.0f);
    f.camera.scale = scale;
    f.camera.translation = t;
    f.pose = pose_angles(f.camera.rotation);
    f.shape = Eigen::VectorXf::Constant(2, 0.5f);
    f.expression = Eigen::VectorXf::Constant(1, psi);
    const Eigen::VectorXf s = model_shape(m, f.shape, f.expression);
    f.vertices = Eigen::Map<const Eigen::Matrix3Xf>(s.data(), 3, 4);
    f.correspondences = {{0, 1, f.camera.project(f.vertices.col(1)), CorrespondenceKind::Landmark}};
    return f;
}

}  // namespace

TEST(ShotState, NoLagAtConstantVelocity)
{
    const FaceModel m = tiny_model();
    ShotOptions o;
    o.smooth = 4;
    ShotState shot(o);
    for (int t = 1; t <= 20; ++t) {
        FitResult f = make_fit(m, 1.5f * t, 10.0f, 2.0f * std::exp(0.01f * t),
                               {100.0f + 3.0f * t, 50.0f - 2.0f * t}, 0.1f * t);
        const FitResult raw = f;
        const ShotSmoothing s = shot.smooth_fit(t, 1, f, m, false);
        EXPECT_EQ(s.pose_frames, std::min(t, 5));
        EXPECT_LT((f.camera.rotation - raw.camera.rotation).cwiseAbs().maxCoeff(), 2e-5f) << t;
        EXPECT_NEAR(f.camera.scale, raw.camera.scale, 1e-4f);
        EXPECT_LT((f.camera.translation - raw.camera.translation).norm(), 1e-3f);
        EXPECT_NEAR(f.expression[0], raw.expression[0], 1e-5f);
        EXPECT_LT((f.pose - raw.pose).norm(), 1e-3f);
        EXPECT_NEAR(f.rms_px, 0.0f, 1e-3f);  // the smoothed mesh still meets the landmark
    }
}

TEST(ShotState, NoiseGainOfACausalLine)
{
    // The least-squares line through N equally spaced samples, evaluated at the last one, has
    // the variance (4N − 2) / (N (N + 1)) of one sample (a degree-1 Savitzky–Golay end point).
    const FaceModel m = tiny_model();
    for (int window : {2, 4, 8}) {
        ShotOptions o;
        o.smooth = window;
        ShotState shot(o);
        std::mt19937 rng(3);
        std::normal_distribution<float> noise(0.0f, 1.0f);
        double raw2 = 0.0, smooth2 = 0.0;
        int n = 0;
        for (int t = 1; t <= 6000; ++t) {
            const float truth = 200.0f + 0.5f * t;
            FitResult f = make_fit(m, 0, 0, 2.0f, {truth + noise(rng), 80.0f}, 0.2f);
            const float raw = f.camera.translation.x();
            shot.smooth_fit(t, 1, f, m, false);
            if (t <= window) continue;  // a full window from here on
            raw2 += double(raw - truth) * (raw - truth);
            smooth2 +=
                double(f.camera.translation.x() - truth) * (f.camera.translation.x() - truth);
            ++n;
        }
        const double N = window + 1;
        const double expected = std::sqrt((4 * N - 2) / (N * (N + 1)));
        EXPECT_NEAR(std::sqrt(smooth2 / raw2), expected, 0.03) << "window " << window;
        EXPECT_GT(n, 5000);
    }
}

TEST(ShotState, IdentityMeanUnlessFixedAndBlendshapesStayPositive)
{
    const FaceModel m = tiny_model();
    ShotOptions o;
    o.smooth = 2;
    ShotState shot(o), fixed(o);
    const float shapes[3] = {0.2f, 0.8f, 0.5f};
    for (int t = 1; t <= 3; ++t) {
        FitResult f = make_fit(m, 0, 0, 2.0f, {0, 0}, t == 3 ? 0.0f : 1.0f);
        f.shape = Eigen::VectorXf::Constant(2, shapes[t - 1]);
        FitResult g = f;
        shot.smooth_fit(t, 1, f, m, false);
        if (t == 3) {
            EXPECT_NEAR(f.shape[0], 0.5f, 1e-6f);  // mean of 0.2, 0.8, 0.5
            EXPECT_GE(f.expression[0], 0.0f);      // the line 1, 1, 0 ends at 1/6 ≥ 0
            EXPECT_NEAR(f.expression[0], 1.0f / 6.0f, 1e-5f);
        }
        fixed.smooth_fit(t, 1, g, m, true);
        EXPECT_EQ(g.shape[0], shapes[t - 1]);
    }
    // A falling expression is clamped at 0 for blendshapes.
    ShotState falling(o);
    for (int t = 1; t <= 3; ++t) {
        FitResult f = make_fit(m, 0, 0, 2.0f, {0, 0}, 0.4f - 0.2f * t);
        f.expression[0] = std::max(0.0f, f.expression[0]);
        falling.smooth_fit(t, 1, f, m, false);
        EXPECT_GE(f.expression[0], 0.0f);
    }
}

TEST(ShotState, LightIsTheWindowMean)
{
    ShotOptions o;
    o.smooth = 3;
    ShotState shot(o);
    auto light = [](float v) {
        ShLight l;
        for (auto& c : l.c) c = v;
        return l;
    };
    int used = 0;
    EXPECT_EQ(shot.smooth_light(1, 1, light(1), &used).c[0], 1.0f);
    EXPECT_EQ(used, 1);
    shot.smooth_light(2, 1, light(2), &used);
    // Frame 5's window is 2 … 5: frames 3 and 4 were never given (a gap), frame 1 is too old.
    const ShLight l5 = shot.smooth_light(5, 1, light(6), &used);
    EXPECT_EQ(used, 2);
    EXPECT_FLOAT_EQ(l5.c[26], 4.0f);
    // Faces are separate; smooth = 0 returns the light as it is.
    EXPECT_EQ(shot.smooth_light(5, 2, light(9), &used).c[0], 9.0f);
    ShotState off(ShotOptions{});
    EXPECT_EQ(off.smooth_light(7, 1, light(3), &used).c[5], 3.0f);
    EXPECT_EQ(used, 1);
}

TEST(ShotIdentity, FileRoundTripAndErrors)
{
    const std::string dir = test::scratch_dir();
    ShotIdentity id;
    id.shape = Eigen::VectorXf::LinSpaced(63, -1.0f, 1.0f);
    id.frames = {1, 7, 13};
    id.lambda = 8.0f;
    id.model_vertices = 3448;
    write_shot_identity(dir + "/shot.json", id);
    const ShotIdentity back = read_shot_identity(dir + "/shot.json");
    EXPECT_EQ(back.shape, id.shape);
    EXPECT_EQ(back.frames, id.frames);
    EXPECT_EQ(back.model_vertices, 3448);
    std::ofstream(dir + "/bad.json") << "{\"format\": \"something else\", \"shape\": [1]}";
    std::ofstream(dir + "/nan.json")
        << "{\"format\": \"facerelight-shot-identity\", \"shape\": [1e9]}";
    for (const char* f : {"/bad.json", "/nan.json", "/missing.json"})
        EXPECT_THROW(read_shot_identity(dir + f), Error) << f;
}
