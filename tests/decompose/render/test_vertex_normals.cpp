// vertex_normals: weightings against hand-computed sums, robustness to degenerate input.
#include <facerelight/error.h>
#include <facerelight/rasterize.h>

#include "render_test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace facerelight;

namespace {

void expect_vec(const Eigen::Vector3f& got, const Eigen::Vector3f& want, float tol = 1e-6f)
{
    EXPECT_NEAR(got.x(), want.x(), tol);
    EXPECT_NEAR(got.y(), want.y(), tol);
    EXPECT_NEAR(got.z(), want.z(), tol);
}

// Two triangles meeting at the origin: T1 in the plane z = 0 (normal +z, corner angle 90°,
// area 1/2) and T2 in the plane x = 0 (normal +x, corner angle 45°, area 2).
Mesh two_planes()
{
    Mesh m;
    m.vertices.resize(3, 5);
    m.vertices << 0, 1, 0, 0, 0,  //
        0, 0, 1, 2, 2,            //
        0, 0, 0, 0, 2;
    m.triangles = {{0, 1, 2}, {0, 3, 4}};
    return m;
}

}  // namespace

TEST(VertexNormals, WeightingsMatchHandComputedSums)
{
    const Mesh m = two_planes();
    // Angle: (π/4)·x̂ + (π/2)·ẑ ∝ (1, 0, 2).
    expect_vec(vertex_normals(m, NormalWeighting::Angle).col(0),
               Eigen::Vector3f(1, 0, 2).normalized());
    // Area: 2·x̂ + ½·ẑ ∝ (4, 0, 1).
    expect_vec(vertex_normals(m, NormalWeighting::Area).col(0),
               Eigen::Vector3f(4, 0, 1).normalized());
    // Uniform: x̂ + ẑ.
    expect_vec(vertex_normals(m, NormalWeighting::Uniform).col(0),
               Eigen::Vector3f(1, 0, 1).normalized());
    // The default is the thesis's angle weighting; vertices of one triangle get its normal.
    const Eigen::Matrix3Xf n = vertex_normals(m);
    expect_vec(n.col(0), Eigen::Vector3f(1, 0, 2).normalized());
    expect_vec(n.col(1), Eigen::Vector3f(0, 0, 1));
    expect_vec(n.col(4), Eigen::Vector3f(1, 0, 0));
}

TEST(VertexNormals, AngleWeightingIgnoresTheTriangulationOfACubeCorner)
{
    // Three faces of a unit cube at the corner (1, 1, 1); the +z face is split into three
    // triangles fanning from the corner, the others into one or two. The angle-weighted normal
    // is the diagonal whatever the split; the unweighted sum is not.
    Mesh m;
    m.vertices.resize(3, 8);
    m.vertices << 1, 0, 0, 1, 0.5f, 1, 1, 0,  //
        1, 1, 0, 0, 0, 1, 0, 1,               //
        1, 1, 1, 1, 1, 0, 0, 0;
    // +z face (z = 1): corner 0, then 1 (0,1,1), 2 (0,0,1), 4 (0.5,0,1), 3 (1,0,1): fan from 0.
    m.triangles = {{0, 1, 2},
                   {0, 2, 4},
                   {0, 4, 3},
                   // +x face (x = 1): 0, 3 (1,0,1), 6 (1,0,0), 5 (1,1,0): two triangles.
                   {0, 3, 6},
                   {0, 6, 5},
                   // +y face (y = 1): 0, 5 (1,1,0), 7 (0,1,0), 1 (0,1,1): one triangle 0-5-1.
                   {0, 5, 1}};
    const Eigen::Matrix3Xf angle = vertex_normals(m, NormalWeighting::Angle);
    expect_vec(angle.col(0), Eigen::Vector3f(1, 1, 1).normalized(), 1e-6f);
    const Eigen::Matrix3Xf uniform = vertex_normals(m, NormalWeighting::Uniform);
    // 3 triangles on +z, 2 on +x, 1 on +y.
    expect_vec(uniform.col(0), Eigen::Vector3f(2, 1, 3).normalized(), 1e-6f);
}

TEST(VertexNormals, SphereNormalsAreRadial)
{
    const Mesh m = test::icosphere(4);
    const Eigen::Matrix3Xf n = vertex_normals(m);
    double worst = 0.0;
    for (Eigen::Index v = 0; v < m.vertices.cols(); ++v) {
        const double c = double(n.col(v).dot(m.vertices.col(v).normalized()));
        worst = std::max(worst, std::acos(std::min(1.0, c)) * 180.0 / M_PI);
    }
    EXPECT_LT(worst, 0.2);  // degrees; 2562 vertices, ~4° edges
}

TEST(VertexNormals, DegenerateInputGivesZeroNotNaN)
{
    const float nan = std::numeric_limits<float>::quiet_NaN();
    Mesh m;
    m.vertices.resize(3, 7);
    m.vertices << 0, 1, 2, 0, 0, 1, 1e30f,  //
        0, 1, 2, 0, 1, 0, 1e30f,            //
        0, 1, 2, 0, 0, nan, 0;
    m.triangles = {{0, 1, 2},   // collinear
                   {0, 0, 1},   // repeated vertex
                   {3, 4, 5}};  // NaN vertex
    const Eigen::Matrix3Xf n = vertex_normals(m);
    for (Eigen::Index v = 0; v < n.cols(); ++v) {
        EXPECT_TRUE(n.col(v).allFinite());
        EXPECT_EQ(n.col(v).norm(), 0.0f) << v;
    }
    // Huge but finite coordinates keep a unit normal.
    Mesh huge;
    huge.vertices.resize(3, 3);
    huge.vertices << 0, 3e38f, 0,  //
        0, 0, 3e38f,               //
        0, 0, 0;
    huge.triangles = {{0, 1, 2}};
    const Eigen::Matrix3Xf hn = vertex_normals(huge);
    for (int v = 0; v < 3; ++v) expect_vec(hn.col(v), Eigen::Vector3f(0, 0, 1));
    // Empty mesh.
    EXPECT_EQ(vertex_normals(Mesh{}).cols(), 0);
}

TEST(VertexNormals, IndexOutOfRangeThrows)
{
    Mesh m = two_planes();
    m.triangles.push_back({0, 1, 5});
    EXPECT_THROW(vertex_normals(m), Error);
}
