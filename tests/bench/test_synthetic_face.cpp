// The synthetic ground truth of bench/accuracy: each effect is switched on only by its key, and
// the clean render is exactly albedo × the lights' Lambertian shading computed here by hand.
#include "accuracy_metrics.h"
#include "photo_effects.h"
#include "synthetic_face.h"

#include <facerelight/error.h>

#include <gtest/gtest.h>

#include "test_data.h"

#include <cmath>

using namespace facerelight;
using namespace facerelight::accuracy;

namespace {

const FaceModel& sfm()
{
    static const FaceModel model = load_face_model(test::shared_path("models/sfm"));
    return model;
}

// A flat albedo, a rig with its key 50° to the side and 30° up: the nose must cast a shadow.
const std::string kBase = "size=160:face=120:seed=5:albedo=flat:light=rig:key=50,30:";

SyntheticFace render(const std::string& effects)
{
    return render_synthetic_face(sfm(), parse_case("t", kBase + effects), AlbedoTexture{});
}

const float* ch(const Image& im, const char* name)
{
    const Channel* c = im.find(name);
    EXPECT_NE(c, nullptr) << name;
    return c ? c->data() : nullptr;
}

// The Lambertian shading of the scene at a normal, from the lights' definitions (DESIGN §7).
Eigen::Vector3f lambert(const Scene& scene, const Eigen::Vector3f& n)
{
    Eigen::Vector3f s = Eigen::Vector3f::Zero();
    for (const Light& l : scene.lights) {
        if (l.type == LightType::Directional)
            s += l.intensity * l.color * std::max(0.0f, n.dot(l.direction.normalized()));
        else if (l.type == LightType::Sh)
            for (int c = 0; c < 3; ++c)
                s[c] += l.intensity * l.color[c] * l.sh.shade(c, n.x(), n.y(), n.z());
    }
    return s;
}

// Per face pixel (mask = 1): photo − albedo × Lambertian shading, channel R.
std::vector<float> excess(const SyntheticFace& f)
{
    const float* R = ch(f.photo, "R");
    const float* rho = ch(f.truth, "albedo.R");
    const float* m = ch(f.truth, "mask.A");
    const float* N[3] = {ch(f.truth, "N.X"), ch(f.truth, "N.Y"), ch(f.truth, "N.Z")};
    std::vector<float> out;
    for (std::size_t i = 0; i < f.photo.pixel_count(); ++i)
        if (m[i] >= 1.0f) {
            const Eigen::Vector3f n(N[0][i], N[1][i], N[2][i]);
            out.push_back(R[i] - rho[i] * lambert(f.scene, n)[0]);
        }
    return out;
}

int count_if(const std::vector<float>& v, float below, float above)
{
    int k = 0;
    for (float x : v) k += (x < below || x > above) ? 1 : 0;
    return k;
}

}  // namespace

TEST(SyntheticFace, ParsesDescriptionsStrictly)
{
    const SyntheticCase c = parse_case(
        "c",
        "seed=3:light=style:rembrandt:shadows=2:specular=0.3:noise=0.01:jpeg=85:cast=1,0.9,0.8");
    EXPECT_EQ(c.seed, 3u);
    EXPECT_EQ(c.light, LightSource::Style);
    EXPECT_EQ(c.style, "rembrandt");
    ASSERT_TRUE(c.shadows.has_value());
    EXPECT_FLOAT_EQ(*c.shadows, 2.0f);
    EXPECT_FLOAT_EQ(c.specular, 0.3f);
    EXPECT_EQ(c.jpeg, 85);
    ASSERT_TRUE(c.cast.has_value());
    EXPECT_FLOAT_EQ(c.cast->z(), 0.8f);
    const SyntheticCase d = parse_case("d", "seed=1");
    EXPECT_FALSE(d.shadows.has_value());
    EXPECT_EQ(d.specular, 0.0f);
    EXPECT_EQ(d.noise, 0.0f);
    EXPECT_EQ(d.jpeg, 0);
    EXPECT_EQ(d.saturation, 0.0f);
    EXPECT_FALSE(d.cast.has_value());
    EXPECT_THROW(parse_case("e", "seed=1:shadow=2"), Error);
    EXPECT_THROW(parse_case("e", "jpeg=abc"), Error);
    EXPECT_THROW(parse_case("e", "light=style"), Error);
}

TEST(SyntheticFace, CleanCaseIsAlbedoTimesLambertianShadingExactly)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const SyntheticFace f = render("");
    const std::vector<float> e = excess(f);
    ASSERT_GT(e.size(), 5000u);
    // No shadowed pixel (none darker), no highlight (none brighter), no noise, no clipping.
    EXPECT_EQ(count_if(e, -1e-4f, 1e-4f), 0);
    const float* sh = ch(f.truth, "shadow.Y");
    const float* sp = ch(f.truth, "specular.R");
    const float* R = ch(f.photo, "R");
    const float* T = ch(f.truth, "R");
    for (std::size_t i = 0; i < f.photo.pixel_count(); ++i) {
        ASSERT_EQ(sh[i], 0.0f);
        ASSERT_EQ(sp[i], 0.0f);
        ASSERT_EQ(R[i], T[i]);  // the photo is the clean render
    }
    // The exact landmarks fall on the face (the inner lip points 61–68 may lie in the mouth's gap).
    const float* m = ch(f.truth, "mask.A");
    for (int k = 27; k < 60; ++k) {  // nose, eyes, outer lips
        const Eigen::Vector2f p = f.landmarks[std::size_t(k)];
        ASSERT_TRUE(std::isfinite(p.x()));
        EXPECT_GT(m[std::size_t(std::lround(p.y())) * 160 + std::size_t(std::lround(p.x()))], 0.5f)
            << "landmark " << k + 1;
    }
    EXPECT_EQ(f.truth.metadata().get_floats("facerelight:sh")->size(), 27u);
}

TEST(SyntheticFace, ShadowsOnlyWhereAsked)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const SyntheticFace f = render("shadows=1");
    const std::vector<float> e = excess(f);
    EXPECT_EQ(count_if(e, -1e30f, 1e-4f), 0);  // never brighter than unshadowed
    int shadowed = 0;
    for (float x : e) shadowed += x < -0.05f ? 1 : 0;
    EXPECT_GT(shadowed, int(e.size() / 200)) << "the nose casts no shadow";
    const float* sh = ch(f.truth, "shadow.Y");
    int marked = 0;
    for (std::size_t i = 0; i < f.photo.pixel_count(); ++i) marked += sh[i] > 0.5f ? 1 : 0;
    EXPECT_GT(marked, 0);
    const float* sp = ch(f.truth, "specular.G");
    for (std::size_t i = 0; i < f.photo.pixel_count(); ++i) ASSERT_EQ(sp[i], 0.0f);
}

TEST(SyntheticFace, SpecularOnlyWhereAsked)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const SyntheticFace f = render("specular=0.6");
    const std::vector<float> e = excess(f);
    EXPECT_EQ(count_if(e, -1e-4f, 1e30f), 0);  // never darker: no shadow
    int bright = 0;
    for (float x : e) bright += x > 0.02f ? 1 : 0;
    EXPECT_GT(bright, 20);
    const float* sh = ch(f.truth, "shadow.Y");
    for (std::size_t i = 0; i < f.photo.pixel_count(); ++i) ASSERT_EQ(sh[i], 0.0f);
}

TEST(SyntheticFace, SensorNoiseHasTheStatedSigma)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const SyntheticFace f = render("noise=0.02");
    const float* R = ch(f.photo, "R");
    const float* T = ch(f.truth, "R");
    double sum2 = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < f.photo.pixel_count(); ++i)
        if (T[i] > 0.1f) {  // away from the clamp at 0
            const double sigma = 0.02 * std::sqrt(0.25 + 1.5 * T[i]);
            sum2 += std::pow((R[i] - T[i]) / sigma, 2.0);
            ++n;
        }
    ASSERT_GT(n, 1000u);
    EXPECT_NEAR(std::sqrt(sum2 / double(n)), 1.0, 0.05);
}

TEST(SyntheticFace, SaturationClipsAndNothingElse)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const SyntheticFace clean = render("");
    int ones = 0;
    for (std::size_t i = 0; i < clean.photo.pixel_count(); ++i)
        ones += ch(clean.photo, "R")[i] == 1.0f ? 1 : 0;
    EXPECT_EQ(ones, 0);
    const SyntheticFace f = render("saturation=1.6");
    const float* R = ch(f.photo, "R");
    const float* T = ch(f.truth, "R");
    int clipped = 0;
    for (std::size_t i = 0; i < f.photo.pixel_count(); ++i) {
        const float want = std::min(1.0f, 1.6f * T[i]);
        ASSERT_NEAR(R[i], want, 1e-6f);
        clipped += R[i] == 1.0f ? 1 : 0;
    }
    EXPECT_GT(clipped, 50);
}

TEST(SyntheticFace, JpegQuantisesToEightBitSrgb)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const SyntheticFace f = render("jpeg=60");
    const float* R = ch(f.photo, "R");
    const float* T = ch(f.truth, "R");
    double err = 0, offgrid = 0;
    for (std::size_t i = 0; i < f.photo.pixel_count(); ++i) {
        err += std::fabs(R[i] - T[i]);
        const float code = 255.0f * srgb_encode(R[i]);
        offgrid = std::max(offgrid, double(std::fabs(code - std::round(code))));
    }
    err /= double(f.photo.pixel_count());
    EXPECT_GT(err, 1e-4);  // changed
    EXPECT_LT(err, 0.02);  // but not destroyed
    EXPECT_LT(offgrid, 1e-2);
}

TEST(SyntheticFace, ColourCastTintsTheLightOnly)
{
    FR_REQUIRE_SHARED(dir, "models/sfm");
    const SyntheticFace a = render("");
    const SyntheticFace b = render("cast=1.2,1.0,0.7");
    // The same face and light up to a global exposure: the ratio of the R and B ratios is the
    // cast's.
    const float* m = ch(a.truth, "mask.A");
    double rb = 0;
    int n = 0;
    for (std::size_t i = 0; i < a.photo.pixel_count(); ++i)
        if (m[i] >= 1.0f && ch(a.photo, "B")[i] > 0.02f) {
            const double r = ch(b.photo, "R")[i] / ch(a.photo, "R")[i];
            const double bl = ch(b.photo, "B")[i] / ch(a.photo, "B")[i];
            rb += r / bl;
            ++n;
        }
    ASSERT_GT(n, 1000);
    EXPECT_NEAR(rb / n, 1.2 / 0.7, 1e-3);
    const float* sh = ch(b.truth, "shadow.Y");
    for (std::size_t i = 0; i < b.photo.pixel_count(); ++i) ASSERT_EQ(sh[i], 0.0f);
}

TEST(AccuracyMetrics, AgreeWithHandComputedValues)
{
    const float n0[3] = {0, 0, 1};
    const float c = std::cos(10.0f * float(M_PI) / 180.0f),
                s = std::sin(10.0f * float(M_PI) / 180.0f);
    const float e0[3] = {s, 0, c};
    const float one = 1.0f;
    const float* E[3] = {&e0[0], &e0[1], &e0[2]};
    const float* R[3] = {&n0[0], &n0[1], &n0[2]};
    EXPECT_NEAR(normal_error(E, R, &one, 1).mean, 10.0, 1e-3);
    EXPECT_NEAR(si_rmse({2, 4, 6}, {1, 2, 3}), 0.0, 1e-12);
    // s = argmin ‖s·a − b‖ for a = (1, 1), b = (0, 2) is 1: residual (1, 1), RMSE 1.
    EXPECT_NEAR(si_rmse({1, 1}, {0, 2}), 1.0, 1e-12);
    const ShLight l = sh_directional(Eigen::Vector3f(0.3f, 0.2f, 0.93f).normalized());
    EXPECT_NEAR(sh_error(l * 3.0f, l), 0.0, 1e-6);
    ShLight a, b;
    a.at(0, 1) = a.at(1, 1) = a.at(2, 1) = 1.0f;
    b.at(0, 2) = b.at(1, 2) = b.at(2, 2) = 1.0f;
    EXPECT_NEAR(sh_error(a, b), 1.0, 1e-9);
}
