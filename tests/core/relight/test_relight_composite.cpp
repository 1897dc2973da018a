// Compositing (no halo, untouched pixels bit-identical), strength, the guarded ratio mode, and
// determinism across thread counts.
#include "relight/cv_filters.h"
#include "relight/face_matte.h"
#include "relight_test_util.h"

#include <facerelight/aov.h>
#include <facerelight/parallel.h>
#include <facerelight/relight.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace facerelight {
namespace {

using test::directional;

bool same_bits(float a, float b)
{
    return std::memcmp(&a, &b, sizeof a) == 0;
}

Image face(int size = 128)
{
    SyntheticAovOptions o;
    o.width = o.height = size;
    o.shape = SyntheticShape::Face;
    return make_synthetic_aov(o);
}

TEST(RelightComposite, PixelsOfWeightZeroAreBitIdentical)
{
    const Image src = face();
    const float feather = 10.0f;
    RelightOptions o;
    o.feather_px = feather;
    Image out;
    relight(out, src, find_style("rembrandt").scene, o);

    // The weight the composite used, recomputed from the private pass.
    const aov::FaceLayers layers = aov::face_layers(src, 1, aov::kAllLayers);
    relight_detail::FaceFrame frame = relight_detail::measure_face(src, layers, 1);
    relight_detail::grow_frame(frame, 2 * relight_detail::feather_radius(feather) + 2);
    const std::vector<float> w = relight_detail::face_weight(frame, feather);

    const float* mask = test::plane(src, "mask.A");
    long outside = 0, zero_inside = 0, feathered = 0, changed = 0;
    for (int y = 0; y < src.height(); ++y)
        for (int x = 0; x < src.width(); ++x) {
            const std::size_t g = std::size_t(y) * std::size_t(src.width()) + std::size_t(x);
            const bool in_box = x >= frame.x0 && y >= frame.y0 && x < frame.x0 + frame.width &&
                                y < frame.y0 + frame.height;
            const float wt = in_box ? w[std::size_t(y - frame.y0) * std::size_t(frame.width) +
                                        std::size_t(x - frame.x0)]
                                    : 0.0f;
            ASSERT_LE(wt, mask[g] + 1e-7f) << "halo at " << x << "," << y;
            bool same = true;
            for (const char* ch : {"R", "G", "B"})
                same = same && same_bits(test::plane(src, ch)[g], test::plane(out, ch)[g]);
            if (wt == 0.0f) {
                ASSERT_TRUE(same) << "weight 0 changed " << x << "," << y;
                outside += mask[g] == 0.0f;
                zero_inside += mask[g] > 0.0f;
            }
            changed += !same;
            feathered += mask[g] == 1.0f && wt < 0.5f;
        }
    EXPECT_GT(outside, 1000);   // the plate around the face is untouched
    EXPECT_GT(zero_inside, 0);  // and so are the matte's faintest edge pixels
    EXPECT_GT(feathered, 100);  // the blend rises inside the matte, not outside it
    EXPECT_GT(changed, 3000);   // while the face itself is relit
}

TEST(RelightComposite, StrengthZeroReturnsTheInputExactly)
{
    const Image src = face();
    RelightOptions o;
    o.strength = 0.0f;
    Image out;
    relight(out, src, find_style("loop").scene, o);
    for (const char* ch : {"R", "G", "B", "shading.R", "shading.G", "shading.B"}) {
        const float* a = test::plane(src, ch);
        const float* b = test::plane(out, ch);
        for (std::size_t g = 0; g < src.pixel_count(); ++g)
            ASSERT_TRUE(same_bits(a[g], b[g])) << ch << " " << g;
    }
    EXPECT_EQ(aov::get_sh(out, 1), aov::get_sh(src, 1));
}

TEST(RelightComposite, HalfStrengthIsHalfway)
{
    const Image src = face();
    const Scene scene = test::scene_of({directional(-30, 10)});
    RelightOptions o;
    o.feather_px = 0.0f;
    Image full, half;
    relight(full, src, scene, o);
    o.strength = 0.5f;
    relight(half, src, scene, o);
    const float* m = test::plane(src, "mask.A");
    for (std::size_t g = 0; g < src.pixel_count(); g += 3) {
        if (m[g] < 1.0f) continue;
        const float in = test::plane(src, "G")[g];
        EXPECT_NEAR(test::plane(half, "G")[g], 0.5f * (in + test::plane(full, "G")[g]), 1e-5f);
    }
}

// The ratio mode divides by the source shading; REFERENCE_FIGURES shows an unguarded division
// explodes where that shading is ~0 or negative. Source: a light from the side with no ambient,
// so SH-9 ringing makes the far side's shading slightly negative; the beauty carries detail the
// albedo does not (as a real decomposition's residual), which the ratio would amplify.
TEST(RelightComposite, RatioModeGuardsTheDivision)
{
    SyntheticAovOptions so;
    so.width = so.height = 128;
    so.light = sh_directional(direction_from_azimuth_elevation(80.0f, 0.0f));
    Image src = make_synthetic_aov(so);
    const std::size_t n = src.pixel_count();
    const float* mask = test::plane(src, "mask.A");
    for (const char* ch : {"R", "G", "B"}) {
        float* v = src.find(ch)->mutable_data();
        for (std::size_t g = 0; g < n; ++g)
            if (mask[g] > 0.0f) v[g] += 0.02f * float((g * 2654435761u) % 7) / 7.0f;
    }
    const Scene scene = test::scene_of({directional(0, 0)});
    RelightOptions o;
    o.feather_px = 0.0f;
    o.mode = RelightMode::Albedo;
    Image albedo_out, ratio_out;
    relight(albedo_out, src, scene, o);
    o.mode = RelightMode::Ratio;
    relight(ratio_out, src, scene, o);

    const float* s_old = test::plane(src, "shading.R");
    const float* s_new = test::plane(ratio_out, "shading.R");
    const float* I = test::plane(src, "R");
    const float* a = test::plane(albedo_out, "R");
    const float* r = test::plane(ratio_out, "R");
    double mean = 0.0;
    long count = 0;
    for (std::size_t g = 0; g < n; ++g)
        if (mask[g] > 0.5f) {
            mean += s_old[g];
            ++count;
        }
    mean /= double(count);
    const float guard = float(0.2 * mean);
    long negative = 0, fallback = 0, trusted = 0;
    double unguarded_max = 0.0, guarded_max = 0.0;
    for (std::size_t g = 0; g < n; ++g) {
        if (mask[g] < 1.0f) continue;
        ASSERT_TRUE(std::isfinite(r[g]));
        guarded_max = std::max(guarded_max, double(r[g]));
        if (s_old[g] != 0.0f)
            unguarded_max = std::max(unguarded_max, std::fabs(double(I[g]) * s_new[g] / s_old[g]));
        negative += s_old[g] < 0.0f;
        if (s_old[g] <= 0.5f * guard) {
            ++fallback;
            ASSERT_NEAR(r[g], a[g], 1e-6f) << "not the albedo mode where s_old = " << s_old[g];
        } else if (s_old[g] >= guard) {
            ++trusted;
            ASSERT_NEAR(r[g], std::max(0.0f, I[g] * s_new[g] / s_old[g]), 1e-5f);
        }
    }
    EXPECT_GT(negative, 100);
    EXPECT_GT(fallback, 500);
    EXPECT_GT(trusted, 500);
    EXPECT_LT(guarded_max, 2.0);
    EXPECT_GT(unguarded_max, 10.0 * guarded_max);  // what the guard prevents
}

// AOV version 2: beyond the face the change of light is a gain on the pixel; where the old
// light is underestimated there (it is only known on the face) the gain rolls off toward 4×
// instead of multiplying by up to 1/floor.
TEST(RelightComposite, BeyondTheFaceTheGainRollsOffTowardFourTimes)
{
    SyntheticAovOptions so;
    so.width = so.height = 128;
    so.shape = SyntheticShape::Sphere;
    Image src = make_synthetic_aov(so);
    src.metadata().set_int("facerelight:aovVersion", aov::kVersionPortrait);
    const int W = src.width(), H = src.height();
    float* mask = src.find("mask.A")->mutable_data();
    float* matte = src.add_channel("matte.A", PixelType::Half);
    float *rgb[3], *shading[3];
    const float* albedo[3];
    for (int c = 0; c < 3; ++c) {
        rgb[c] = src.find(std::string(1, "RGB"[c]))->mutable_data();
        shading[c] = src.find(std::string("shading.") + "RGB"[c])->mutable_data();
        albedo[c] = test::plane(src, std::string("albedo.") + "RGB"[c]);
    }
    // The face: the sphere's inner disc; beyond it, a ring the old light hardly lit.
    std::vector<std::size_t> ring;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const std::size_t g = std::size_t(y) * std::size_t(W) + std::size_t(x);
            const float r = std::hypot(x + 0.5f - 0.5f * W, y + 0.5f - 0.5f * H);
            if (!(mask[g] >= 1.0f)) continue;
            matte[g] = 1.0f;
            if (r < 28.0f) continue;
            mask[g] = 0.0f;
            for (int c = 0; c < 3; ++c) {
                shading[c][g] = 0.02f;
                rgb[c][g] = albedo[c][g] * 0.02f;
            }
            if (r > 36.0f && r < 46.0f) ring.push_back(g);
        }
    ASSERT_GT(ring.size(), 500u);
    Image out;
    relight(out, src, test::scene_of({test::ambient(1.5f)}), RelightOptions{});
    double most = 0.0;
    for (std::size_t g : ring) {
        const float before = rgb[1][g], after = test::plane(out, "G")[g];
        ASSERT_TRUE(std::isfinite(after));
        most = std::max(most, double(after / before));
    }
    EXPECT_GT(most, 2.0);         // the new light does brighten the ring
    EXPECT_LE(most, 4.0 + 1e-3);  // but by at most two stops (the plain ratio: ~10×)
}

TEST(RelightComposite, BitIdenticalForOneAndTwoThreads)
{
    const Image src = face(120);
    Light key = directional(35, 30);
    key.shadows = ShadowEffect{3.0f};
    key.specular = SpecularEffect{0.3f, 0.35f};
    Light point;
    point.type = LightType::Point;
    point.position = Eigen::Vector3f(20.0f, 100.0f, 200.0f);
    point.intensity = 0.4f;
    point.shadows = ShadowEffect{0.0f};
    // No sh light: rotating one needs the sh branch (see test_relight_pending_sh.cpp).
    Scene scene =
        test::scene_of({key, point, directional(-130, 10, 0.5f), directional(-40, 0, 0.3f)});
    scene.mode = RelightMode::Ratio;
    RelightOptions o;
    o.strength = 0.9f;
    o.rotate_deg = 12.0f;
    o.feather_px = 7.0f;
    const int before = thread_count();
    set_thread_count(1);
    Image one, two;
    const RelightResult r1 = relight(one, src, scene, o);
    set_thread_count(2);
    const RelightResult r2 = relight(two, src, scene, o);
    set_thread_count(before);
    std::string where;
    EXPECT_TRUE(test::same_pixels(one, two, &where)) << where;
    EXPECT_EQ(r1.light, r2.light);
}

// relight(img, img, ...) relights in place: the same pixels as into another image, and the
// planes it writes (R, G, B, the shading) are written where they are — not copied — when nothing
// else shares them; when something does, that holder keeps its pixels (copy-on-write). On a
// version-1 face and on a whole portrait (matte.A beyond the face: the composite reads the old
// shading there after the face's own), with shadows, speculars and the ratio mode.
TEST(RelightComposite, InPlaceEqualsACopyAndWritesThePlanesWhereTheyAre)
{
    Image portrait = face(120);
    portrait.metadata().set_int("facerelight:aovVersion", aov::kVersionPortrait);
    {
        const float* mask = test::plane(portrait, "mask.A");
        float* matte = portrait.add_channel("matte.A", PixelType::Half);
        for (std::size_t g = 0; g < portrait.pixel_count(); ++g)
            matte[g] = mask[g] > 0.0f ? 1.0f : 0.0f;
        // Shrink the face inside its matte: the rest is the person beyond the face.
        float* m = portrait.find("mask.A")->mutable_data();
        for (int y = 0; y < portrait.height(); ++y)
            for (int x = 0; x < portrait.width(); ++x)
                if (std::hypot(x - 60.0f, y - 60.0f) > 30.0f)
                    m[std::size_t(y) * std::size_t(portrait.width()) + std::size_t(x)] = 0.0f;
    }
    Light key = directional(35, 30);
    key.shadows = ShadowEffect{3.0f};
    key.specular = SpecularEffect{0.3f, 0.35f};
    Scene ratio = test::scene_of({key, directional(-130, 10, 0.5f), test::ambient(0.3f)});
    ratio.mode = RelightMode::Ratio;
    const Image v1 = face(120);
    for (const Image* src : {&v1, static_cast<const Image*>(&portrait)})
        for (const Scene& scene :
             {find_style("rembrandt").scene, find_style("split").scene, ratio}) {
            Image copy;
            relight(copy, *src, scene, RelightOptions{});
            Image in_place = *src;  // shares every plane with *src
            // R and the shading its own (written where they are: the composite reads the old
            // shading of a pixel after the face's part of it), G still shared.
            for (const char* name : {"R", "shading.R", "shading.G", "shading.B"})
                in_place.find(name)->mutable_data();
            const float* r_before = in_place.find("R")->data();
            const float* shading_before = in_place.find("shading.R")->data();
            const float* g_shared = in_place.find("G")->data();
            relight(in_place, in_place, scene, RelightOptions{});
            std::string where;
            EXPECT_TRUE(test::same_pixels(copy, in_place, &where)) << scene.name << " " << where;
            EXPECT_EQ(in_place.find("R")->data(), r_before);  // not copied
            EXPECT_EQ(in_place.find("shading.R")->data(), shading_before);
            EXPECT_NE(in_place.find("G")->data(), g_shared);  // shared with *src: copied
            EXPECT_EQ(src->find("G")->data(), g_shared);      // and *src keeps its pixels
        }
}

// The matte filters equal straightforward implementations, whatever the thread count (they run
// OpenCV on strips of a shared region of interest).
TEST(RelightComposite, MatteFiltersMatchNaiveOnesAcrossStrips)
{
    const int w = 53, h = 150, r = 4;
    std::vector<float> src(std::size_t(w * h));
    for (int i = 0; i < w * h; ++i) src[std::size_t(i)] = float((i * 7919) % 101) / 100.0f;
    auto at = [&](int x, int y) {
        x = std::clamp(x, 0, w - 1);
        y = std::clamp(y, 0, h - 1);
        return src[std::size_t(y * w + x)];
    };
    std::vector<float> eroded(src.size()), blurred(src.size());
    const int before = thread_count();
    set_thread_count(2);
    relight_detail::erode_plane(eroded.data(), src.data(), w, h, r);
    relight_detail::gaussian_plane(blurred.data(), src.data(), w, h, r, 2.0);
    std::vector<float> blurred1(src.size());
    set_thread_count(1);
    relight_detail::gaussian_plane(blurred1.data(), src.data(), w, h, r, 2.0);
    set_thread_count(before);
    double g1[2 * 4 + 1], gs = 0.0;
    for (int k = -r; k <= r; ++k) gs += g1[k + r] = std::exp(-0.5 * k * k / 4.0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float m = 1e30f;
            double b = 0.0;
            for (int dy = -r; dy <= r; ++dy)
                for (int dx = -r; dx <= r; ++dx) {
                    m = std::min(m, at(x + dx, y + dy));
                    b += g1[dx + r] * g1[dy + r] / (gs * gs) * at(x + dx, y + dy);
                }
            ASSERT_EQ(eroded[std::size_t(y * w + x)], m) << x << "," << y;
            ASSERT_NEAR(blurred[std::size_t(y * w + x)], b, 1e-5) << x << "," << y;
        }
    EXPECT_EQ(blurred, blurred1);
}

TEST(RelightComposite, DefaultFeatherFollowsTheFaceSize)
{
    Image out;
    const RelightResult small = relight(out, face(100), test::scene_of({directional(0, 0)}));
    const RelightResult large = relight(out, face(300), test::scene_of({directional(0, 0)}));
    EXPECT_GE(small.feather_px, 1.0f);
    EXPECT_NEAR(large.feather_px / small.feather_px, 3.0f, 0.3f);
}

}  // namespace
}  // namespace facerelight
