// Algorithm 1 of the thesis (AlbedoMethod::Thesis) against an independent re-implementation of
// its appendix code (dense QR on the pixels × 9 matrix, as the appendix does) and against values
// computed by hand at specific pixels.
#include <facerelight/albedo.h>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "synthetic_scene.h"

#include <cmath>

using namespace facerelight;
using facerelight::test::make_scene;
using facerelight::test::Outputs;
using facerelight::test::Scene;
using facerelight::test::SceneOptions;

namespace {

AlbedoOptions thesis_options(int iterations)
{
    AlbedoOptions o;
    o.method = AlbedoMethod::Thesis;
    o.iterations = iterations;
    return o;
}

Eigen::Matrix<double, 9, 1> basis_at(const Scene& s, std::size_t i)
{
    Eigen::Matrix<double, 9, 1> b;
    sh_basis<double>(s.nx[i], s.ny[i], s.nz[i], b.data());
    return b;
}

// The appendix loop, written independently: dense pixels×9 ColPivHouseholderQR solves.
struct Reference {
    Eigen::VectorXd albedo;  // over face pixels
    Eigen::Matrix<double, 9, 1> light;
};

Reference appendix_reference(const Scene& s, const std::vector<float>& image, int iterations,
                             double e)
{
    std::vector<std::size_t> face;
    for (std::size_t i = 0; i < s.count(); ++i)
        if (s.mask[i] > 0.5f) face.push_back(i);
    const Eigen::Index p = Eigen::Index(face.size());
    Eigen::MatrixXd B(p, 9);
    Eigen::VectorXd I(p);
    for (Eigen::Index k = 0; k < p; ++k) {
        B.row(k) = basis_at(s, face[std::size_t(k)]).transpose();
        I(k) = image[face[std::size_t(k)]];
    }
    Eigen::VectorXd rho = Eigen::VectorXd::Constant(p, I.mean());
    auto solve = [&]() -> Eigen::VectorXd {
        const Eigen::MatrixXd A = rho.asDiagonal() * B;
        return A.colPivHouseholderQr().solve(I);
    };
    auto update = [&](const Eigen::VectorXd& L) {
        const Eigen::VectorXd s_hat = B * L;
        for (Eigen::Index k = 0; k < p; ++k) {
            const double a = s_hat(k) > 1e-6 ? std::clamp(I(k) / s_hat(k), 0.0, 1.0) : 0.0;
            const double alpha = 1.0 - (a - e) / (1.0 - e);
            rho(k) = a > e ? alpha * a + (1.0 - alpha) * rho(k) : a;
        }
    };
    Eigen::VectorXd L = solve();
    for (int it = 0; it < iterations; ++it) {
        update(L);
        L = solve();
    }
    update(L);
    return {rho, L};
}

}  // namespace

TEST(AlbedoThesis, UniformAlbedoUnderSh9LightGivesTheThesisScale)
{
    // The model is exact (shading = SH-9 of the light): L0 reproduces the image, ρ̂ = ρ0 < e, and
    // nothing changes after. Scale (albedo.h): albedo = mean intensity, mean shading = 1.
    SceneOptions so;
    so.size = 64;
    so.sh9 = true;
    so.base_albedo = 0.5f;
    const Scene s = make_scene(so);
    Outputs out(s.count());
    const AlbedoResult r = estimate_albedo(out.dst, test::inputs_of(s, s.image), thesis_options(2));
    double mean_i = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < s.count(); ++i)
        if (s.mask[i] > 0.5f) {
            mean_i += s.image[i];
            ++n;
        }
    mean_i /= double(n);
    double mean_s = 0;
    for (std::size_t i = 0; i < s.count(); ++i) {
        if (s.mask[i] <= 0.5f) {
            EXPECT_EQ(out.albedo[0][i], 0.0f);
            EXPECT_EQ(out.shading[0][i], 0.0f);
            continue;
        }
        ASSERT_NEAR(out.albedo[0][i], mean_i, 1e-4) << i;
        ASSERT_NEAR(out.shading[0][i], s.image[i] / mean_i, 1e-4) << i;
        mean_s += out.shading[0][i];
    }
    EXPECT_NEAR(mean_s / double(n), 1.0, 1e-5);
    // The light is the true light (directional + ambient) scaled by ρ_true / ρ0.
    ShLight truth = sh_directional(so.light.normalized());
    truth.at(0, 0) += so.ambient / kShK0;
    const double k = so.base_albedo / mean_i;
    for (int t = 0; t < 9; ++t) EXPECT_NEAR(r.light.at(0, t), k * truth.at(0, t), 1e-4) << t;
    EXPECT_FALSE(r.fallback_used);
    EXPECT_TRUE(r.warning.empty()) << r.warning;
    EXPECT_EQ(r.iterations, 2);
    EXPECT_GT(r.worst_condition, 1.0);
    EXPECT_LT(r.worst_condition, 1e4);  // a full hemisphere of normals is well-posed
}

TEST(AlbedoThesis, MatchesTheAppendixLoopWithDenseQr)
{
    // Patches and a bright image make the clamp and the α blend act on many pixels.
    SceneOptions so;
    so.size = 48;
    so.patches = true;
    so.ambient = 0.05f;
    const Scene s = make_scene(so);
    std::vector<float> image = s.image;
    for (float& v : image) v *= 3.0f;
    for (int iterations : {0, 1, 2, 3}) {
        Outputs out(s.count());
        const AlbedoResult r =
            estimate_albedo(out.dst, test::inputs_of(s, image), thesis_options(iterations));
        const Reference ref = appendix_reference(s, image, iterations, 0.75);
        std::size_t k = 0, blended = 0;
        for (std::size_t i = 0; i < s.count(); ++i) {
            if (s.mask[i] <= 0.5f) continue;
            ASSERT_NEAR(out.albedo[0][i], ref.albedo(Eigen::Index(k)), 2e-5)
                << "iterations " << iterations << " pixel " << i;
            if (ref.albedo(Eigen::Index(k)) > 0.75) ++blended;
            ++k;
        }
        EXPECT_GT(blended, 20u);
        for (int t = 0; t < 9; ++t)
            EXPECT_NEAR(r.light.at(0, t), ref.light(t), 1e-4 * (1.0 + std::abs(ref.light(t))));
    }
}

TEST(AlbedoThesis, ClampAndBlendAtSpecificPixels)
{
    // iterations = 0: L0 = argmin ‖I − ρ0·B·L‖², then one albedo update against L0. Pixel values
    // are set so that I / s falls in each branch of the update.
    SceneOptions so;
    so.size = 48;
    so.ambient = 0.0f;
    const Scene s = make_scene(so);
    std::vector<float> image = s.image;
    // Three pixels of the lit side made brighter than the fitted shading (ratio > 1) and two
    // made 0.85 and 0.92 of it (the α blend), using the shading of a first fit.
    const std::size_t bright[] = {std::size_t(16 * 48 + 16), std::size_t(18 * 48 + 14),
                                  std::size_t(20 * 48 + 18)};
    const std::size_t medium[] = {std::size_t(24 * 48 + 12), std::size_t(14 * 48 + 22)};
    {
        Outputs first(s.count());
        estimate_albedo(first.dst, test::inputs_of(s, image), thesis_options(0));
        for (std::size_t i : bright) image[i] = 1.3f * first.shading[0][i];
        image[medium[0]] = 0.85f * first.shading[0][medium[0]];
        image[medium[1]] = 0.92f * first.shading[0][medium[1]];
    }

    Outputs out(s.count());
    const AlbedoResult r = estimate_albedo(out.dst, test::inputs_of(s, image), thesis_options(0));
    double rho0 = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < s.count(); ++i)
        if (s.mask[i] > 0.5f) {
            rho0 += image[i];
            ++n;
        }
    rho0 /= double(n);
    auto shading = [&](std::size_t i) {
        double sh = 0;
        const auto b = basis_at(s, i);
        for (int t = 0; t < 9; ++t) sh += b(t) * r.light.at(0, t);
        return sh;
    };
    // L0 itself: the dense least-squares solution of (ρ0·B) L = I.
    const Reference ref = appendix_reference(s, image, 0, 0.75);
    for (int t = 0; t < 9; ++t) EXPECT_NEAR(r.light.at(0, t), ref.light(t), 1e-4);

    int seen_above_one = 0, seen_blend = 0, seen_plain = 0, seen_dark = 0;
    for (std::size_t i = 0; i < s.count(); ++i) {
        if (s.mask[i] <= 0.5f) continue;
        const double sh = shading(i);
        EXPECT_NEAR(out.shading[0][i], sh, 1e-5);
        const double ratio = sh > 1e-6 ? image[i] / sh : -1.0;
        double expected;
        if (sh <= 1e-6) {
            expected = 0.0;  // guarded division: a non-positive shading gives ρ̂ = 0
            ++seen_dark;
        } else if (ratio >= 1.0) {
            expected = rho0;  // ρ̂ = 1 → α = 0 → ρ = ρ_prev = ρ0
            ++seen_above_one;
        } else if (ratio >= 0.75) {
            const double alpha = 1.0 - (ratio - 0.75) / 0.25;
            expected = alpha * ratio + (1.0 - alpha) * rho0;
            ++seen_blend;
        } else {
            expected = std::max(ratio, 0.0);
            ++seen_plain;
        }
        ASSERT_NEAR(out.albedo[0][i], expected, 2e-5) << "pixel " << i << " ratio " << ratio;
    }
    for (std::size_t i : bright) EXPECT_GE(image[i] / shading(i), 1.0) << i;
    for (std::size_t i : medium) {
        const double ratio = image[i] / shading(i);
        EXPECT_GE(ratio, 0.75) << i;
        EXPECT_LT(ratio, 1.0) << i;
    }
    EXPECT_GE(seen_above_one, 3);
    EXPECT_GE(seen_blend, 2);
    EXPECT_GT(seen_plain, 100);
    EXPECT_GT(seen_dark, 0);  // SH-9 of a clamped cosine rings below 0 on the unlit side
    // A worked example: ratio 0.9 blends as 0.4·0.9 + 0.6·ρ0.
    EXPECT_NEAR(1.0 - (0.9 - 0.75) / 0.25, 0.4, 1e-12);
}

TEST(AlbedoThesis, AlbedoStaysInUnitRangeAndShadingIsBL)
{
    SceneOptions so;
    so.size = 64;
    so.patches = true;
    so.cast_shadow = true;
    so.specular = true;
    const Scene s = make_scene(so);
    Outputs out(s.count());
    const AlbedoResult r = estimate_albedo(out.dst, test::inputs_of(s, s.image), thesis_options(2));
    for (std::size_t i = 0; i < s.count(); ++i) {
        EXPECT_GE(out.albedo[0][i], 0.0f);
        EXPECT_LE(out.albedo[0][i], 1.0f);
        if (s.mask[i] > 0.5f) {
            EXPECT_NEAR(out.shading[1][i], r.light.shade(1, s.nx[i], s.ny[i], s.nz[i]), 1e-5);
        }
    }
    // Grey input: the three channels are identical.
    for (int t = 0; t < 9; ++t) {
        EXPECT_EQ(r.light.at(0, t), r.light.at(1, t));
        EXPECT_EQ(r.light.at(0, t), r.light.at(2, t));
    }
}
