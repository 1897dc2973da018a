// Family: a face in deep cast shadow. Half the face (the subject's left of the nose, image right)
// is darkened 50× as if a flag blocked the key light: I = ρ·s no longer holds there, so those
// pixels must leave the lighting solve (robust weights) and get a low confidence, while the lit
// half keeps the albedo it has without the shadow.
#include "hardcase_util.h"

#include "test_data.h"

#include <facerelight/lighting.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

using namespace facerelight;
using namespace facerelight::hardcase;

namespace {

double median(std::vector<double> v)
{
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
}

}  // namespace

TEST(CastShadow, ShadowedHalfLosesConfidenceLitHalfKeepsItsAlbedo)
{
    FR_REQUIRE_SHARED(photo_path, "data/faces/lfpw_image_0001.png");
    FR_REQUIRE_SHARED(pts, "data/faces/lfpw_image_0001.pts");
    FR_REQUIRE_SHARED(model, "models/sfm/sfm_shape_3448.bin");
    const Image photo = load_photo(photo_path);
    const Landmarks lm = read_pts(pts, 1);
    const float nose_x = lm[30].x();  // iBUG 31, the nose tip
    const int w = photo.width();
    const Image shadowed = make_photo(w, photo.height(), [&](int x, int y, float* rgb) {
        const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
        const float k = float(x) > nose_x + 4.0f ? 0.02f : 1.0f;
        rgb[0] = k * photo.find("R")->data()[i];
        rgb[1] = k * photo.find("G")->data()[i];
        rgb[2] = k * photo.find("B")->data()[i];
    });
    DecomposeOptions o;
    o.landmarks_file = pts;
    const Image clean = decompose_twice(shared_decomposer(), photo, o);
    const Image aov = decompose_twice(shared_decomposer(), shadowed, o);

    const float* mask = aov.find("mask.A")->data();
    const float* conf = aov.find("confidence.Y")->data();
    const float* a_shadow = aov.find("albedo.G")->data();
    const float* a_clean = clean.find("albedo.G")->data();
    double conf_lit = 0, conf_dark = 0, n_lit = 0, n_dark = 0;
    std::vector<double> ratio;
    for (std::size_t i = 0; i < aov.pixel_count(); ++i) {
        if (!(mask[i] > 0.99f)) continue;
        const float x = float(i % std::size_t(w));
        if (x > nose_x + 8.0f) {
            conf_dark += conf[i];
            ++n_dark;
        } else if (x < nose_x - 8.0f) {
            conf_lit += conf[i];
            ++n_lit;
            if (a_clean[i] > 0.02f) ratio.push_back(double(a_shadow[i]) / double(a_clean[i]));
        }
    }
    ASSERT_GT(n_dark, 1000);
    ASSERT_GT(n_lit, 1000);
    conf_lit /= n_lit;
    conf_dark /= n_dark;
    EXPECT_LT(conf_dark, 0.5 * conf_lit) << "lit " << conf_lit << ", shadow " << conf_dark;
    // The albedo of the lit half moves by less than 35 % (the light's scale is set by the whole
    // face's mean shading, which the shadow lowers).
    const double m = median(ratio);
    EXPECT_GT(m, 0.65) << m;
    EXPECT_LT(m, 1.5) << m;
    EXPECT_TRUE(channel_within(aov, "albedo.R", 0.0f, 20.0f));
    EXPECT_TRUE(channel_within(aov, "confidence.Y", 0.0f, 1.0f));

    RelightOptions ro;
    ro.mode = RelightMode::Ratio;
    const Image relit = relight_twice(aov, find_style("butterfly").scene, ro);
    for (const char* c : {"R", "G", "B"}) {
        EXPECT_TRUE(channel_within(relit, c, 0.0f, 1e4f));
    }
}
