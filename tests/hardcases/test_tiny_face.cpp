// Family: a face a few dozen pixels across. The real stages (fit, rasterise, lighting + albedo)
// on lfpw_image_0001 reduced until the face spans ~32 px, and then ~10 px — where the face has
// fewer pixels than the solve wants for 9 terms (min_solve_pixels = 64), so the lighting must
// drop to a lower order with a warning instead of fitting noise, and still give finite layers.
#include "hardcase_util.h"

#include "test_data.h"

#include <facerelight/aov.h>
#include <facerelight/image_io.h>
#include <facerelight/lighting.h>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

using namespace facerelight;
using namespace facerelight::hardcase;

namespace {

// Box average by an integer factor (working-space linear values: averaging is correct).
Image reduce(const Image& photo, int f)
{
    const int w = photo.width() / f, h = photo.height() / f;
    return make_photo(w, h, [&](int x, int y, float* rgb) {
        static const char* const names[3] = {"R", "G", "B"};
        for (int c = 0; c < 3; ++c) {
            const float* p = photo.find("", names[c])->data();
            double s = 0.0;
            for (int j = 0; j < f; ++j)
                for (int i = 0; i < f; ++i)
                    s += p[std::size_t(y * f + j) * std::size_t(photo.width()) +
                           std::size_t(x * f + i)];
            rgb[c] = float(s / double(f * f));
        }
    });
}

struct TinyFace {
    Image photo;
    std::string pts;
    float face_width = 0;  // landmark extent in x, px
};

TinyFace tiny_face(const std::string& photo_path, const std::string& pts_path, int f)
{
    TinyFace t;
    t.photo = reduce(load_photo(photo_path), f);
    Landmarks lm = read_pts(pts_path, 1);
    float x0 = 1e9f, x1 = -1e9f;
    for (auto& p : lm) {
        p = (p + Eigen::Vector2f::Constant(0.5f)) / float(f) - Eigen::Vector2f::Constant(0.5f);
        x0 = std::min(x0, p.x());
        x1 = std::max(x1, p.x());
    }
    t.face_width = x1 - x0;
    t.pts = test::scratch_dir() + "/tiny_" + std::to_string(f) + ".pts";
    write_pts(t.pts, lm, 1);
    return t;
}

}  // namespace

TEST(TinyFace, ThirtyTwoPixelsAcrossDecomposesAndRelights)
{
    FR_REQUIRE_SHARED(photo, "data/faces/lfpw_image_0001.png");
    FR_REQUIRE_SHARED(pts, "data/faces/lfpw_image_0001.pts");
    FR_REQUIRE_SHARED(model, "models/sfm/sfm_shape_3448.bin");
    const TinyFace t = tiny_face(photo, pts, 6);
    EXPECT_GT(t.face_width, 25.0f);
    EXPECT_LT(t.face_width, 40.0f);
    for (AlbedoMethod m : {AlbedoMethod::Robust, AlbedoMethod::Thesis}) {
        DecomposeOptions o;
        o.landmarks_file = t.pts;
        o.albedo.method = m;
        const Image aov = decompose_twice(shared_decomposer(), t.photo, o);
        EXPECT_TRUE(channel_within(aov, "mask.A", 0.0f, 1.0f));
        EXPECT_TRUE(channel_within(aov, "confidence.Y", 0.0f, 1.0f));
        EXPECT_TRUE(
            channel_within(aov, "albedo.R", 0.0f, m == AlbedoMethod::Thesis ? 1.0f : 50.0f));
        const auto cond = aov.metadata().get_float("facerelight:shCondition");
        ASSERT_TRUE(cond.has_value());
        EXPECT_GE(*cond, 1.0f);
        // Hundreds of face pixels: enough for order 2 unless the normal matrix is ill-posed, and
        // then the fallback says so.
        const std::string fallback = fit_albedo_field(aov, "fallback");
        if (fallback == "true") {
            EXPECT_FALSE(fit_albedo_field(aov, "warning").empty());
        }
        const Image relit = relight_twice(aov, find_style("loop").scene, RelightOptions{});
        EXPECT_TRUE(channel_within(relit, "R", 0.0f, 1e4f));
    }
}

TEST(TinyFace, TenPixelsAcrossFallsBackToALowerOrderWithAWarning)
{
    FR_REQUIRE_SHARED(photo, "data/faces/lfpw_image_0001.png");
    FR_REQUIRE_SHARED(pts, "data/faces/lfpw_image_0001.pts");
    FR_REQUIRE_SHARED(model, "models/sfm/sfm_shape_3448.bin");
    const TinyFace t = tiny_face(photo, pts, 20);
    EXPECT_LT(t.face_width, 12.0f);
    DecomposeOptions o;
    o.landmarks_file = t.pts;
    o.albedo.method = AlbedoMethod::Thesis;  // stride 1: every face pixel is one equation
    const Image aov = decompose_twice(shared_decomposer(), t.photo, o);
    const nlohmann::json a = nlohmann::json::parse(fit_albedo_json(aov));
    ASSERT_TRUE(a.contains("face_pixels"));
    const int face_pixels = a["face_pixels"].get<int>();
    EXPECT_LT(face_pixels, o.albedo.min_solve_pixels) << a.dump();
    EXPECT_GT(face_pixels, 0);
    EXPECT_TRUE(a["fallback"].get<bool>()) << a.dump();
    EXPECT_NE(a["warning"].get<std::string>().find("usable pixels"), std::string::npos) << a.dump();
    for (int order : a["order_used"]) {
        EXPECT_LT(order, 2) << a.dump();
    }
    // With order ≤ 1 the stored band-2 coefficients are 0 (DESIGN §4).
    const ShLight sh = aov::get_sh(aov, 1);
    for (int c = 0; c < 3; ++c)
        for (int k = 4; k < 9; ++k) {
            EXPECT_EQ(sh.at(c, k), 0.0f) << c << " " << k;
        }
    EXPECT_TRUE(channel_within(aov, "albedo.G", 0.0f, 1.0f));
    EXPECT_TRUE(channel_within(aov, "confidence.Y", 0.0f, 1.0f));
    const Image relit = relight_twice(aov, find_style("rembrandt").scene, RelightOptions{});
    EXPECT_TRUE(channel_within(relit, "G", 0.0f, 1e4f));
}
