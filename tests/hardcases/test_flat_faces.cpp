// Family: faces that carry no shading information — all black, all white, saturated, a single
// colour, one channel only. The real stages run on lfpw_image_0001's landmarks and geometry with
// the photo replaced: the light cannot be estimated from a constant image (or from nothing), and
// the decomposition must say so (warning, fallback) and still write finite, bounded layers.
#include "hardcase_util.h"

#include "test_data.h"

#include <facerelight/aov.h>
#include <facerelight/lighting.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace facerelight;
using namespace facerelight::hardcase;

namespace {

struct Flat {
    const char* name;
    float rgb[3];
};

void check_relight(const Image& aov)
{
    for (RelightMode mode : {RelightMode::Albedo, RelightMode::Ratio}) {
        RelightOptions ro;
        ro.mode = mode;
        ro.match_exposure = true;
        const Image relit = relight_twice(aov, find_style("rembrandt").scene, ro);
        for (const char* c : {"R", "G", "B"}) {
            EXPECT_TRUE(channel_within(relit, c, 0.0f, 1e4f));
        }
    }
}

}  // namespace

TEST(FlatFaces, ConstantImagesGiveBoundedLayersAndSayWhy)
{
    FR_REQUIRE_SHARED(pts, "data/faces/lfpw_image_0001.pts");
    FR_REQUIRE_SHARED(model, "models/sfm/sfm_shape_3448.bin");
    const Flat cases[] = {
        {"all-black", {0.0f, 0.0f, 0.0f}},
        {"all-white", {1.0f, 1.0f, 1.0f}},
        {"single-colour", {0.6f, 0.25f, 0.1f}},
        {"red-only", {0.5f, 0.0f, 0.0f}},
    };
    for (const Flat& f : cases) {
        SCOPED_TRACE(f.name);
        const Image photo = make_photo(412, 600, [&](int, int, float* rgb) {
            for (int c = 0; c < 3; ++c) rgb[c] = f.rgb[c];
        });
        for (AlbedoMethod m : {AlbedoMethod::Robust, AlbedoMethod::Thesis}) {
            SCOPED_TRACE(albedo_method_name(m));
            DecomposeOptions o;
            o.landmarks_file = pts;
            o.albedo.method = m;
            const Image aov = decompose_twice(shared_decomposer(), photo, o);
            EXPECT_TRUE(channel_within(aov, "confidence.Y", 0.0f, 1.0f));
            EXPECT_GE(*aov.metadata().get_float("facerelight:shCondition"), 1.0f);
            const float* mask = aov.find("mask.A")->data();
            for (int c = 0; c < 3; ++c) {
                const std::string ch = std::string("albedo.") + "RGB"[c];
                EXPECT_TRUE(
                    channel_within(aov, ch, 0.0f, m == AlbedoMethod::Thesis ? 1.0f : 10.0f));
                if (f.rgb[c] == 0.0f) {
                    // No light can be seen in a black channel: albedo 0, a warning, no NaN.
                    EXPECT_EQ(masked_mean(aov, ch, mask), 0.0) << ch;
                    EXPECT_NE(fit_albedo_field(aov, "warning").find("no light found"),
                              std::string::npos)
                        << fit_albedo_json(aov);
                }
            }
            // Black and white faces are outside the model everywhere (near-black, saturated):
            // their confidence is 0.
            if (f.rgb[0] == f.rgb[1] && (f.rgb[0] == 0.0f || f.rgb[0] == 1.0f)) {
                EXPECT_EQ(masked_mean(aov, "confidence.Y", mask), 0.0);
            }
            if (m == AlbedoMethod::Robust && f.rgb[0] == 1.0f) {
                EXPECT_EQ(fit_albedo_field(aov, "fallback"), "true") << fit_albedo_json(aov);
            }
            check_relight(aov);
        }
    }
}

TEST(FlatFaces, SaturatedPhotoKeepsItsLightAndFlagsTheClippedPixels)
{
    FR_REQUIRE_SHARED(photo_path, "data/faces/lfpw_image_0001.png");
    FR_REQUIRE_SHARED(pts, "data/faces/lfpw_image_0001.pts");
    FR_REQUIRE_SHARED(model, "models/sfm/sfm_shape_3448.bin");
    const Image photo = load_photo(photo_path);
    // Over-exposed by 3 stops and clipped at 1, as a camera would.
    const Image hot = make_photo(photo.width(), photo.height(), [&](int x, int y, float* rgb) {
        const std::size_t i = std::size_t(y) * std::size_t(photo.width()) + std::size_t(x);
        rgb[0] = std::min(1.0f, 8.0f * photo.find("R")->data()[i]);
        rgb[1] = std::min(1.0f, 8.0f * photo.find("G")->data()[i]);
        rgb[2] = std::min(1.0f, 8.0f * photo.find("B")->data()[i]);
    });
    DecomposeOptions o;
    o.landmarks_file = pts;
    const Image aov = decompose_twice(shared_decomposer(), hot, o);
    const float* mask = aov.find("mask.A")->data();
    const float* conf = aov.find("confidence.Y")->data();
    const float* r = hot.find("R")->data();
    std::size_t clipped = 0;
    for (std::size_t i = 0; i < aov.pixel_count(); ++i)
        if (mask[i] > 0.0f && r[i] >= 0.98f) {
            ASSERT_EQ(conf[i], 0.0f) << i;  // saturated pixels carry no confidence
            ++clipped;
        }
    EXPECT_GT(clipped, 1000u);
    EXPECT_TRUE(channel_within(aov, "albedo.R", 0.0f, 10.0f));
    EXPECT_TRUE(channel_within(aov, "shading.R", -10.0f, 10.0f));
    check_relight(aov);
}
