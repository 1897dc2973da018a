// The real Surrey Face Model files load with the numbers of docs/sfm_format.md.
#include <facerelight/error.h>
#include <facerelight/face_model.h>

#include "test_data.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <set>

using namespace facerelight;

namespace {

const FaceModel& sfm()
{
    static const FaceModel model = load_face_model(test::shared_path("models/sfm"));
    return model;
}

}  // namespace

TEST(FaceModel, FindsTheFilesOfTheSfmFolder)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModelFiles f = find_face_model_files(dir);
    EXPECT_EQ(f.shape, dir + "/sfm_shape_3448.bin");
    EXPECT_EQ(f.blendshapes, dir + "/expression_blendshapes_3448.bin");
    EXPECT_EQ(f.mapping, dir + "/ibug_to_sfm.txt");
    EXPECT_EQ(f.contours, dir + "/sfm_model_contours.json");
    EXPECT_EQ(f.edge_topology, dir + "/sfm_3448_edge_topology.json");
}

TEST(FaceModel, ShapeModelHasTheDocumentedSizesAndValues)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModel& m = sfm();
    EXPECT_EQ(m.format_version, 1);
    EXPECT_EQ(m.num_vertices(), 3448);
    EXPECT_EQ(m.mean.size(), 10344);
    EXPECT_EQ(m.num_components(), 63);
    EXPECT_EQ(m.basis.rows(), 10344);
    EXPECT_EQ(m.rescaled_basis.rows(), 10344);
    EXPECT_EQ(m.rescaled_basis.cols(), 63);
    ASSERT_EQ(m.triangles.size(), 6736u);
    EXPECT_EQ(m.triangles[0], (std::array<int, 3>{845, 1724, 346}));
    EXPECT_NEAR(m.mean[0], -54.126, 1e-3);
    EXPECT_NEAR(m.mean[1], -49.502, 1e-3);
    EXPECT_NEAR(m.mean[2], -71.231, 1e-3);
    // Column-major basis: (0,0), (1,0), (0,1) as listed.
    EXPECT_NEAR(m.basis(0, 0), -0.0086005, 1e-6);
    EXPECT_NEAR(m.basis(1, 0), -0.0013528, 1e-6);
    EXPECT_NEAR(m.basis(0, 1), -0.0079185, 1e-6);
    // Orthonormal columns.
    const Eigen::MatrixXd g = m.basis.cast<double>().transpose() * m.basis.cast<double>();
    EXPECT_LT((g - Eigen::MatrixXd::Identity(63, 63)).cwiseAbs().maxCoeff(), 1e-4);
    EXPECT_NEAR(m.eigenvalues[0], 56502.37, 0.05);
    EXPECT_NEAR(m.eigenvalues[1], 29755.39, 0.05);
    EXPECT_NEAR(m.eigenvalues[2], 9637.45, 0.05);
    EXPECT_NEAR(m.eigenvalues[62], 45.58, 0.01);
    for (int k = 1; k < 63; ++k) EXPECT_LE(m.eigenvalues[k], m.eigenvalues[k - 1]);
    EXPECT_NEAR(m.rescaled_basis(5, 3), m.basis(5, 3) * std::sqrt(m.eigenvalues[3]), 1e-6);
    ASSERT_EQ(m.texcoords.cols(), 3448);
    EXPECT_NEAR(m.texcoords(0, 0), 0.18881, 1e-5);
    EXPECT_NEAR(m.texcoords(1, 0), 0.82003, 1e-5);
    EXPECT_GE(m.texcoords.minCoeff(), 0.0f);
    EXPECT_LE(m.texcoords.maxCoeff(), 1.0f);
    EXPECT_TRUE(m.texture_triangles.empty());
    EXPECT_TRUE(m.landmark_definitions.empty());
}

TEST(FaceModel, AxesAreTheDocumentedOnes)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModel& m = sfm();
    auto v = [&](int i) { return Eigen::Vector3f(m.mean.segment<3>(3 * i)); };
    EXPECT_NEAR(v(610).x(), 46.2, 0.1);   // left outer eye corner
    EXPECT_NEAR(v(177).x(), -46.2, 0.1);  // right outer eye corner
    EXPECT_NEAR(v(33).y(), -79.4, 0.1);   // chin
    EXPECT_NEAR(v(114).z(), 3.3, 0.1);    // nose tip
    // Counter-clockwise from the front: most triangles have +z normals.
    int front = 0;
    for (const auto& t : m.triangles)
        if ((v(t[1]) - v(t[0])).cross(v(t[2]) - v(t[0])).z() > 0) ++front;
    EXPECT_EQ(front, 6657);
    // v grows downwards: the chin is below the eyes in the texture.
    EXPECT_NEAR(m.texcoords(1, 33), 0.926, 0.002);
    EXPECT_GT(m.texcoords(1, 33), m.texcoords(1, 177));
}

TEST(FaceModel, BlendshapesHaveTheDocumentedNamesAndValues)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModel& m = sfm();
    ASSERT_EQ(m.expression_kind, ExpressionKind::Blendshapes);
    const std::vector<std::string> names = {"anger",     "disgust", "fear",
                                            "happiness", "sadness", "surprise"};
    EXPECT_EQ(m.expression_names, names);
    ASSERT_EQ(m.expressions.rows(), 10344);
    ASSERT_EQ(m.expressions.cols(), 6);
    const float first[6][3] = {{-1.3159f, 3.1502f, 1.6922f},  {-2.1852f, 4.0360f, 1.5121f},
                               {-4.4299f, 0.6021f, -7.0929f}, {-8.5030f, 9.2482f, -6.5791f},
                               {-1.4370f, 2.2783f, 0.6960f},  {3.4309f, -13.1970f, -16.6848f}};
    const double norms[6] = {181.2, 214.5, 263.7, 436.4, 155.8, 815.6};
    const double max_abs[6] = {5.27, 7.81, 10.71, 14.17, 6.95, 29.08};
    for (int e = 0; e < 6; ++e) {
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(m.expressions(k, e), first[e][k], 1e-4);
        EXPECT_NEAR(m.expressions.col(e).norm(), norms[e], 0.1);
        EXPECT_NEAR(m.expressions.col(e).cwiseAbs().maxCoeff(), max_abs[e], 0.01);
    }
    EXPECT_EQ(m.expression_mean.size(), 0);
}

TEST(FaceModel, LandmarkMappingHas50PairsAndTheContours)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModel& m = sfm();
    ASSERT_EQ(m.landmark_vertices.size(), 50u);
    std::set<int> mapped;
    for (const auto& lv : m.landmark_vertices) mapped.insert(lv.landmark);
    std::set<int> expected = {9};
    for (int k = 18; k <= 68; ++k)
        if (k != 61 && k != 65) expected.insert(k);
    EXPECT_EQ(mapped, expected);
    auto vertex_of = [&](int landmark) {
        for (const auto& lv : m.landmark_vertices)
            if (lv.landmark == landmark) return lv.vertex;
        return -1;
    };
    EXPECT_EQ(vertex_of(9), 33);
    EXPECT_EQ(vertex_of(18), 225);
    EXPECT_EQ(vertex_of(21), 2086);
    EXPECT_EQ(vertex_of(24), 2091);
    EXPECT_EQ(vertex_of(28), 2842);
    EXPECT_EQ(vertex_of(31), 114);
    EXPECT_EQ(vertex_of(33), 2794);
    EXPECT_EQ(vertex_of(35), 2797);
    EXPECT_EQ(vertex_of(37), 177);
    EXPECT_EQ(vertex_of(46), 610);
    EXPECT_EQ(vertex_of(68), 404);
    EXPECT_TRUE(std::is_sorted(m.landmark_vertices.begin(), m.landmark_vertices.end(),
                               [](auto& a, auto& b) { return a.landmark < b.landmark; }));
    EXPECT_EQ(m.contour_landmarks_right, (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8}));
    EXPECT_EQ(m.contour_landmarks_left, (std::vector<int>{10, 11, 12, 13, 14, 15, 16, 17}));
}

TEST(FaceModel, ModelContourHas17MirroredVerticesPerSide)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModel& m = sfm();
    ASSERT_EQ(m.model_contour.right.size(), 17u);
    ASSERT_EQ(m.model_contour.left.size(), 17u);
    EXPECT_EQ(m.model_contour.right.front(), 380);
    EXPECT_EQ(m.model_contour.right.back(), 22);
    EXPECT_EQ(m.model_contour.left.front(), 795);
    EXPECT_EQ(m.model_contour.left.back(), 465);
    for (std::size_t i = 0; i < 17; ++i) {
        const Eigen::Vector3f r = m.mean.segment<3>(3 * m.model_contour.right[i]);
        const Eigen::Vector3f l = m.mean.segment<3>(3 * m.model_contour.left[i]);
        EXPECT_LT(r.x(), 0.0f);  // subject's right = −x
        EXPECT_NEAR(r.x(), -l.x(), 3.0);
        EXPECT_NEAR(r.y(), l.y(), 3.0);
    }
}

TEST(FaceModel, EdgeTopologyHas10184EdgesAnd160BoundaryEdges)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModel& m = sfm();
    ASSERT_EQ(m.edges.adjacent_faces.size(), 10184u);
    ASSERT_EQ(m.edges.adjacent_vertices.size(), 10184u);
    int boundary = 0;
    for (const auto& f : m.edges.adjacent_faces) boundary += f[0] < 0;
    EXPECT_EQ(boundary, 160);
    // The first entry of the file is faces (193, 3681), vertices (1, 894), 1-based.
    EXPECT_EQ(m.edges.adjacent_faces[0], (std::array<int, 2>{192, 3680}));
    EXPECT_EQ(m.edges.adjacent_vertices[0], (std::array<int, 2>{0, 893}));
    // The file's edges are exactly the unique edges of the triangles (checked independently).
    const EdgeTopology g = edge_topology_from_triangles(m.triangles, m.num_vertices());
    ASSERT_EQ(g.adjacent_vertices.size(), 10184u);
    std::set<std::array<int, 4>> a, b;
    for (std::size_t i = 0; i < 10184; ++i) {
        a.insert({m.edges.adjacent_vertices[i][0], m.edges.adjacent_vertices[i][1],
                  m.edges.adjacent_faces[i][0], m.edges.adjacent_faces[i][1]});
        b.insert({g.adjacent_vertices[i][0], g.adjacent_vertices[i][1], g.adjacent_faces[i][0],
                  g.adjacent_faces[i][1]});
    }
    EXPECT_EQ(a, b);
}

TEST(FaceModel, MeshOfTheMeanShape)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModel& m = sfm();
    const Eigen::VectorXf s = model_shape(m, Eigen::VectorXf(), Eigen::VectorXf());
    EXPECT_EQ(s, m.mean);
    Eigen::VectorXf alpha = Eigen::VectorXf::Zero(2);
    alpha[1] = 1.0f;
    Eigen::VectorXf psi = Eigen::VectorXf::Zero(6);
    psi[5] = 0.5f;
    const Eigen::VectorXf t = model_shape(m, alpha, psi);
    EXPECT_NEAR(t[7], m.mean[7] + m.rescaled_basis(7, 1) + 0.5f * m.expressions(7, 5), 1e-4);
    const Mesh mesh = model_mesh(m, t);
    EXPECT_EQ(mesh.vertices.cols(), 3448);
    EXPECT_EQ(mesh.vertices(1, 2), t[7]);
    EXPECT_EQ(mesh.triangles.size(), 6736u);
    EXPECT_EQ(mesh.texcoords.cols(), 3448);
    EXPECT_THROW(model_shape(m, Eigen::VectorXf::Zero(64), Eigen::VectorXf()), Error);
}
