// Shading-based refinement (refine.h) on synthetic heightfields with known truth: it recovers
// geometry the fit lacks, ignores albedo edges, stays bounded, finite and integrable, and is
// deterministic across thread counts.
#include <facerelight/error.h>
#include <facerelight/parallel.h>
#include <facerelight/refine.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "refine/refine_grid.h"
#include "refine_scene.h"

using namespace facerelight;
using facerelight::test::HeightScene;
using facerelight::test::make_height_scene;

namespace {

struct Refined {
    std::vector<float> n[3], h, z;
    RefineResult result;
};

/// Refines the scene's fitted shape; `albedo` (three planes, optional) is a known albedo.
Refined run(const HeightScene& s, const RefineOptions& o = {},
            const std::vector<float>* albedo = nullptr)
{
    Refined r;
    for (int c = 0; c < 3; ++c) r.n[c] = s.ref_n[c];
    r.h = s.ref_h;
    r.z.assign(s.count(), 1e30f);
    RefineOutputs dst;
    for (int c = 0; c < 3; ++c) dst.normal[c] = r.n[c].data();
    dst.position_z = r.h.data();
    dst.depth = r.z.data();
    RefineInputs in = s.inputs();
    if (albedo)
        for (int c = 0; c < 3; ++c) in.albedo[c] = albedo[c].data();
    r.result = refine_geometry(dst, in, o);
    return r;
}

double constant_albedo(double, double, int)
{
    return 0.6;
}

double nose(double x, double y, int size)
{
    const double cx = 0.5 * (size - 1), cy = 0.5 * (size - 1) + 0.05 * size;
    const double sg = 0.05 * size, dx = x - cx, dy = y - cy;
    return 0.08 * size * std::exp(-0.5 * (dx * dx + dy * dy) / (sg * sg));
}

// Distance (px) of every pixel to the nearest pixel with mask <= 0.5, brute force.
std::vector<float> edge_distance(const HeightScene& s)
{
    std::vector<float> d(s.count(), 1e9f);
    std::vector<std::pair<int, int>> outside;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x)
            if (s.mask[std::size_t(y) * s.width + x] <= 0.5f) outside.emplace_back(x, y);
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            const std::size_t i = std::size_t(y) * s.width + x;
            if (s.mask[i] <= 0.5f) {
                d[i] = 0;
                continue;
            }
            for (const auto& [ox, oy] : outside)
                d[i] = std::min(d[i], float(std::hypot(ox - x, oy - y)));
        }
    return d;
}

double angle_deg(const std::vector<float> a[3], const std::vector<float> b[3], std::size_t i)
{
    double d = 0;
    for (int c = 0; c < 3; ++c) d += double(a[c][i]) * b[c][i];
    return std::acos(std::clamp(d, -1.0, 1.0)) * 57.29577951308232;
}

}  // namespace

TEST(RefineGeometry, RecoversANoseTheFitLacks)
{
    const int size = 160;
    // A nose 5.1 px tall (σ 8 px) that the fitted ellipsoid lacks.
    const HeightScene s =
        make_height_scene([&](double x, double y) { return 0.4 * nose(x, y, size); },
                          constant_albedo, test::test_light(), size);
    const double before = test::mean_angle(s.ref_n, s.true_n, s.mask);
    RefineOptions o;
    o.solve_size = 0;  // full resolution (the coarse grid has its own test)
    const Refined r = run(s, o);
    const double after = test::mean_angle(r.n, s.true_n, s.mask);
    EXPECT_GT(before, 1.5);  // the fit really lacks the nose
    EXPECT_LT(after, 0.9 * before) << "before " << before << "°, after " << after << "°";
    // The nose tip rises toward its true height (5.1 px; the local albedo of σ = 0.03 × face
    // size takes part of its shading) and the residual falls.
    const std::size_t tip = std::size_t(0.5 * (size - 1) + 0.05 * size) * size + (size - 1) / 2;
    EXPECT_GT(r.h[tip] - s.ref_h[tip], 0.2 * 0.4 * 0.08 * size);
    EXPECT_LT(r.result.residual_after, 0.5 * r.result.residual_before);
    EXPECT_EQ(r.result.iterations, RefineOptions{}.iterations);
    EXPECT_TRUE(r.result.warning.empty()) << r.result.warning;
}

TEST(RefineGeometry, AlbedoEdgesDoNotBecomeBumps)
{
    // The true surface IS the fitted one; the image has dark "brows" and a red "mouth".
    const int size = 160;
    auto albedo = [&](double x, double y, int c) {
        const double u = x / size, v = y / size;
        const bool brow = v > 0.33 && v < 0.37 && ((u > 0.3 && u < 0.45) || (u > 0.55 && u < 0.7));
        const bool mouth = v > 0.66 && v < 0.71 && u > 0.4 && u < 0.6;
        if (brow) return 0.15;
        if (mouth) return c == 0 ? 0.6 : 0.25;
        return 0.6;
    };
    const HeightScene s =
        make_height_scene([](double, double) { return 0.0; }, albedo, test::test_light(), size);
    const Refined r = run(s);
    EXPECT_LT(r.result.mean_normal_change_deg, 1.0);
    EXPECT_LT(r.result.max_normal_change_deg, 6.0);
    EXPECT_LT(r.result.max_change_px, 1.0);
}

TEST(RefineGeometry, AKnownAlbedoExplainsItsFeaturesAndLeavesTheNose)
{
    // A nose the fit lacks, under a darker patch of skin (stubble) that covers it, and dark brows.
    // Without the albedo the patch's edges are albedo edges and the nose's shading is partly
    // taken for albedo; given the albedo (as from a multi-light capture), the lighting comes from
    // it, its features are no bumps and the nose is recovered much better.
    const int size = 160;
    auto albedo = [&](double x, double y, int c) {
        const double u = x / size, v = y / size;
        const bool brow = v > 0.33 && v < 0.37 && ((u > 0.3 && u < 0.45) || (u > 0.55 && u < 0.7));
        const double du = u - 0.5, dv = v - 0.55;
        if (brow) return 0.15;
        if (du * du + dv * dv < 0.1 * 0.1) return c == 0 ? 0.45 : 0.35;
        return 0.6;
    };
    const HeightScene s =
        make_height_scene([&](double x, double y) { return 0.4 * nose(x, y, size); }, albedo,
                          test::test_light(), size);
    std::vector<float> known[3];
    for (int c = 0; c < 3; ++c) {
        known[c].resize(s.count());
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x)
                known[c][std::size_t(y) * size + x] = float(albedo(x, y, c));
    }
    RefineOptions o;
    o.solve_size = 0;
    const Refined unknown = run(s, o);
    const Refined r = run(s, o, known);
    const double before = test::mean_angle(s.ref_n, s.true_n, s.mask);
    const double without = test::mean_angle(unknown.n, s.true_n, s.mask);
    const double with = test::mean_angle(r.n, s.true_n, s.mask);
    EXPECT_LT(with, 0.8 * before) << "before " << before << "°, with the albedo " << with << "°";
    EXPECT_LT(with, 0.9 * without) << "without the albedo " << without << "°, with " << with << "°";
    // The brows stay flat.
    double brow_change = 0;
    for (int y = int(0.33 * size) + 1; y < int(0.37 * size); ++y)
        for (int x = int(0.3 * size) + 1; x < int(0.45 * size); ++x)
            brow_change = std::max(brow_change, angle_deg(r.n, s.ref_n, std::size_t(y) * size + x));
    EXPECT_LT(brow_change, 3.0);
    // The lighting was solved with the known albedo: on the face's normals it shades like the
    // scene's light (its coefficients need not match one by one: a hemisphere of normals cannot
    // tell the constant term from part of the z² one).
    const ShLight truth = test::test_light();
    double sum_err = 0, sum_ref = 0;
    for (std::size_t i = 0; i < s.count(); ++i) {
        if (s.mask[i] <= 0.5f) continue;
        for (int c = 0; c < 3; ++c) {
            const double a =
                r.result.light.shade(c, s.true_n[0][i], s.true_n[1][i], s.true_n[2][i]);
            const double b = truth.shade(c, s.true_n[0][i], s.true_n[1][i], s.true_n[2][i]);
            sum_err += std::abs(a - b);
            sum_ref += std::abs(b);
        }
    }
    EXPECT_LT(sum_err / sum_ref, 0.03);
    for (std::size_t i = 0; i < s.count(); ++i)
        ASSERT_TRUE(std::isfinite(r.n[0][i] + r.n[1][i] + r.n[2][i] + r.h[i]));
}

TEST(RefineGeometry, AnAlbedoKnownNowhereLeavesTheFit)
{
    // Albedo planes of zeros and NaN: no pixel carries data, so nothing moves and nothing is NaN.
    const int size = 96;
    const HeightScene s =
        make_height_scene([&](double x, double y) { return 0.4 * nose(x, y, size); },
                          constant_albedo, test::test_light(), size);
    const std::vector<float> zero(s.count(), 0.0f), nan(s.count(), std::nanf(""));
    const std::vector<float> albedo[3] = {zero, nan, zero};
    const Refined r = run(s, {}, albedo);
    EXPECT_EQ(r.result.max_change_px, 0.0f);
    for (std::size_t i = 0; i < s.count(); ++i) {  // exactly the fit, pixel for pixel
        ASSERT_EQ(r.h[i], s.ref_h[i]);
        for (int c = 0; c < 3; ++c) ASSERT_EQ(r.n[c][i], s.ref_n[c][i]);
    }
}

TEST(RefineGeometry, StaysWithinTheBound)
{
    const int size = 160;
    const HeightScene s =
        make_height_scene([&](double x, double y) { return 3.0 * nose(x, y, size); },
                          constant_albedo, test::test_light(), size);
    RefineOptions o;
    o.max_change_mm = 0.5f;
    o.fidelity = 0.0f;
    const Refined r = run(s, o);
    float worst = 0;
    for (std::size_t i = 0; i < s.count(); ++i) {
        ASSERT_TRUE(std::isfinite(r.h[i]) && std::isfinite(r.n[0][i]) && std::isfinite(r.n[1][i]) &&
                    std::isfinite(r.n[2][i]));
        worst = std::max(worst, std::abs(r.h[i] - s.ref_h[i]));
    }
    EXPECT_LE(worst, 0.5f * s.scale);
    EXPECT_GT(worst, 0.25f * s.scale);  // the shading asks for more: the bound is what stops it
    EXPECT_GT(r.result.clamped_pixels, 0u);
    EXPECT_FLOAT_EQ(r.result.max_change_mm, worst / s.scale);
}

TEST(RefineGeometry, NoSpikesAtTheMatteEdgeOrInDarkPixels)
{
    // A nose, a black cast shadow across one cheek, and bright noise near the silhouette.
    const int size = 160;
    auto albedo = [&](double x, double y, int) {
        const double u = x / size, v = y / size;
        if (u > 0.2 && u < 0.4 && v > 0.45 && v < 0.6) return 0.0;  // shadow: I = 0
        const double r = std::hypot(u - 0.5, (v - 0.5) * 0.8);
        if (r > 0.3) return 0.6 + 0.4 * std::sin(97.0 * x + 31.0 * y);  // noisy rim
        return 0.6;
    };
    const HeightScene s = make_height_scene([&](double x, double y) { return nose(x, y, size); },
                                            albedo, test::test_light(), size);
    const Refined r = run(s);
    const std::vector<float> dist = edge_distance(s);
    double edge = 0, dark = 0;
    for (std::size_t i = 0; i < s.count(); ++i) {
        if (s.mask[i] <= 0.0f) continue;
        const double a = angle_deg(r.n, s.ref_n, i);
        if (dist[i] <= 3.0f) edge = std::max(edge, a);
        if (s.rgb[0][i] < 0.03f) dark = std::max(dark, a);
    }
    EXPECT_LT(edge, 30.0);
    EXPECT_LT(edge, 5.0);  // in fact the band holds the edge to the fit
    EXPECT_LT(dark, 10.0);
    EXPECT_NEAR(r.result.edge_normal_change_deg, edge, 1.0);
    EXPECT_NEAR(r.result.dark_normal_change_deg, dark, 0.5);
}

TEST(RefineGeometry, DeepShadowOverHalfTheFaceIsLeftToTheFit)
{
    // The left half of the face is in black shadow (I = 0): no data there, so the change must
    // come from the smoothness term alone and stay small and finite; the lit half still refines.
    const int size = 160;
    auto albedo = [&](double x, double, int) { return x < 0.45 * size ? 0.0 : 0.6; };
    const HeightScene s =
        make_height_scene([&](double x, double y) { return 0.4 * nose(x, y, size); }, albedo,
                          test::test_light(), size);
    const Refined r = run(s);
    EXPECT_TRUE(r.result.warning.empty()) << r.result.warning;
    double dark = 0;
    for (std::size_t i = 0; i < s.count(); ++i) {
        if (s.mask[i] <= 0.0f) continue;
        ASSERT_TRUE(std::isfinite(r.h[i]) && std::isfinite(r.n[0][i]) && std::isfinite(r.n[2][i]));
        const double x = double(i % std::size_t(size));
        if (x < 0.4 * size) dark = std::max(dark, angle_deg(r.n, s.ref_n, i));
    }
    EXPECT_LT(dark, 5.0);
    // Dark pixels next to the shadow's edge (which cuts the nose) follow the lit side's change.
    EXPECT_LT(r.result.dark_normal_change_deg, 10.0);
    EXPECT_LE(r.result.max_change_mm, RefineOptions{}.max_change_mm);
}

TEST(RefineGeometry, GrazingSilhouetteStaysFiniteFacingAndHeld)
{
    // The matte reaches normals ~81° from the viewer (a turned face's far cheek): there the
    // shading changes fastest with the slope and the data are least reliable.
    const int size = 160;
    const HeightScene s =
        make_height_scene([&](double x, double y) { return 0.4 * nose(x, y, size); },
                          constant_albedo, test::test_light(), size, 0.98);
    double min_nz = 1;
    for (std::size_t i = 0; i < s.count(); ++i)
        if (s.mask[i] > 0) min_nz = std::min(min_nz, double(s.ref_n[2][i]));
    ASSERT_LT(min_nz, 0.2);  // the scene really is grazing
    const Refined r = run(s);
    const std::vector<float> dist = edge_distance(s);
    double edge = 0, worst_len = 0, worst_nz = 1;
    for (std::size_t i = 0; i < s.count(); ++i) {
        if (s.mask[i] <= 0.0f) continue;
        ASSERT_TRUE(std::isfinite(r.h[i]) && std::isfinite(r.z[i]));
        const double len = std::sqrt(double(r.n[0][i]) * r.n[0][i] + double(r.n[1][i]) * r.n[1][i] +
                                     double(r.n[2][i]) * r.n[2][i]);
        worst_len = std::max(worst_len, std::abs(len - 1.0));
        worst_nz = std::min(worst_nz, double(r.n[2][i]));
        if (dist[i] <= 3.0f) edge = std::max(edge, angle_deg(r.n, s.ref_n, i));
    }
    EXPECT_LT(worst_len, 1e-5);
    EXPECT_GT(worst_nz, 0.0);  // still facing the camera (aovcheck's "facing")
    EXPECT_LT(edge, 30.0);
    EXPECT_LE(r.result.max_change_mm, RefineOptions{}.max_change_mm);
    EXPECT_LT(test::mean_angle(r.n, s.true_n, s.mask), test::mean_angle(s.ref_n, s.true_n, s.mask));
}

TEST(RefineGeometry, NormalsAreTheSlopesOfTheRefinedDepth)
{
    const int size = 160;
    const HeightScene s = make_height_scene([&](double x, double y) { return nose(x, y, size); },
                                            constant_albedo, test::test_light(), size);
    const Refined r = run(s);
    // slope(N') − slope(N) must equal the finite-difference slope of ΔP.Z (image y down).
    double sum = 0, worst = 0;
    std::size_t n = 0;
    double max_h = -1e30;
    for (std::size_t i = 0; i < s.count(); ++i)
        if (s.mask[i] > 0) max_h = std::max(max_h, double(r.h[i]));
    for (int y = 20; y < size - 20; ++y)
        for (int x = 20; x < size - 20; ++x) {
            const std::size_t i = std::size_t(y) * size + x;
            if (s.mask[i] < 1 || s.mask[i - 1] < 1 || s.mask[i + 1] < 1 || s.mask[i - size] < 1 ||
                s.mask[i + size] < 1)
                continue;
            auto dh = [&](std::size_t j) { return double(r.h[j]) - s.ref_h[j]; };
            const double fx = 0.5 * (dh(i + 1) - dh(i - 1));
            const double fy = 0.5 * (dh(i + size) - dh(i - size));
            const double px = -r.n[0][i] / r.n[2][i] + s.ref_n[0][i] / s.ref_n[2][i];
            const double py = r.n[1][i] / r.n[2][i] - s.ref_n[1][i] / s.ref_n[2][i];
            const double e = std::max(std::abs(px - fx), std::abs(py - fy));
            sum += e;
            worst = std::max(worst, e);
            ++n;
            EXPECT_FLOAT_EQ(r.z[i], float(max_h + 1.0 - r.h[i]));
        }
    ASSERT_GT(n, 1000u);
    EXPECT_LT(sum / double(n), 0.003);
    EXPECT_LT(worst, 0.03);
}

TEST(RefineGeometry, BitIdenticalAcrossThreadCounts)
{
    const int size = 160;
    const HeightScene s = make_height_scene([&](double x, double y) { return nose(x, y, size); },
                                            constant_albedo, test::test_light(), size);
    const int saved = thread_count();
    set_thread_count(1);
    const Refined a = run(s);
    set_thread_count(2);
    const Refined b = run(s);
    set_thread_count(3);
    const Refined c = run(s);
    set_thread_count(saved);
    for (const Refined* x : {&b, &c}) {
        for (int k = 0; k < 3; ++k)
            EXPECT_EQ(std::memcmp(a.n[k].data(), x->n[k].data(), a.n[k].size() * 4), 0);
        EXPECT_EQ(std::memcmp(a.h.data(), x->h.data(), a.h.size() * 4), 0);
        EXPECT_EQ(std::memcmp(a.z.data(), x->z.data(), a.z.size() * 4), 0);
        EXPECT_EQ(a.result.light, x->result.light);
    }
}

TEST(RefineGeometry, CoarseSolveGridStillRecoversTheNose)
{
    const int size = 320;
    const HeightScene s =
        make_height_scene([&](double x, double y) { return 0.4 * nose(x, y, size); },
                          constant_albedo, test::test_light(), size);
    RefineOptions o;
    o.solve_size = 80;
    const Refined r = run(s, o);
    EXPECT_EQ(r.result.grid_step, 3);  // a 0.72·320 = 231 px wide, 282 px tall face / 80
    const double before = test::mean_angle(s.ref_n, s.true_n, s.mask);
    const double after = test::mean_angle(r.n, s.true_n, s.mask);
    EXPECT_LT(after, 0.9 * before) << "before " << before << "°, after " << after << "°";
}

TEST(RefineGeometry, TinyFaceIsLeftAsFitted)
{
    const HeightScene s = make_height_scene([&](double x, double y) { return nose(x, y, 12); },
                                            constant_albedo, test::test_light(), 12);
    const Refined r = run(s);
    EXPECT_FALSE(r.result.warning.empty());
    for (std::size_t i = 0; i < s.count(); ++i) {
        EXPECT_EQ(r.h[i], s.ref_h[i]);
        EXPECT_EQ(r.n[2][i], s.ref_n[2][i]);
    }
}

TEST(RefineGeometry, RejectsBadInputsAndOptions)
{
    const HeightScene s = make_height_scene([](double, double) { return 0.0; }, constant_albedo,
                                            test::test_light(), 64);
    RefineOutputs dst;
    RefineInputs in = s.inputs();
    in.scale = 0;
    EXPECT_THROW(refine_geometry(dst, in), Error);
    in = s.inputs();
    in.position_z = nullptr;
    EXPECT_THROW(refine_geometry(dst, in), Error);
    RefineOptions o;
    o.albedo_sigma = 0;
    EXPECT_THROW(refine_geometry(dst, s.inputs(), o), Error);
    o = {};
    o.depth_steps = 0;
    EXPECT_THROW(refine_geometry(dst, s.inputs(), o), Error);
    in = s.inputs();
    in.albedo[0] = s.rgb[0].data();  // a known albedo is all three planes or none
    EXPECT_THROW(refine_geometry(dst, in), Error);
}

TEST(RefineGrid, CatmullRomInterpolatesWithExactDerivatives)
{
    // A quadratic in (u, v) on a 6 × 5 corner grid: Catmull–Rom reproduces it exactly in the
    // interior (it is exact for quadratics), derivatives included.
    const int cw = 6, ch = 5;
    std::vector<double> f(std::size_t(cw * ch));
    auto q = [](double u, double v) { return 0.5 * u * u - 0.25 * u * v + 2 * v + 1; };
    for (int y = 0; y < ch; ++y)
        for (int x = 0; x < cw; ++x) f[std::size_t(y * cw + x)] = q(x, y);
    const refine_detail::Sample s = refine_detail::catmull_rom(f, cw, ch, 2.3, 1.6);
    EXPECT_NEAR(s.value, q(2.3, 1.6), 1e-12);
    EXPECT_NEAR(s.du, 2.3 - 0.25 * 1.6, 1e-12);
    EXPECT_NEAR(s.dv, -0.25 * 2.3 + 2, 1e-12);
}

TEST(RefineGrid, ChamferDistanceIsCloseToEuclidean)
{
    const int w = 41, h = 41;
    std::vector<std::uint8_t> inside(std::size_t(w * h), 1);
    inside[std::size_t(20 * w + 20)] = 0;
    const std::vector<float> d = refine_detail::distance_to_outside(inside, w, h);
    EXPECT_EQ(d[std::size_t(20 * w + 20)], 0.0f);
    EXPECT_NEAR(d[std::size_t(20 * w + 27)], 7.0f, 1e-5f);
    EXPECT_NEAR(d[std::size_t(26 * w + 26)], std::hypot(6.0, 6.0), 0.08 * std::hypot(6.0, 6.0));
    EXPECT_EQ(d[0], 1.0f);  // the image border counts as outside
}
