// Scaled-orthographic camera estimate and the pose-angle convention.
#include <facerelight/error.h>
#include <facerelight/fit.h>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <random>

using namespace facerelight;

namespace {

Eigen::Matrix3Xf random_points(int n, unsigned seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-80.0f, 80.0f);
    Eigen::Matrix3Xf p(3, n);
    for (int i = 0; i < n; ++i) p.col(i) = Eigen::Vector3f(u(rng), u(rng), 0.5f * u(rng));
    return p;
}

Eigen::Matrix2Xf project(const Camera& c, const Eigen::Matrix3Xf& X)
{
    Eigen::Matrix2Xf x(2, X.cols());
    for (int i = 0; i < X.cols(); ++i) x.col(i) = c.project(X.col(i));
    return x;
}

}  // namespace

TEST(Camera, ExactRecoveryOfRotatedScaledTranslatedProjections)
{
    const float poses[][3] = {{0, 0, 0},    {25, -10, 5}, {-60, 20, -30}, {80, 0, 0},
                              {-5, 70, 10}, {170, 5, -2}, {30, -40, 160}, {-89, -60, 45}};
    const float scales[] = {0.3f, 1.0f, 2.18f, 7.5f};
    const Eigen::Vector2f translations[] = {{0, 0}, {640.5f, 512.25f}, {-3000, 12000}};
    int k = 0;
    for (const auto& p : poses)
        for (float s : scales)
            for (const Eigen::Vector2f& t : translations) {
                Camera truth;
                truth.rotation = rotation_from_pose(p[0], p[1], p[2]);
                truth.scale = s;
                truth.translation = t;
                const Eigen::Matrix3Xf X = random_points(50, unsigned(++k));
                const Camera c = estimate_camera(project(truth, X), X);
                SCOPED_TRACE("pose " + std::to_string(p[0]) + " " + std::to_string(p[1]) + " " +
                             std::to_string(p[2]) + " s " + std::to_string(s));
                EXPECT_LT((c.rotation - truth.rotation).cwiseAbs().maxCoeff(), 2e-5f);
                EXPECT_NEAR(c.scale, s, 2e-5f * s);
                EXPECT_LT((c.translation - t).cwiseAbs().maxCoeff(), 1e-3f * (1 + t.norm() / 1e3f));
                EXPECT_NEAR(c.rotation.determinant(), 1.0f, 1e-5f);
            }
}

TEST(Camera, MatrixOfTheCameraMatchesItsProjection)
{
    Camera c;
    c.rotation = rotation_from_pose(20, -5, 3);
    c.scale = 2.0f;
    c.translation = {300, 400};
    const Eigen::Vector3f X(10, -20, 30);
    const Eigen::Vector3f m = c.matrix() * X.homogeneous();
    EXPECT_LT((m.head<2>() - c.project(X)).norm(), 1e-4f);
    EXPECT_NEAR(m.z(), c.scale * c.rotation.row(2).dot(X), 1e-4f);
}

TEST(Camera, LeastSquaresWithNoiseStaysClose)
{
    Camera truth;
    truth.rotation = rotation_from_pose(-28.7f, 5.2f, -5.6f);
    truth.scale = 2.18f;
    truth.translation = {650, 420};
    const Eigen::Matrix3Xf X = random_points(60, 7);
    Eigen::Matrix2Xf x = project(truth, X);
    std::mt19937 rng(3);
    std::normal_distribution<float> noise(0.0f, 1.0f);
    for (int i = 0; i < x.cols(); ++i) x.col(i) += Eigen::Vector2f(noise(rng), noise(rng));
    const Camera c = estimate_camera(x, X);
    const Eigen::Vector3f a = pose_angles(c.rotation), b = pose_angles(truth.rotation);
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1.0f);
    EXPECT_NEAR(c.scale, 2.18f, 0.02f);
}

TEST(Camera, DegenerateInputsAreErrors)
{
    const Eigen::Matrix3Xf X = random_points(20, 11);
    Camera truth;
    truth.scale = 2.0f;
    const Eigen::Matrix2Xf x = project(truth, X);
    EXPECT_THROW(estimate_camera(x.leftCols(3), X.leftCols(3)), Error);  // too few
    EXPECT_THROW(estimate_camera(x, X.leftCols(19)), Error);             // count mismatch
    Eigen::Matrix2Xf line(2, 20);
    for (int i = 0; i < 20; ++i) line.col(i) = Eigen::Vector2f(10.0f + 3.0f * i, 5.0f + 2.0f * i);
    EXPECT_THROW(estimate_camera(line, X), Error);  // collinear image points
    EXPECT_THROW(estimate_camera(Eigen::Matrix2Xf::Constant(2, 20, 7.0f), X), Error);
    Eigen::Matrix3Xf flat = X;
    flat.row(2).setConstant(1.0f);
    EXPECT_THROW(estimate_camera(x, flat), Error);  // coplanar model points
    Eigen::Matrix2Xf nan = x;
    nan(0, 3) = std::nanf("");
    EXPECT_THROW(estimate_camera(nan, X), Error);
}

TEST(Pose, AnglesInvertTheRotation)
{
    for (float yaw : {-170.0f, -45.0f, 0.0f, 12.5f, 90.0f})
        for (float pitch : {-80.0f, -20.0f, 0.0f, 33.0f})
            for (float roll : {-120.0f, -5.0f, 0.0f, 60.0f}) {
                const Eigen::Vector3f a = pose_angles(rotation_from_pose(yaw, pitch, roll));
                EXPECT_NEAR(a[0], yaw, 1e-3f);
                EXPECT_NEAR(a[1], pitch, 1e-3f);
                EXPECT_NEAR(a[2], roll, 1e-3f);
            }
    // Eigen's own decomposition in the same axis order (1, 0, 2) gives the same rotation.
    const Eigen::Matrix3f R = rotation_from_pose(-28.7f, 5.2f, -5.6f);
    const Eigen::Vector3f e = R.eulerAngles(1, 0, 2);
    const Eigen::Matrix3f back = (Eigen::AngleAxisf(e[0], Eigen::Vector3f::UnitY()) *
                                  Eigen::AngleAxisf(e[1], Eigen::Vector3f::UnitX()) *
                                  Eigen::AngleAxisf(e[2], Eigen::Vector3f::UnitZ()))
                                     .toRotationMatrix();
    EXPECT_LT((back - R).cwiseAbs().maxCoeff(), 1e-5f);
}

TEST(Pose, SignConventionOfDesignSection4)
{
    // Model space: +x subject's left, +y up, +z toward the viewer; the nose tip is at +z.
    const Eigen::Vector3f nose(0, 0, 100), top(0, 100, 0), right_cheek(-60, 0, 0);
    Camera c;
    c.scale = 1.0f;
    c.translation = {500, 500};
    const Eigen::Vector2f nose0 = c.project(nose), top0 = c.project(top);
    // Positive yaw: the face turns toward the image right, we see more of the right cheek.
    c.rotation = rotation_from_pose(30, 0, 0);
    EXPECT_GT(c.project(nose).x(), nose0.x());
    EXPECT_GT((c.rotation * right_cheek).z(), 0.0f);
    // Positive pitch: looks down (the nose moves down the image, y grows).
    c.rotation = rotation_from_pose(0, 20, 0);
    EXPECT_GT(c.project(nose).y(), nose0.y());
    // Positive roll: the head tilts toward the subject's right shoulder (image left).
    c.rotation = rotation_from_pose(0, 0, 15);
    EXPECT_LT(c.project(top).x(), top0.x());
}
