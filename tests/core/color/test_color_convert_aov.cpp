#include <facerelight/color.h>
#include <facerelight/error.h>
#include <facerelight/sh.h>

#include "color_test_util.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace facerelight;

namespace {

// Rec.709 → ACEScg, Bradford (aces-dev transforms/ctl/README-MATRIX.md).
const Eigen::Matrix3f kRec709ToAcescg =
    (Eigen::Matrix3f() << 0.61309732f, 0.33952285f, 0.04737928f, 0.07019422f, 0.91635557f,
     0.01345259f, 0.02061560f, 0.10956983f, 0.86981512f)
        .finished();

constexpr int kW = 16, kH = 8;

// A warm key light from the upper right plus a bluish ambient, in Linear Rec.709.
ShLight sample_light()
{
    ShLight l = sh_directional(Eigen::Vector3f(0.5f, 0.6f, 0.62f).normalized(),
                               Eigen::Vector3f(1.0f, 0.8f, 0.55f), 1.2f);
    l.at(2, 0) += 0.3f;
    l.at(1, 0) += 0.1f;
    return l;
}

void add_layer(Image& img, const std::string& layer, float base)
{
    for (int c = 0; c < 3; ++c) {
        float* p = img.add_channel(layer + "." + "RGB"[c], PixelType::Half);
        for (int i = 0; i < kW * kH; ++i) p[i] = base + 0.01f * float(i % 13) + 0.2f * float(c);
    }
}

Image sample_aov()
{
    Image img(kW, kH);
    for (int c = 0; c < 3; ++c) {
        float* p = img.add_channel(std::string(1, "RGB"[c]), PixelType::Half);
        for (int i = 0; i < kW * kH; ++i) p[i] = 0.05f * float(i % 17) + 0.1f * float(c);
    }
    float* a = img.add_channel("A", PixelType::Half, 1.0f);
    a[3] = 0.25f;
    add_layer(img, "albedo", 0.3f);
    add_layer(img, "shading", 0.6f);
    add_layer(img, "face2.albedo", 0.1f);
    for (const char* n :
         {"N.X", "N.Y", "N.Z", "P.X", "P.Y", "P.Z", "Z", "mask.A", "confidence.Y"}) {
        float* p = img.add_channel(n, PixelType::Float);
        for (int i = 0; i < kW * kH; ++i) p[i] = 0.001f * float(i) + 0.5f;
    }
    const ShLight light = sample_light();
    img.metadata().set_floats("facerelight:sh", light.c.data(), 27);
    ShLight second = light * 0.5f;
    img.metadata().set_floats("facerelight:face2:sh", second.c.data(), 27);
    img.metadata().set_string("facerelight:workingSpace", "Linear Rec.709 (sRGB)");
    img.metadata().set_int("facerelight:aovVersion", 1);
    img.set_color_space("Linear Rec.709 (sRGB)");
    return img;
}

ShLight sh_of(const Image& img, const std::string& name)
{
    const auto v = img.metadata().get_floats(name);
    EXPECT_TRUE(v && v->size() == 27u);
    ShLight l;
    if (v) std::copy(v->begin(), v->end(), l.c.begin());
    return l;
}

}  // namespace

TEST(ColorConvertAov, LinearConversionTransformsColourLayersAndSh)
{
    const ColorConfig c = test::shipped_config();
    const Image before = sample_aov();
    Image img = before;
    color_convert_aov(img, c, "Linear Rec.709 (sRGB)", "ACEScg");

    // Shading from the converted SH at any normal equals M · the shading from the original SH.
    const ShLight l709 = sh_of(before, "facerelight:sh");
    const ShLight lcg = sh_of(img, "facerelight:sh");
    const Eigen::Vector3f normals[] = {{0, 0, 1},
                                       {0.6f, 0.0f, 0.8f},
                                       Eigen::Vector3f(-0.3f, 0.7f, 0.5f).normalized(),
                                       Eigen::Vector3f(0.2f, -0.9f, 0.1f).normalized()};
    for (const auto& n : normals) {
        Eigen::Vector3f s709, scg;
        for (int ch = 0; ch < 3; ++ch) {
            s709[ch] = l709.shade(ch, n.x(), n.y(), n.z());
            scg[ch] = lcg.shade(ch, n.x(), n.y(), n.z());
        }
        EXPECT_LE((scg - kRec709ToAcescg * s709).cwiseAbs().maxCoeff(), 1e-4f) << n.transpose();
    }
    const ShLight second = sh_of(img, "facerelight:face2:sh");
    EXPECT_NEAR(second.at(0, 0), 0.5f * lcg.at(0, 0), 1e-5f);

    // Colour layers moved by the published matrix (half storage is only the file's type here).
    for (const std::string layer : {"", "albedo.", "shading.", "face2.albedo."}) {
        for (int i : {0, 3, 57, kW * kH - 1}) {
            Eigen::Vector3f in, out;
            for (int ch = 0; ch < 3; ++ch) {
                const std::string name = layer + "RGB"[ch];
                in[ch] = before.find(name)->data()[i];
                out[ch] = img.find(name)->data()[i];
            }
            EXPECT_LE((out - kRec709ToAcescg * in).cwiseAbs().maxCoeff(), 1e-4f) << layer << i;
        }
    }
    // Data layers and alpha are untouched, bit for bit.
    for (const char* n :
         {"A", "N.X", "N.Y", "N.Z", "P.X", "P.Y", "P.Z", "Z", "mask.A", "confidence.Y"})
        for (int i = 0; i < kW * kH; ++i)
            ASSERT_EQ(img.find(n)->data()[i], before.find(n)->data()[i]) << n;

    EXPECT_EQ(img.metadata().get_string("facerelight:workingSpace"), "ACEScg");
    EXPECT_EQ(img.color_space(), "ACEScg");
    EXPECT_FALSE(img.display_referred());
    const auto xy = img.metadata().get_floats("chromaticities");
    ASSERT_TRUE(xy && xy->size() == 8u);
    EXPECT_FLOAT_EQ((*xy)[0], 0.713f);
    EXPECT_FLOAT_EQ((*xy)[1], 0.293f);

    // And back: the SH returns to the original.
    color_convert_aov(img, c, "ACEScg", "Linear Rec.709 (sRGB)");
    const ShLight back = sh_of(img, "facerelight:sh");
    for (int k = 0; k < 27; ++k) EXPECT_NEAR(back.c[std::size_t(k)], l709.c[std::size_t(k)], 1e-5f);
    EXPECT_FLOAT_EQ((*img.metadata().get_floats("chromaticities"))[0], 0.64f);
}

TEST(ColorConvertAov, FromMustMatchTheRecordedWorkingSpace)
{
    const ColorConfig c = test::shipped_config();
    Image img = sample_aov();
    EXPECT_THROW(color_convert_aov(img, c, "ACEScg", "ACES2065-1"), Error);
    EXPECT_THROW(color_convert_aov(img, c, "Linear", "Raw"), Error);
    // An empty FROM means the image's own space.
    color_convert_aov(img, c, "", "ACES2065-1");
    EXPECT_EQ(img.metadata().get_string("facerelight:workingSpace"), "ACES2065-1");
}

TEST(ColorConvertAov, ToANonLinearSpaceConvertsOnlyTheBeauty)
{
    const ColorConfig c = test::shipped_config();
    const Image before = sample_aov();
    Image img = before;
    color_convert_aov(img, c, "Linear Rec.709 (sRGB)", "sRGB - Texture");
    EXPECT_TRUE(img.display_referred());
    EXPECT_EQ(img.color_space(), "sRGB - Texture");
    const int i = 40;
    EXPECT_NEAR(img.find("R")->data()[i], test::linear_to_srgb(before.find("R")->data()[i]), 1e-5);
    EXPECT_EQ(img.find("albedo.R")->data()[i], before.find("albedo.R")->data()[i]);
    EXPECT_EQ(sh_of(img, "facerelight:sh"), sh_of(before, "facerelight:sh"));
    EXPECT_EQ(img.metadata().get_string("facerelight:workingSpace"), "Linear Rec.709 (sRGB)");
    // Written as PNG, no display transform is added on top.
    const float r = img.find("R")->data()[i];
    prepare_for_output(img, c, false);
    EXPECT_EQ(img.find("R")->data()[i], r);
}
