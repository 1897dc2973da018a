// Synthetic landmark sets on the Surrey Face Model, shared by the fit and shot tests: a random
// identity, the mapped landmarks of its neutral face seen by a camera (with pixel noise), the
// camera at a pose, and fit options that use the landmarks alone.
#pragma once

#include <facerelight/face_model.h>
#include <facerelight/fit.h>

#include "test_data.h"

#include <cmath>
#include <random>

namespace facerelight::test {

/// The shared Surrey Face Model (callers check FR_REQUIRE_SHARED first).
inline const FaceModel& sfm()
{
    static const FaceModel model = load_face_model(shared_path("models/sfm"));
    return model;
}

/// Identity coefficients drawn from N(0, 0.7²), reproducibly from `seed`.
inline Eigen::VectorXf random_identity(const FaceModel& m, unsigned seed)
{
    std::mt19937 rng(seed);
    std::normal_distribution<float> g(0.0f, 0.7f);
    Eigen::VectorXf a(m.num_components());
    for (int k = 0; k < a.size(); ++k) a[k] = g(rng);
    return a;
}

/// The mapped landmarks of a face (identity alpha, no expression) seen by `cam`, with Gaussian
/// noise of `noise_px`; unmapped landmarks are NaN.
inline Eigen::Matrix2Xf synthetic_landmarks(const FaceModel& m, const Eigen::VectorXf& alpha,
                                            const Camera& cam, float noise_px, std::mt19937& rng)
{
    std::normal_distribution<float> n(0.0f, noise_px);
    const Eigen::VectorXf s = model_shape(m, alpha, Eigen::VectorXf::Zero(m.num_expressions()));
    Eigen::Matrix2Xf lm = Eigen::Matrix2Xf::Constant(2, 68, std::nanf(""));
    for (const auto& lv : m.landmark_vertices)
        lm.col(lv.landmark - 1) =
            cam.project(s.segment<3>(3 * lv.vertex)) + Eigen::Vector2f(n(rng), n(rng));
    return lm;
}

/// A camera at (yaw, pitch) degrees, scale 1.8 px/mm, centred in a 640 × 600 frame.
inline Camera camera_at(float yaw, float pitch)
{
    Camera c;
    c.rotation = rotation_from_pose(yaw, pitch, 0.0f);
    c.scale = 1.8f;
    c.translation = {320.0f, 300.0f};
    return c;
}

/// Fit options without the contour stages: the landmarks alone.
inline FitOptions landmark_only()
{
    FitOptions o;
    o.front_contour = false;
    o.occluding_contour = false;
    return o;
}

}  // namespace facerelight::test
