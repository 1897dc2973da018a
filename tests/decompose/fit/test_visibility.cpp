// The depth-buffer visibility against eos's brute-force ray cast.
#include <facerelight/face_model.h>
#include <facerelight/fit.h>

#include "fit/contour_correspondences.h"
#include "fit/depth_buffer.h"
#include "test_data.h"

#include <gtest/gtest.h>

using namespace facerelight;

namespace {

// eos's test: occluded if the ray toward +z hits any triangle (other than the vertex's own).
bool brute_force_visible(const Eigen::Matrix3Xf& P, const std::vector<std::array<int, 3>>& tris,
                         int v)
{
    for (const auto& t : tris) {
        if (t[0] == v || t[1] == v || t[2] == v) continue;
        if (ray_hits_triangle(P.col(v), P.col(t[0]), P.col(t[1]), P.col(t[2]))) return false;
    }
    return true;
}

}  // namespace

TEST(Visibility, RayTriangleTest)
{
    const Eigen::Vector3f a(0, 0, 5), b(4, 0, 5), c(0, 4, 5);
    EXPECT_TRUE(ray_hits_triangle({1, 1, 0}, a, b, c));
    EXPECT_TRUE(ray_hits_triangle({1, 1, 0}, a, c, b));   // either winding
    EXPECT_FALSE(ray_hits_triangle({3, 3, 0}, a, b, c));  // outside
    EXPECT_FALSE(ray_hits_triangle({1, 1, 6}, a, b, c));  // behind the origin
    EXPECT_FALSE(ray_hits_triangle({1, 1, 5}, a, b, c));  // on the plane, t = 0
}

TEST(Visibility, TwoLayers)
{
    // A square at z = 0 and a smaller one in front of its centre at z = 10.
    Eigen::Matrix3Xf P(3, 8);
    P << 0, 10, 10, 0, 4, 6, 6, 4,  //
        0, 0, 10, 10, 4, 4, 6, 6,   //
        0, 0, 0, 0, 10, 10, 10, 10;
    std::vector<std::array<int, 3>> tris = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
    Eigen::Matrix3Xf Q(3, 9);
    Q.leftCols(8) = P;
    Q.col(8) = Eigen::Vector3f(5, 5, 0);  // a vertex on the back square, behind the front one
    tris.push_back({0, 1, 8});
    DepthBuffer d;
    d.rasterise(Q, tris, 16);
    for (int v = 0; v < 8; ++v) EXPECT_TRUE(d.visible(v, Q, tris)) << v;
    EXPECT_FALSE(d.visible(8, Q, tris));
}

TEST(Visibility, DepthBufferEqualsBruteForceRayCastOnTheSfm)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const FaceModel m = load_face_model(dir);
    OccludingContour oc;
    int candidates = 0, hidden = 0;
    for (const auto& p : std::vector<std::array<float, 3>>{{0, 0, 0},
                                                           {-28.7f, 5.2f, -5.6f},
                                                           {29.8f, -19.3f, -20.6f},
                                                           {-51.8f, 3.2f, 16.3f},
                                                           {70, 10, 0},
                                                           {-85, -20, 10},
                                                           {10, 45, 0}}) {
        const Eigen::Matrix3f R = rotation_from_pose(p[0], p[1], p[2]);
        const std::vector<int> cand = oc.boundary_vertices(m, m.mean.data(), R);
        const Eigen::Matrix3Xf& P = oc.rotated();
        for (int resolution : {16, 64, 192}) {
            DepthBuffer d;
            d.rasterise(P, m.triangles, resolution);
            for (int v : cand) {
                const bool bf = brute_force_visible(P, m.triangles, v);
                ASSERT_EQ(d.visible(v, P, m.triangles), bf)
                    << "vertex " << v << " yaw " << p[0] << " resolution " << resolution;
                if (resolution == 64) hidden += !bf;
            }
        }
        candidates += int(cand.size());
        // Every vertex, not only the boundary ones, at one resolution.
        DepthBuffer d;
        d.rasterise(P, m.triangles, 64);
        for (int v = 0; v < m.num_vertices(); v += 7)
            ASSERT_EQ(d.visible(v, P, m.triangles), brute_force_visible(P, m.triangles, v)) << v;
    }
    EXPECT_GT(candidates, 500);
    EXPECT_GT(hidden, 50);  // occluded candidates exist, so the comparison means something
}
