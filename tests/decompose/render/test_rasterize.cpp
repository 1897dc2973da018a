// rasterize: planes with exact normals and heights, camera conventions of DESIGN §4, exact
// coverage fractions, culling, depth order, degenerate input and argument errors.
#include <facerelight/error.h>
#include <facerelight/rasterize.h>

#include "render_test_meshes.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>

using namespace facerelight;

namespace {

RasterOptions size(int w, int h)
{
    RasterOptions o;
    o.width = w;
    o.height = h;
    return o;
}

Camera camera(const Eigen::Matrix3f& r, float s, float tx, float ty)
{
    Camera c;
    c.rotation = r;
    c.scale = s;
    c.translation = {tx, ty};
    return c;
}

int covered(const RasterResult& r)
{
    int n = 0;
    for (float m : r.mask) n += m > 0.0f;
    return n;
}

}  // namespace

TEST(Rasterize, TiltedPlaneUnderARotatedCameraHasTheExactNormalAndHeight)
{
    // Plane z = 3 + 0.4·x − 0.25·y (mm), seen by a camera turned 25° about (0.3, 1, 0.2).
    const float gx = 0.4f, gy = -0.25f, c = 3.0f;
    const Mesh m = test::tilted_grid(12, -40, 40, -30, 30, c, gx, gy);
    const Eigen::Matrix3f rot =
        Eigen::AngleAxisf(25.0f * float(M_PI) / 180.0f, Eigen::Vector3f(0.3f, 1, 0.2f).normalized())
            .toRotationMatrix();
    const float s = 2.5f, tx = 160.2f, ty = 121.9f;
    const RasterResult r = rasterize(m, camera(rot, s, tx, ty), size(320, 240));
    test::expect_all_finite(r);
    // Model normal (−gx, −gy, 1)/|…| rotated into camera space; the plane n·X = c·n_z becomes, in
    // camera pixels q = (x − tx, ty − y, P.Z) = s·R·X, n_c·q = s·c·n_z.
    const Eigen::Vector3d n = Eigen::Vector3d(-gx, -gy, 1).normalized();
    const Eigen::Vector3d nc = rot.cast<double>() * n;
    int interior = 0;
    for (int y = 0; y < r.height; ++y)
        for (int x = 0; x < r.width; ++x) {
            const std::size_t i = r.index(x, y);
            if (r.mask[i] != 1.0f) continue;
            ++interior;
            ASSERT_NEAR(r.normal_x[i], nc.x(), 1e-6);
            ASSERT_NEAR(r.normal_y[i], nc.y(), 1e-6);
            ASSERT_NEAR(r.normal_z[i], nc.z(), 1e-6);
            const double qx = x - tx, qy = ty - y;
            const double pz = (s * c * n.z() - nc.x() * qx - nc.y() * qy) / nc.z();
            ASSERT_NEAR(r.position_z[i], pz, 2e-3);  // vertices snap to 1/256 px
            ASSERT_EQ(r.position_y[i], float(r.height - 1 - y));
        }
    EXPECT_GT(interior, 20000);
}

TEST(Rasterize, ModelUpIsImageUpAndPositionFollowsTheCamera)
{
    // A 4 × 4 mm square centred at model (10, 20, 5): x = s·X + tx, y = ty − s·Y.
    const Mesh m = test::tilted_grid(1, 8, 12, 18, 22, 5.0f);
    const float s = 2.0f, tx = 50.0f, ty = 100.0f;
    const RasterResult r =
        rasterize(m, camera(Eigen::Matrix3f::Identity(), s, tx, ty), size(128, 128));
    // Square [66, 74] × [56, 64] in the image; pixels with a sub-sample inside.
    EXPECT_EQ(r.bbox, (Box2i{66, 56, 74, 64}));
    const std::size_t i = r.index(70, 60);
    EXPECT_EQ(r.mask[i], 1.0f);
    EXPECT_EQ(r.position_x[i], 70.0f);
    EXPECT_EQ(r.position_y[i], 127.0f - 60.0f);
    EXPECT_NEAR(r.position_z[i], s * 5.0f, 1e-5f);
    EXPECT_NEAR(r.normal_z[i], 1.0f, 1e-6f);
    EXPECT_EQ(r.max_height, s * 5.0f);
    EXPECT_EQ(r.depth[i], 1.0f);
}

TEST(Rasterize, CameraRotationTurnsTheNormalsAndPositions)
{
    const Mesh m = test::tilted_grid(2, -10, 10, -10, 10);
    // Yaw 30° about +y: the model's +z normal becomes (sin 30°, 0, cos 30°) in camera space.
    const Eigen::Matrix3f yaw =
        Eigen::AngleAxisf(float(M_PI) / 6, Eigen::Vector3f::UnitY()).toRotationMatrix();
    const RasterResult r = rasterize(m, camera(yaw, 3.0f, 64, 64), size(128, 128));
    const std::size_t c = r.index(64, 64);
    EXPECT_NEAR(r.normal_x[c], 0.5f, 1e-6f);
    EXPECT_NEAR(r.normal_y[c], 0.0f, 1e-6f);
    EXPECT_NEAR(r.normal_z[c], std::sqrt(3.0f) / 2.0f, 1e-6f);
    // Foreshortened along x: 60·cos 30° ≈ 51.96 px wide (x ∈ [38.02, 89.98]), 60 px high
    // (y ∈ [34, 94], edges through pixel centres, so those rows are half covered).
    EXPECT_EQ(r.bbox, (Box2i{38, 34, 90, 94}));
    double area = 0.0;
    for (float v : r.mask) area += v;
    const double exact = 60.0 * 60.0 * std::cos(M_PI / 6);
    EXPECT_NEAR(area, exact, 0.001 * exact);  // 4 sub-sample columns: ≤ 1/8 px per edge pixel
    // Height: P.Z = s·r3·X = −s·sin 30°·X while x − tx = s·cos 30°·X, so the image right (model
    // +x) is farther away: 20 px right of the centre, P.Z = −20·tan 30°.
    EXPECT_NEAR(r.position_z[r.index(84, 64)], -20.0 * std::tan(M_PI / 6), 1e-3);

    // Roll 90° about +z: the square at model +x lands above the centre of the image.
    const Mesh off = test::tilted_grid(1, 8, 12, -2, 2);
    const Eigen::Matrix3f roll =
        Eigen::AngleAxisf(float(M_PI) / 2, Eigen::Vector3f::UnitZ()).toRotationMatrix();
    const RasterResult q = rasterize(off, camera(roll, 2.0f, 64, 64), size(128, 128));
    EXPECT_NEAR(0.5 * (q.bbox.xmin + q.bbox.xmax), 64.0, 0.5);
    EXPECT_NEAR(0.5 * (q.bbox.ymin + q.bbox.ymax), 64.0 - 2.0 * 10.0, 0.5);
}

TEST(Rasterize, CoverageOfARectangleIsTheExactAreaFraction)
{
    // Image rectangle [10.25, 50.75] × [20.5, 40.25], two triangles; every edge falls between the
    // 4 × 4 sub-samples (±0.125, ±0.375), so each pixel's fraction is exact.
    const Mesh m = test::tilted_grid(1, 10.25f, 50.75f, -40.25f, -20.5f, 1.0f, 0.1f, 0.05f);
    const RasterResult r = rasterize(m, camera(Eigen::Matrix3f::Identity(), 1, 0, 0), size(64, 48));
    auto frac = [](double lo, double hi, int p) {
        return std::max(0.0, std::min(hi, p + 0.5) - std::max(lo, p - 0.5));
    };
    double total = 0.0;
    for (int y = 0; y < r.height; ++y)
        for (int x = 0; x < r.width; ++x) {
            const std::size_t i = r.index(x, y);
            const double want = frac(10.25, 50.75, x) * frac(20.5, 40.25, y);
            ASSERT_EQ(double(r.mask[i]), want) << x << "," << y;
            total += r.mask[i];
            if (r.mask[i] > 0.0f) {
                // N and P from the nearest covered sample, never 0.
                ASSERT_NEAR(r.normal_z[i], 1.0 / std::sqrt(1 + 0.01 + 0.0025), 1e-6);
                ASSERT_GT(r.position_z[i], 0.0f);
            }
        }
    EXPECT_NEAR(total, 40.5 * 19.75, 1e-9);
    // Pixel (51, 30): its centre is outside; the nearest covered sub-sample, (−0.375, −0.125)
    // from the centre (the first of two equidistant ones), gives its height z = 1 + 0.1·X + 0.05·Y.
    const std::size_t i = r.index(51, 30);
    EXPECT_NEAR(r.position_z[i], 1.0 + 0.1 * (51 - 0.375) + 0.05 * -(30 - 0.125), 1e-4);
    EXPECT_EQ(r.position_x[i], 51.0f);

    // One sample per pixel: a binary mask from the centres.
    RasterOptions o = size(64, 48);
    o.coverage_samples = 1;
    const RasterResult b = rasterize(m, camera(Eigen::Matrix3f::Identity(), 1, 0, 0), o);
    EXPECT_EQ(covered(b), (50 - 11 + 1) * (40 - 21 + 1));
    for (float v : b.mask) ASSERT_TRUE(v == 0.0f || v == 1.0f);
}

TEST(Rasterize, BackFacesAreCulledUnlessAsked)
{
    Mesh m = test::tilted_grid(1, -10, 10, -10, 10);
    for (auto& t : m.triangles) std::swap(t[1], t[2]);  // clockwise as the viewer sees it
    const Camera cam = camera(Eigen::Matrix3f::Identity(), 2, 32, 32);
    const RasterResult culled = rasterize(m, cam, size(64, 64));
    test::expect_all_outside(culled);
    RasterOptions o = size(64, 64);
    o.backface_culling = false;
    const RasterResult both = rasterize(m, cam, o);
    EXPECT_GT(covered(both), 1500);
    // Its vertex normals follow its (clockwise) winding: away from the viewer.
    EXPECT_NEAR(both.normal_z[both.index(32, 32)], -1.0f, 1e-6f);
}

TEST(Rasterize, NearestSurfaceWinsAndTiesGoToTheLowerIndex)
{
    // Two overlapping squares at z = 2 and z = 6, in both orders.
    for (bool high_first : {false, true}) {
        Mesh low = test::tilted_grid(1, -10, 10, -10, 10, 2.0f);
        Mesh high = test::tilted_grid(1, -5, 15, -5, 15, 6.0f);
        const Mesh& a = high_first ? high : low;
        const Mesh& b = high_first ? low : high;
        Mesh m;
        m.vertices.resize(3, a.vertices.cols() + b.vertices.cols());
        m.vertices << a.vertices, b.vertices;
        m.triangles = a.triangles;
        for (auto t : b.triangles) m.triangles.push_back({t[0] + 4, t[1] + 4, t[2] + 4});
        const RasterResult r =
            rasterize(m, camera(Eigen::Matrix3f::Identity(), 2, 32, 32), size(64, 64));
        const std::size_t overlap = r.index(32 + 4, 32 - 4);  // model (2, 2): both squares
        EXPECT_NEAR(r.position_z[overlap], 12.0f, 1e-5f);
        EXPECT_EQ(r.triangle[overlap] >= 2, !high_first);
        EXPECT_NEAR(r.position_z[r.index(32 - 16, 32 + 16)], 4.0f, 1e-5f);  // model (−8, −8)
    }
    // The same square twice: the lower triangle indices win everywhere.
    Mesh twice = test::tilted_grid(1, -10, 10, -10, 10);
    twice.triangles.push_back(twice.triangles[0]);
    twice.triangles.push_back(twice.triangles[1]);
    const RasterResult r =
        rasterize(twice, camera(Eigen::Matrix3f::Identity(), 2, 32, 32), size(64, 64));
    for (std::size_t i = 0; i < r.triangle.size(); ++i) ASSERT_LT(r.triangle[i], 2);
    EXPECT_EQ(r.mask[r.index(32, 32)], 1.0f);
}

TEST(Rasterize, DegenerateMeshesGiveFiniteOutsideValues)
{
    const Camera cam = camera(Eigen::Matrix3f::Identity(), 2, 32, 32);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    // Empty, no triangles, collinear, beyond the coordinate limit, infinite.
    std::vector<Mesh> meshes(5);
    meshes[1].vertices = Eigen::Matrix3Xf::Ones(3, 3);
    meshes[2].vertices.resize(3, 3);
    meshes[2].vertices << 0, 1, 2, 0, 1, 2, 0, 0, 0;
    meshes[2].triangles = {{0, 1, 2}};
    meshes[3].vertices.resize(3, 3);
    meshes[3].vertices << 0, 1e30f, 0, 0, 0, 1e30f, 0, 0, 0;
    meshes[3].triangles = {{0, 1, 2}};
    meshes[4].vertices.resize(3, 3);
    meshes[4].vertices << 0, std::numeric_limits<float>::infinity(), 0, 0, 0, 1, 0, 0, 0;
    meshes[4].triangles = {{0, 1, 2}};
    for (const Mesh& m : meshes) {
        const RasterResult r = rasterize(m, cam, size(64, 64));
        test::expect_all_finite(r);
        test::expect_all_outside(r);
        EXPECT_EQ(r.max_height, 0.0f);
    }
    // One NaN vertex: its triangles vanish, the rest renders, nothing is NaN.
    Mesh g = test::tilted_grid(4, -10, 10, -10, 10);
    g.vertices(2, 12) = nan;  // centre vertex of the 5 × 5 grid
    const RasterResult r = rasterize(g, cam, size(64, 64));
    test::expect_all_finite(r);
    EXPECT_GT(covered(r), 1000);
    EXPECT_EQ(r.mask[r.index(32, 32)], 0.0f);  // the hole around the NaN vertex
    EXPECT_EQ(r.mask[r.index(16, 16)], 1.0f);
    for (std::size_t i = 0; i < r.mask.size(); ++i)
        if (r.mask[i] > 0.0f) ASSERT_NEAR(r.normal_z[i], 1.0f, 1e-6f);
}

TEST(Rasterize, BadArgumentsThrow)
{
    const Mesh m = test::tilted_grid(1, -1, 1, -1, 1);
    const Camera cam = camera(Eigen::Matrix3f::Identity(), 2, 8, 8);
    EXPECT_THROW(rasterize(m, cam, size(0, 16)), Error);
    RasterOptions o = size(16, 16);
    o.coverage_samples = 9;
    EXPECT_THROW(rasterize(m, cam, o), Error);
    o.coverage_samples = 4;
    o.min_normal_z = 1.0f;
    EXPECT_THROW(rasterize(m, cam, o), Error);
    EXPECT_THROW(rasterize(m, camera(Eigen::Matrix3f::Identity(), 0, 8, 8), size(16, 16)), Error);
    Mesh bad = m;
    bad.triangles.push_back({0, 1, 4});
    EXPECT_THROW(rasterize(bad, cam, size(16, 16)), Error);
    const Eigen::Matrix3Xf wrong = Eigen::Matrix3Xf::Zero(3, 3);
    o = size(16, 16);
    o.model_normals = &wrong;
    EXPECT_THROW(rasterize(m, cam, o), Error);
    // Precomputed normals of the right size are used as given.
    const Eigen::Matrix3Xf tilted = Eigen::Vector3f(0, 0.6f, 0.8f).replicate(1, 4);
    o.model_normals = &tilted;
    const RasterResult r = rasterize(m, cam, o);
    EXPECT_NEAR(r.normal_y[r.index(8, 8)], 0.6f, 1e-6f);
}
