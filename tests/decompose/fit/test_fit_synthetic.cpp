// The fit on synthetic landmarks generated from known coefficients and camera, and its
// behaviour on bad input.
#include <facerelight/error.h>
#include <facerelight/face_model.h>
#include <facerelight/fit.h>

#include "test_data.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <random>

using namespace facerelight;

namespace {

const FaceModel& sfm()
{
    static const FaceModel model = load_face_model(test::shared_path("models/sfm"));
    return model;
}

struct Synthetic {
    Eigen::VectorXf alpha, psi;
    Camera camera;
    Eigen::VectorXf shape;
    Eigen::Matrix2Xf landmarks;
};

// Landmarks of a known face: the mapped ones at their vertices; with `contour`, those of the
// side turned toward the camera (the subject's right for yaw ≥ 0) at every other model contour
// vertex. The far side's contour landmarks stay missing: on a real face they lie on the
// silhouette, which the model contour vertices are not.
Synthetic make_face(const FaceModel& m, float yaw, float pitch, float roll, bool contour,
                    int components = 10, unsigned seed = 1)
{
    Synthetic s;
    std::mt19937 rng(seed);
    std::normal_distribution<float> g(0.0f, 0.7f);
    s.alpha = Eigen::VectorXf::Zero(components);
    for (int k = 0; k < components; ++k) s.alpha[k] = g(rng);
    s.psi = Eigen::VectorXf::Zero(m.num_expressions());
    s.psi[0] = 0.6f;
    s.psi[3] = 0.4f;
    s.psi[5] = 0.2f;
    s.camera.rotation = rotation_from_pose(yaw, pitch, roll);
    s.camera.scale = 2.0f;
    s.camera.translation = {320.0f, 410.0f};
    s.shape = model_shape(m, s.alpha, s.psi);
    s.landmarks = Eigen::Matrix2Xf::Constant(2, 68, std::nanf(""));
    auto at = [&](int v) { return s.camera.project(s.shape.segment<3>(3 * v)); };
    for (const auto& lv : m.landmark_vertices) s.landmarks.col(lv.landmark - 1) = at(lv.vertex);
    const bool right = yaw >= 0.0f;
    if (contour)
        for (int i = 0; i < 8; ++i)
            s.landmarks.col((right ? m.contour_landmarks_right : m.contour_landmarks_left)[i] - 1) =
                at((right ? m.model_contour.right : m.model_contour.left)[std::size_t(2 * i)]);
    return s;
}

double mapped_error(const FaceModel& m, const FitResult& r, const Synthetic& s)
{
    double worst = 0.0;
    for (const auto& lv : m.landmark_vertices) {
        const Eigen::Vector2f p = r.camera.project(r.vertices.col(lv.vertex));
        worst = std::max(worst, double((p - s.landmarks.col(lv.landmark - 1)).norm()));
    }
    return worst;
}

}  // namespace

TEST(FitSynthetic, RecoversShapeExpressionAndCamera)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModel& m = sfm();
    const FaceFitter fitter(m);
    for (const auto& p : std::vector<std::array<float, 3>>{{0, 0, 0}, {20, -10, 5}, {-35, 8, -6}}) {
        const Synthetic s = make_face(m, p[0], p[1], p[2], false);
        FitOptions o;
        o.num_shape_coefficients = 10;
        o.lambda = 0.01f;
        o.front_contour = false;
        o.occluding_contour = false;
        o.iterations = 200;
        const FitResult r = fitter.fit(s.landmarks, 640, 800, o);
        SCOPED_TRACE("yaw " + std::to_string(p[0]));
        EXPECT_LT(mapped_error(m, r, s), 0.5);
        EXPECT_LT(r.rms_px, 0.2f);
        EXPECT_EQ(r.landmarks_used, 50);
        EXPECT_LT((r.pose - Eigen::Vector3f(p[0], p[1], p[2])).cwiseAbs().maxCoeff(), 0.5f);
        EXPECT_NEAR(r.camera.scale, 2.0f, 0.02f);
        EXPECT_LT((r.camera.translation - s.camera.translation).norm(), 1.5f);
        ASSERT_EQ(r.shape.size(), 10);
        EXPECT_LT((r.shape - s.alpha).cwiseAbs().maxCoeff(), 0.15f) << r.shape.transpose();
        ASSERT_EQ(r.expression.size(), 6);
        EXPECT_LT((r.expression - s.psi).cwiseAbs().maxCoeff(), 0.1f) << r.expression.transpose();
        EXPECT_GE(r.expression.minCoeff(), 0.0f);
        // The fitted mesh is the true face, to well under a millimetre on average.
        const Eigen::Map<const Eigen::Matrix3Xf> truth(s.shape.data(), 3, m.num_vertices());
        EXPECT_LT((r.vertices - truth).colwise().norm().mean(), 1.0f);
    }
}

TEST(FitSynthetic, FullFitWithContoursReprojectsTheLandmarks)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModel& m = sfm();
    for (float yaw : {-30.0f, 0.0f, 25.0f}) {
        const Synthetic s = make_face(m, yaw, 5, 0, true, 20, 3);
        FitOptions o;
        o.lambda = 0.1f;
        o.iterations = 30;
        const FitResult r = fit_face_model(m, s.landmarks, 640, 800, o);
        SCOPED_TRACE("yaw " + std::to_string(yaw));
        EXPECT_LT(r.rms_px, 0.5f);
        // 20 weakly regularised components can trade a few degrees of yaw for asymmetry of
        // the face (the landmarks alone do not fix it), so the pose is only checked loosely.
        EXPECT_LT(std::abs(r.pose[0] - yaw), 4.0f);
        int front = 0;
        for (const auto& c : r.correspondences) front += c.kind == CorrespondenceKind::FrontContour;
        EXPECT_EQ(front, 8);
        EXPECT_EQ(r.iterations, 30);
    }
}

TEST(FitSynthetic, PositiveYawIsReportedAsPositive)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModel& m = sfm();
    for (float yaw : {-40.0f, -15.0f, 15.0f, 40.0f}) {
        const Synthetic s = make_face(m, yaw, 0, 0, true, 0);
        const FitResult r = fit_face_model(m, s.landmarks, 640, 800);
        EXPECT_GT(r.pose[0] * yaw, 0.0f);
        EXPECT_NEAR(r.pose[0], yaw, 2.0f);
        // Turned toward the image right: the nose tip (landmark 31) lies right of the midpoint
        // of the outer eye corners (37, 46).
        const float mid = 0.5f * (s.landmarks(0, 36) + s.landmarks(0, 45));
        EXPECT_EQ(s.landmarks(0, 30) > mid, yaw > 0);
    }
}

TEST(FitSynthetic, DeterministicAndTranslationInvariant)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModel& m = sfm();
    const Synthetic s = make_face(m, 12, -4, 3, true, 20, 5);
    const FaceFitter fitter(m);
    const FitResult a = fitter.fit(s.landmarks, 640, 800);
    const FitResult b = fitter.fit(s.landmarks, 640, 800);
    EXPECT_EQ(a.vertices, b.vertices);
    EXPECT_EQ(a.shape, b.shape);
    EXPECT_EQ(a.expression, b.expression);
    EXPECT_EQ(a.rms_px, b.rms_px);
    // Landmarks far outside the image: the same face, shifted.
    Eigen::Matrix2Xf shifted = s.landmarks;
    shifted.row(0).array() += 5000.0f;
    shifted.row(1).array() -= 3000.0f;
    const FitResult c = fitter.fit(shifted, 640, 800);
    EXPECT_NEAR(c.rms_px, a.rms_px, 1e-3f);
    EXPECT_NEAR(c.camera.translation.x(), a.camera.translation.x() + 5000.0f, 0.05f);
    EXPECT_LT((c.shape - a.shape).cwiseAbs().maxCoeff(), 1e-3f);
    // Very far (1e8 px): still finite.
    shifted.row(0).array() += 1e8f;
    const FitResult d = fitter.fit(shifted, 640, 800);
    EXPECT_TRUE(d.vertices.allFinite());
    EXPECT_TRUE(std::isfinite(d.rms_px));
}

TEST(FitSynthetic, MissingLandmarksAreSkipped)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModel& m = sfm();
    const Synthetic s = make_face(m, 10, 0, 0, true, 10, 9);
    Eigen::Matrix2Xf l = s.landmarks;
    for (int k = 0; k < 68; k += 2) l(k % 2, k) = std::nanf("");  // every other one (x only)
    l(1, 40) = std::numeric_limits<float>::infinity();
    l(0, 50) = 3e9f;  // beyond ±1e9: treated as missing
    FitOptions o;
    o.lambda = 0.1f;
    const FitResult r = fit_face_model(m, l, 640, 800, o);
    EXPECT_LT(r.landmarks_used, 30);
    EXPECT_GT(r.landmarks_used, 20);
    EXPECT_TRUE(r.vertices.allFinite());
    EXPECT_LT(r.rms_px, 1.0f);
    for (const auto& c : r.correspondences) EXPECT_TRUE(c.point.allFinite());
}

TEST(FitSynthetic, DegenerateLandmarksAreErrors)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModel& m = sfm();
    const FaceFitter fitter(m);
    const Synthetic s = make_face(m, 0, 0, 0, true);
    // Collinear.
    Eigen::Matrix2Xf line(2, 68);
    for (int k = 0; k < 68; ++k) line.col(k) = Eigen::Vector2f(100.0f + 3.0f * k, 50.0f + k);
    EXPECT_THROW(fitter.fit(line, 640, 800), Error);
    // All at one point.
    EXPECT_THROW(fitter.fit(Eigen::Matrix2Xf::Constant(2, 68, 10.0f), 640, 800), Error);
    // Only three valid.
    Eigen::Matrix2Xf three = Eigen::Matrix2Xf::Constant(2, 68, std::nanf(""));
    for (int k : {36, 45, 30}) three.col(k) = s.landmarks.col(k);
    EXPECT_THROW(fitter.fit(three, 640, 800), Error);
    // Bad sizes and options.
    EXPECT_THROW(fitter.fit(s.landmarks, 0, 800), Error);
    EXPECT_THROW(fitter.fit(s.landmarks.leftCols(67), 640, 800), Error);
    FitOptions o;
    o.num_shape_coefficients = 64;
    EXPECT_THROW(fitter.fit(s.landmarks, 640, 800, o), Error);
    o = FitOptions();
    o.iterations = -1;
    EXPECT_THROW(fitter.fit(s.landmarks, 640, 800, o), Error);
    // Nearly collinear after some missing: still either a clean error or a finite result.
    Eigen::Matrix2Xf noisy = line;
    noisy(1, 30) += 2.0f;
    try {
        const FitResult r = fitter.fit(noisy, 640, 800);
        EXPECT_TRUE(r.vertices.allFinite());
    } catch (const Error&) {
    }
}

TEST(FitSynthetic, HandMadeModelsOutOfRangeAreRefused)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    FaceModel m = sfm();
    m.landmark_vertices[3].vertex = 3448;
    EXPECT_THROW(FaceFitter{m}, Error);
    m = sfm();
    m.model_contour.left.push_back(-1);
    EXPECT_THROW(FaceFitter{m}, Error);
    m = sfm();
    m.edges.adjacent_faces[5][1] = 6736;
    EXPECT_THROW(FaceFitter{m}, Error);
    m = sfm();
    m.contour_landmarks_right.push_back(69);
    EXPECT_THROW(FaceFitter{m}, Error);
    m = sfm();
    m.triangles[0][2] = 5000;
    EXPECT_THROW(FaceFitter{m}, Error);
}

TEST(FitSynthetic, OptionsSwitchStagesOff)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModel& m = sfm();
    const Synthetic s = make_face(m, -20, 0, 0, true, 10, 2);
    FitOptions o;
    o.fit_expressions = false;
    o.front_contour = false;
    o.occluding_contour = false;
    o.iterations = 0;
    const FitResult r0 = fit_face_model(m, s.landmarks, 640, 800, o);
    EXPECT_EQ(r0.expression, Eigen::VectorXf::Zero(6));
    EXPECT_EQ(r0.shape, Eigen::VectorXf::Zero(63));  // no iteration: the mean face
    EXPECT_EQ(r0.correspondences.size(), 50u);
    o.iterations = 3;
    const FitResult r3 = fit_face_model(m, s.landmarks, 640, 800, o);
    EXPECT_EQ(r3.iterations, 3);
    EXPECT_LT(r3.rms_px, r0.rms_px);
    for (const auto& c : r3.correspondences) EXPECT_EQ(c.kind, CorrespondenceKind::Landmark);
    o = FitOptions();
    o.num_shape_coefficients = 0;
    const FitResult rk = fit_face_model(m, s.landmarks, 640, 800, o);
    EXPECT_EQ(rk.shape.size(), 0);
}

TEST(FitSynthetic, PcaExpressionModelIsFittedLinearly)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    FaceModel m = sfm();
    // The blendshapes reinterpreted as a PCA expression model with a zero mean: ψ may be
    // negative and is regularised.
    m.expression_kind = ExpressionKind::Pca;
    m.expression_mean = Eigen::VectorXf::Zero(m.mean.size());
    Synthetic s = make_face(m, 5, 0, 0, false, 10, 4);
    s.psi[1] = -0.5f;
    s.shape = model_shape(m, s.alpha, s.psi);
    for (const auto& lv : m.landmark_vertices)
        s.landmarks.col(lv.landmark - 1) = s.camera.project(s.shape.segment<3>(3 * lv.vertex));
    FitOptions o;
    o.num_shape_coefficients = 10;
    o.lambda = 0.01f;
    o.lambda_expression = 0.01f;
    o.front_contour = o.occluding_contour = false;
    o.iterations = 20;
    const FitResult r = fit_face_model(m, s.landmarks, 640, 800, o);
    EXPECT_LT(r.expression[1], -0.2f);
    EXPECT_LT(r.rms_px, 0.3f);
}

TEST(FitSynthetic, JsonHasTheFieldsOfDesignSection5)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModel& m = sfm();
    const Synthetic s = make_face(m, 10, 0, 0, true);
    const FitOptions o;
    const FitResult r = fit_face_model(m, s.landmarks, 640, 800, o);
    const nlohmann::json j = nlohmann::json::parse(fit_json(r, o, m));
    EXPECT_FLOAT_EQ(j.at("rms_px").get<float>(), r.rms_px);
    EXPECT_EQ(j.at("iterations").get<int>(), 5);
    EXPECT_FLOAT_EQ(j.at("lambda").get<float>(), o.lambda);
    EXPECT_EQ(j.at("lambda_units").get<std::string>(), "mm2");
    EXPECT_EQ(j.at("shape").size(), 63u);
    EXPECT_EQ(j.at("expression").size(), 6u);
    EXPECT_EQ(j.at("expression_names")[5].get<std::string>(), "surprise");
    for (const char* k : {"camera", "shape", "expression", "contour", "occluding", "mesh", "total"})
        EXPECT_TRUE(j.at("timings_ms").contains(k)) << k;
    EXPECT_EQ(j.at("correspondences").at("landmark").get<int>(), 50);
}
