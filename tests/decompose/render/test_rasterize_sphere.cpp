// rasterize on a finely tessellated unit sphere against the analytic sphere: normals, height,
// depth, coverage (total = disc area), determinism across thread counts, region of interest.
#include <facerelight/parallel.h>
#include <facerelight/rasterize.h>

#include "render_test_meshes.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstring>

using namespace facerelight;

namespace {

constexpr int kW = 256, kH = 240;
constexpr float kScale = 100.0f;  // sphere radius in pixels
constexpr float kTx = 127.3f, kTy = 118.6f;

const Mesh& sphere()
{
    static const Mesh m = test::icosphere(6);  // 81920 triangles, ~1° edges
    return m;
}

Camera sphere_camera()
{
    Camera c;
    // A generic rotation: the normals only match the analytic sphere if the vertex normals are
    // rotated along with the positions.
    c.rotation = Eigen::AngleAxisf(0.7f, Eigen::Vector3f(1, 2, 3).normalized()).toRotationMatrix();
    c.scale = kScale;
    c.translation = {kTx, kTy};
    return c;
}

RasterOptions sphere_options()
{
    RasterOptions o;
    o.width = kW;
    o.height = kH;
    return o;
}

const RasterResult& sphere_result()
{
    static const RasterResult r = rasterize(sphere(), sphere_camera(), sphere_options());
    return r;
}

}  // namespace

TEST(RasterizeSphere, NormalsAndHeightMatchTheAnalyticSphere)
{
    const RasterResult& r = sphere_result();
    test::expect_all_finite(r);
    double worst_deg = 0.0, worst_pz = 0.0;
    int checked = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const double u = (x - kTx) / kScale, v = (kTy - y) / kScale;
            const double rho2 = u * u + v * v;
            if (rho2 >= 0.95 * 0.95) continue;
            const std::size_t i = r.index(x, y);
            const double nz = std::sqrt(1.0 - rho2);
            const Eigen::Vector3d want(u, v, nz);
            const Eigen::Vector3d got(r.normal_x[i], r.normal_y[i], r.normal_z[i]);
            ASSERT_NEAR(got.norm(), 1.0, 1e-5);
            worst_deg = std::max(worst_deg, std::acos(std::min(1.0, got.dot(want))) * 180.0 / M_PI);
            worst_pz = std::max(worst_pz, std::abs(r.position_z[i] - kScale * nz));
            EXPECT_EQ(r.position_x[i], float(x));
            EXPECT_EQ(r.position_y[i], float(kH - 1 - y));
            EXPECT_EQ(r.mask[i], 1.0f);
            ++checked;
        }
    EXPECT_GT(checked, 25000);
    EXPECT_LT(worst_deg, 0.5);
    // Chord sag of ~1° facets: ≤ 100·(1 − cos 0.7°) ≈ 0.0075 px along the normal, ≤ 0.025 px in
    // height at ρ = 0.95.
    EXPECT_LT(worst_pz, 0.05);
    RecordProperty("worst_normal_deg", std::to_string(worst_deg));
    RecordProperty("worst_pz_px", std::to_string(worst_pz));
}

TEST(RasterizeSphere, DepthIsOneAtTheApexAndFarOutside)
{
    const RasterResult& r = sphere_result();
    EXPECT_NEAR(r.max_height, kScale, 0.05f);
    float min_z = 1e30f;
    for (std::size_t i = 0; i < r.mask.size(); ++i) {
        if (r.mask[i] > 0.0f) {
            ASSERT_GE(r.depth[i], 1.0f);
            // Silhouette samples may land a little behind the equator (P.Z slightly < 0).
            ASSERT_LT(r.depth[i], kScale + 1.5f);
            ASSERT_FLOAT_EQ(r.depth[i], r.max_height + 1.0f - r.position_z[i]);
            min_z = std::min(min_z, r.depth[i]);
        } else {
            ASSERT_EQ(r.depth[i], kRasterFarDepth);
            ASSERT_EQ(r.normal_x[i], 0.0f);
            ASSERT_EQ(r.normal_z[i], 0.0f);
            ASSERT_EQ(r.position_x[i], 0.0f);
            ASSERT_EQ(r.position_y[i], 0.0f);
            ASSERT_EQ(r.position_z[i], 0.0f);
            ASSERT_EQ(r.triangle[i], -1);
            ASSERT_EQ(r.bary0[i], -1.0f);
            ASSERT_EQ(r.bary1[i], -1.0f);
            ASSERT_EQ(r.bary2[i], -1.0f);
        }
    }
    EXPECT_EQ(min_z, 1.0f);
}

TEST(RasterizeSphere, CoverageIsTheDiscWithAnAntiAliasedEdge)
{
    const RasterResult& r = sphere_result();
    double total = 0.0;
    int fractional = 0, facing = 0, inside_half = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const std::size_t i = r.index(x, y);
            const double d = std::hypot(x - kTx, y - kTy);
            const float m = r.mask[i];
            total += m;
            // A pixel square reaches √½ px from its centre.
            if (d < kScale - 0.71) ASSERT_EQ(m, 1.0f) << x << "," << y;
            if (d > kScale + 0.71) ASSERT_EQ(m, 0.0f) << x << "," << y;
            if (m > 0.0f && m < 1.0f) {
                ++fractional;
                ASSERT_NEAR(d, kScale, 0.72);
            }
            if (m > 0.0f) {
                // Never 0 where covered: a unit normal and a triangle with valid barycentrics.
                ASSERT_NEAR(std::hypot(r.normal_x[i], r.normal_y[i], r.normal_z[i]), 1.0, 1e-5);
                ASSERT_GE(r.triangle[i], 0);
                ASSERT_GE(r.bary0[i], 0.0f);
                ASSERT_GE(r.bary1[i], 0.0f);
                ASSERT_GE(r.bary2[i], 0.0f);
                ASSERT_NEAR(r.bary0[i] + r.bary1[i] + r.bary2[i], 1.0f, 1e-5f);
            }
            if (m > 0.5f) {
                ++inside_half;
                facing += r.normal_z[i] > 0.0f;
            }
        }
    const double disc = M_PI * kScale * kScale;
    EXPECT_NEAR(total, disc, 0.005 * disc);
    EXPECT_GT(fractional, 500);  // ~2π·100 silhouette pixels
    EXPECT_GE(facing, int(0.95 * inside_half));
    EXPECT_EQ(facing, inside_half);  // with min_normal_z = 0.01 every front normal has N.Z > 0
    RecordProperty("coverage_rel_error", std::to_string((total - disc) / disc));
    // Bounding box of the covered pixels: those with a sub-sample (±0.375 px from the centre,
    // 4 × 4 grid) inside the disc.
    EXPECT_EQ(r.bbox.xmin, int(std::floor(kTx - kScale - 0.375f)) + 1);
    EXPECT_EQ(r.bbox.xmax, int(std::ceil(kTx + kScale + 0.375f)) - 1);
    EXPECT_EQ(r.bbox.ymin, int(std::floor(kTy - kScale - 0.375f)) + 1);
    EXPECT_EQ(r.bbox.ymax, int(std::ceil(kTy + kScale + 0.375f)) - 1);
}

TEST(RasterizeSphere, EverySampleCountGivesTheDiscArea)
{
    const double disc = M_PI * kScale * kScale;
    for (int n : {1, 2, 3, 8}) {
        RasterOptions o = sphere_options();
        o.coverage_samples = n;
        const RasterResult r = rasterize(sphere(), sphere_camera(), o);
        double total = 0.0;
        int fractional = 0;
        for (float m : r.mask) {
            total += m;
            fractional += m > 0.0f && m < 1.0f;
        }
        EXPECT_NEAR(total, disc, 0.005 * disc) << n;
        if (n == 1) EXPECT_EQ(fractional, 0);
        if (n == 8) EXPECT_GT(fractional, 600);
    }
}

TEST(RasterizeSphere, BackFacesLoseTheDepthTestWithoutCulling)
{
    RasterOptions o = sphere_options();
    o.backface_culling = false;
    const RasterResult r = rasterize(sphere(), sphere_camera(), o);
    const RasterResult& culled = sphere_result();
    int compared = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            if (std::hypot(x - kTx, y - kTy) > 0.9 * kScale) continue;
            const std::size_t i = r.index(x, y);
            ASSERT_EQ(r.triangle[i], culled.triangle[i]);
            ASSERT_EQ(r.normal_z[i], culled.normal_z[i]);
            ASSERT_GT(r.position_z[i], 0.0f);
            ++compared;
        }
    EXPECT_GT(compared, 20000);
}

TEST(RasterizeSphere, BitIdenticalAcrossThreadCounts)
{
    auto run = [](int threads) {
        set_thread_count(threads);
        return rasterize(sphere(), sphere_camera(), sphere_options());
    };
    const RasterResult a = run(1), b = run(2), c = run(3);
    set_thread_count(0);
    for (const RasterResult* o : {&b, &c}) {
        const auto same = [](const auto& u, const auto& v) {
            return u.size() == v.size() &&
                   std::memcmp(u.data(), v.data(), u.size() * sizeof(u[0])) == 0;
        };
        EXPECT_TRUE(same(a.normal_x, o->normal_x));
        EXPECT_TRUE(same(a.normal_y, o->normal_y));
        EXPECT_TRUE(same(a.normal_z, o->normal_z));
        EXPECT_TRUE(same(a.position_z, o->position_z));
        EXPECT_TRUE(same(a.depth, o->depth));
        EXPECT_TRUE(same(a.mask, o->mask));
        EXPECT_TRUE(same(a.triangle, o->triangle));
        EXPECT_TRUE(same(a.bary0, o->bary0));
        EXPECT_TRUE(same(a.bary1, o->bary1));
        EXPECT_TRUE(same(a.bary2, o->bary2));
        EXPECT_EQ(a.bbox, o->bbox);
    }
}

TEST(RasterizeSphere, RegionOfInterestClipsWithoutChangingTheInside)
{
    const RasterResult& full = sphere_result();
    // A box around the covered pixels changes nothing.
    RasterOptions o = sphere_options();
    o.roi = full.bbox;
    RasterResult boxed;
    rasterize(boxed, sphere(), sphere_camera(), o);
    EXPECT_EQ(boxed.mask, full.mask);
    EXPECT_EQ(boxed.normal_x, full.normal_x);
    EXPECT_EQ(boxed.depth, full.depth);
    EXPECT_EQ(boxed.triangle, full.triangle);
    // The left half: identical left of the cut, outside right of it. Reusing `boxed` also checks
    // that a reused result is fully rewritten.
    o.roi = {0, 0, int(kTx), kH - 1};
    rasterize(boxed, sphere(), sphere_camera(), o);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const std::size_t i = full.index(x, y);
            if (x <= int(kTx)) {
                ASSERT_EQ(boxed.mask[i], full.mask[i]);
                ASSERT_EQ(boxed.normal_y[i], full.normal_y[i]);
                ASSERT_EQ(boxed.position_z[i], full.position_z[i]);
            } else {
                ASSERT_EQ(boxed.mask[i], 0.0f);
                ASSERT_EQ(boxed.triangle[i], -1);
                ASSERT_EQ(boxed.depth[i], kRasterFarDepth);
            }
        }
    EXPECT_EQ(boxed.bbox.xmax, int(kTx));
    // A region outside the frame leaves everything outside.
    o.roi = {kW + 10, 0, kW + 100, kH - 1};
    rasterize(boxed, sphere(), sphere_camera(), o);
    test::expect_all_outside(boxed);
}

TEST(RasterizeSphere, CropToRoiGivesTheSamePixelsInTheRegionOnly)
{
    const RasterResult& full = sphere_result();
    RasterOptions o = sphere_options();
    // A box cutting through the disc (so the crop has covered and outside pixels) and reaching
    // past the frame's right edge (the crop is clipped to the frame).
    o.roi = {60, 40, kW + 20, 200};
    o.crop_to_roi = true;
    RasterResult crop;
    rasterize(crop, sphere(), sphere_camera(), o);
    ASSERT_EQ(crop.x0, 60);
    ASSERT_EQ(crop.y0, 40);
    ASSERT_EQ(crop.width, kW - 60);
    ASSERT_EQ(crop.height, 161);
    ASSERT_EQ(crop.mask.size(), std::size_t(crop.width) * std::size_t(crop.height));
    RasterOptions ref = sphere_options();
    ref.roi = o.roi;
    const RasterResult clipped = rasterize(sphere(), sphere_camera(), ref);
    EXPECT_EQ(crop.bbox, clipped.bbox);
    EXPECT_EQ(crop.max_height, clipped.max_height);
    int covered = 0;
    for (int y = crop.y0; y < crop.y0 + crop.height; ++y)
        for (int x = crop.x0; x < crop.x0 + crop.width; ++x) {
            const std::size_t i = crop.index(x, y), j = clipped.index(x, y);
            covered += crop.mask[i] > 0.0f;
            ASSERT_EQ(crop.mask[i], clipped.mask[j]) << x << "," << y;
            ASSERT_EQ(crop.normal_x[i], clipped.normal_x[j]);
            ASSERT_EQ(crop.normal_z[i], clipped.normal_z[j]);
            ASSERT_EQ(crop.position_x[i], clipped.position_x[j]);
            ASSERT_EQ(crop.position_y[i], clipped.position_y[j]);
            ASSERT_EQ(crop.position_z[i], clipped.position_z[j]);
            ASSERT_EQ(crop.depth[i], clipped.depth[j]);
            ASSERT_EQ(crop.triangle[i], clipped.triangle[j]);
            ASSERT_EQ(crop.bary1[i], clipped.bary1[j]);
        }
    EXPECT_GT(covered, 10000);
    // P.Y counts from the bottom of the whole image, not of the crop.
    const std::size_t c = crop.index(128, 120);
    ASSERT_GT(crop.mask[c], 0.0f);
    EXPECT_EQ(crop.position_y[c], float(kH - 1 - 120));
}
