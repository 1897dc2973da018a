// The joint shot identity (shot.h, item 1) on the Surrey Face Model: the per-frame normal
// equations against finite differences of the landmark energy they stand for, and the joint
// identity of several noisy views against the per-frame fits.
#include <facerelight/face_model.h>
#include <facerelight/fit.h>
#include <facerelight/rasterize.h>
#include <facerelight/shot.h>

#include "../fit/synthetic_landmarks.h"
#include "test_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

using namespace facerelight;
using test::camera_at;
using test::landmark_only;
using test::random_identity;
using test::sfm;

namespace {

// RMS distance (mm) between the shapes of two identities.
double shape_rms(const FaceModel& m, const Eigen::VectorXf& a, const Eigen::VectorXf& b)
{
    const Eigen::VectorXf psi = Eigen::VectorXf::Zero(m.num_expressions());
    const Eigen::VectorXf d = model_shape(m, a, psi) - model_shape(m, b, psi);
    return std::sqrt(double(d.squaredNorm()) / double(m.num_vertices()));
}

// Mean angle (degrees) between the vertex normals of two identities' neutral meshes: what the
// decomposition's normal map inherits from the identity.
double normal_error_deg(const FaceModel& m, const Eigen::VectorXf& a, const Eigen::VectorXf& b)
{
    const Eigen::VectorXf psi = Eigen::VectorXf::Zero(m.num_expressions());
    const Eigen::Matrix3Xf na = vertex_normals(model_mesh(m, model_shape(m, a, psi)));
    const Eigen::Matrix3Xf nb = vertex_normals(model_mesh(m, model_shape(m, b, psi)));
    double sum = 0.0;
    for (int v = 0; v < na.cols(); ++v)
        sum += std::acos(std::clamp(double(na.col(v).dot(nb.col(v))), -1.0, 1.0));
    return sum / double(na.cols()) * 180.0 / M_PI;
}

}  // namespace

TEST(ShotIdentity, NormalEquationsAreTheLandmarkEnergy)
{
    // E(α) = Σ_j ‖(project(b_j + U_j α) − x_j) / s‖² over the fit's correspondences at its
    // camera and expression; the normal equations are G = ½∇²E and h = −½∇E at α = 0.
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModel& m = sfm();
    std::mt19937 rng(5);
    const Camera cam = camera_at(15, -5);
    const FitResult fit =
        FaceFitter(m).fit(test::synthetic_landmarks(m, random_identity(m, 2), cam, 1.0f, rng), 640,
                          600, landmark_only());
    Eigen::MatrixXd G;
    Eigen::VectorXd h;
    identity_normal_equations(m, fit, G, h);
    ASSERT_EQ(G.rows(), m.num_components());
    auto energy = [&](const Eigen::VectorXf& alpha) {
        const Eigen::VectorXf s = model_shape(m, alpha, fit.expression);
        double e = 0.0;
        for (const Correspondence& c : fit.correspondences) {
            const Eigen::Vector2d r =
                ((fit.camera.project(s.segment<3>(3 * c.vertex)) - c.point) / fit.camera.scale)
                    .cast<double>();
            e += r.squaredNorm();
        }
        return e;
    };
    const Eigen::VectorXf zero = Eigen::VectorXf::Zero(m.num_components());
    const double e0 = energy(zero);
    for (int k : {0, 1, 7, 30, 62}) {
        Eigen::VectorXf ek = zero;
        ek[k] = 1.0f;
        const double ep = energy(ek), em = energy(-ek);
        EXPECT_NEAR(-(ep - em) / 4.0, h[k], 1e-3 * (1.0 + std::abs(h[k]))) << k;
        EXPECT_NEAR((ep + em - 2.0 * e0) / 2.0, G(k, k), 1e-3 * G(k, k)) << k;
    }
}

TEST(ShotIdentity, JointIdentityOfSeveralViewsIsAsGoodAsEachFrameAndOneForAll)
{
    // Nine views of a face with 1.5 px landmark jitter, for three faces. The joint identity (the
    // prior counted once per frame: the average evidence of the frames under one frame's prior)
    // is one shape for every frame, and no worse than the frames' own identities on average:
    // closer in normals, as close in shape. (Measured, shape RMS joint vs mean per frame: 3.73
    // vs 3.72, 2.63 vs 2.70, 4.10 vs 4.18 mm. With the prior counted once for the whole shot
    // the shape RMS drops to 3.25, 2.37, 3.88 mm but the weakly constrained components pick up
    // the jitter: on bench_shots' moving head the normal error rose from 5.3° to 9.0°, so the
    // prior is counted per frame; docs/sequences.md.)
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModel& m = sfm();
    const FaceFitter fitter(m);
    for (unsigned seed : {11u, 12u, 13u}) {
        const Eigen::VectorXf truth = random_identity(m, seed);
        ShotOptions o;
        o.identity_out = test::scratch_dir() + "/shot.json";
        ShotState shot(o);
        std::mt19937 rng(9);
        const float yaws[] = {-30, -20, -10, 0, 10, 20, 30, -25, 25};
        const int keys[] = {1, 2, 3, 100, 4, 5, 6, 7, 8};  // out of order: summed in frame order
        double per_frame = 0.0, per_frame_n = 0.0;
        for (std::size_t i = 0; i < std::size(yaws); ++i) {
            const Camera cam = camera_at(yaws[i], 0.4f * yaws[i]);
            const FitResult fit = fitter.fit(test::synthetic_landmarks(m, truth, cam, 1.5f, rng),
                                             640, 600, landmark_only());
            per_frame += shape_rms(m, fit.shape, truth);
            per_frame_n += normal_error_deg(m, fit.shape, truth);
            shot.add_identity(keys[i], 1, fit, m);
        }
        per_frame /= double(std::size(yaws));
        per_frame_n /= double(std::size(yaws));
        const ShotIdentity joint = read_shot_identity(o.identity_out);
        EXPECT_EQ(joint.frames, (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8, 100}));
        EXPECT_EQ(joint.model_vertices, m.num_vertices());
        const double err = shape_rms(m, joint.shape, truth);
        const double err_n = normal_error_deg(m, joint.shape, truth);
        EXPECT_LT(err, 1.02 * per_frame)
            << "seed " << seed << ": joint " << err << " mm, per frame " << per_frame << " mm";
        EXPECT_LT(err_n, per_frame_n)
            << "seed " << seed << ": joint " << err_n << " deg, per frame " << per_frame_n;
        std::printf("seed %u: shape RMS joint %.2f / per frame %.2f mm, normals %.2f / %.2f deg\n",
                    seed, err, per_frame, err_n, per_frame_n);
    }
}
