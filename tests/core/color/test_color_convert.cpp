#include <facerelight/color.h>
#include <facerelight/error.h>
#include <facerelight/image_io.h>

#include "color_test_util.h"
#include "test_data.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/imageio.h>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace facerelight;
namespace OCIO = OCIO_NAMESPACE;

namespace {

// An RGB image whose R, G, B hold `values` (one pixel each, in rows of `width`).
Image ramp_image(const std::vector<float>& values, int width)
{
    const int height = int((values.size() + std::size_t(width) - 1) / std::size_t(width));
    Image img(width, height);
    for (const char* c : {"R", "G", "B"}) {
        float* p = img.add_channel(c, PixelType::Float);
        std::copy(values.begin(), values.end(), p);
    }
    return img;
}

std::vector<float> unit_ramp(int n)
{
    std::vector<float> v(std::size_t(n) + 1);
    for (int i = 0; i <= n; ++i) v[std::size_t(i)] = float(i) / float(n);
    return v;
}

// Rec.709 (D65) → ACEScg (AP1, ACES white) with Bradford adaptation, as published in the ACES
// reference implementation (aces-dev, transforms/ctl/README-MATRIX.md: "sRGB => XYZ => D65_2_D60
// => AP1").
const Eigen::Matrix3d kRec709ToAcescg =
    (Eigen::Matrix3d() << 0.61309732, 0.33952285, 0.04737928, 0.07019422, 0.91635557, 0.01345259,
     0.02061560, 0.10956983, 0.86981512)
        .finished();

}  // namespace

TEST(ColorConvert, SrgbToLinearMatchesTheAnalyticCurve)
{
    const ColorConfig c = test::shipped_config();
    const auto values = unit_ramp(65535);
    Image img = ramp_image(values, 512);
    convert(img, c, "sRGB - Texture", "Linear Rec.709 (sRGB)");
    EXPECT_EQ(img.color_space(), "Linear Rec.709 (sRGB)");
    double worst = 0.0;
    for (const char* ch : {"R", "G", "B"}) {
        const float* p = img.find(ch)->data();
        for (std::size_t i = 0; i < values.size(); ++i)
            worst = std::max(worst, std::abs(p[i] - test::srgb_to_linear(values[i])));
    }
    EXPECT_LE(worst, 1e-6);
}

TEST(ColorConvert, LinearToSrgbMatchesTheAnalyticCurve)
{
    const ColorConfig c = test::shipped_config();
    const auto values = unit_ramp(65535);
    Image img = ramp_image(values, 512);
    convert(img, c, "lin_rec709", "srgb_tx");
    EXPECT_EQ(img.color_space(), "sRGB - Texture");
    // In linear light the encoding is the exact inverse of a curve within 1e-6 of IEC 61966-2-1.
    // In code values, OCIO's C1-continuous toe (slope 12.923 up to 0.00304 instead of 12.92 up to
    // 0.0031308) differs by up to 9.7e-6 just below the junction: 0.0025 of an 8-bit step.
    double worst_linear = 0.0, worst_encoded = 0.0;
    const float* p = img.find("G")->data();
    for (std::size_t i = 0; i < values.size(); ++i) {
        worst_linear = std::max(worst_linear, std::abs(test::srgb_to_linear(p[i]) - values[i]));
        worst_encoded = std::max(worst_encoded, std::abs(p[i] - test::linear_to_srgb(values[i])));
    }
    EXPECT_LE(worst_linear, 1e-6);
    EXPECT_LE(worst_encoded, 1e-5);
}

TEST(ColorConvert, Rec709CameraIsTheBt709Oetf)
{
    const ColorConfig c = test::shipped_config();
    const auto lin = unit_ramp(20000);
    Image img = ramp_image(lin, 500);
    convert(img, c, "Linear Rec.709 (sRGB)", "Rec709");
    EXPECT_EQ(img.color_space(), "Rec.709 - Camera");
    const float* p = img.find("R")->data();
    double worst = 0.0;
    for (std::size_t i = 0; i < lin.size(); ++i) {
        // BT.709: V = 1.099 L^0.45 − 0.099 from L = 0.018 on, 4.5 L below.
        const double l = lin[i];
        const double v = l < 0.018 ? 4.5 * l : 1.099 * std::pow(l, 0.45) - 0.099;
        worst = std::max(worst, std::abs(p[i] - v));
    }
    // OCIO's curve makes the toe tangent (slope 4.51 up to 0.01795): 2.5e-4 at the junction.
    EXPECT_LE(worst, 5e-4);
}

TEST(ColorConvert, AcescgRoundTripAndPublishedMatrix)
{
    const ColorConfig c = test::shipped_config();
    const Eigen::Matrix3f m = c.linear_matrix("Linear Rec.709 (sRGB)", "ACEScg");
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(m(r, k), kRec709ToAcescg(r, k), 1e-4) << r << k;
    // Both whites map to (1, 1, 1): the rows sum to 1 after the Bradford adaptation.
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(m.row(r).sum(), 1.0f, 1e-5f);
    // The matrix through the other direction is the inverse.
    const Eigen::Matrix3f back = c.linear_matrix("ACEScg", "Linear Rec.709 (sRGB)");
    EXPECT_TRUE((back * m).isIdentity(1e-5f));

    std::vector<float> values;
    for (int i = 0; i < 3000; ++i) values.push_back(std::fmod(float(i) * 0.37f, 4.0f) - 0.25f);
    Image img(1000, 3);
    const char* names[3] = {"R", "G", "B"};
    for (int ch = 0; ch < 3; ++ch) {
        float* p = img.add_channel(names[ch], PixelType::Float);
        for (int i = 0; i < 3000; ++i) p[i] = values[std::size_t((i + 997 * ch) % 3000)];
    }
    const Image original = img;
    convert(img, c, "Linear Rec.709 (sRGB)", "ACEScg");
    // The pixels moved by the published matrix …
    for (int i = 0; i < 3000; i += 311) {
        Eigen::Vector3d rgb, out;
        for (int ch = 0; ch < 3; ++ch) {
            rgb[ch] = original.find(names[ch])->data()[i];
            out[ch] = img.find(names[ch])->data()[i];
        }
        EXPECT_LE((out - kRec709ToAcescg * rgb).cwiseAbs().maxCoeff(), 1e-4) << i;
    }
    // … and come back.
    convert(img, c, "ACEScg", "Linear Rec.709 (sRGB)");
    double worst = 0.0;
    for (const char* ch : names)
        for (int i = 0; i < 3000; ++i)
            worst = std::max(
                worst, double(std::abs(img.find(ch)->data()[i] - original.find(ch)->data()[i])));
    EXPECT_LE(worst, 1e-5);
}

TEST(ColorConvert, AlphaIsUntouchedAndCurvesSeeUnpremultipliedValues)
{
    const ColorConfig c = test::shipped_config();
    Image img(2, 1);
    for (const char* ch : {"R", "G", "B"}) {
        float* p = img.add_channel(ch, PixelType::Half);
        p[0] = 0.5f * 0.5f;  // colour 0.5 premultiplied by A = 0.5
        p[1] = 0.5f;
    }
    float* a = img.add_channel("A", PixelType::Half);
    a[0] = 0.5f;
    a[1] = 1.0f;
    convert(img, c, "sRGB - Texture", "Linear Rec.709 (sRGB)");
    EXPECT_EQ(img.find("A")->data()[0], 0.5f);
    EXPECT_EQ(img.find("A")->data()[1], 1.0f);
    EXPECT_NEAR(img.find("R")->data()[0], 0.5 * test::srgb_to_linear(0.5), 1e-6);
    EXPECT_NEAR(img.find("R")->data()[1], test::srgb_to_linear(0.5), 1e-6);
}

TEST(ColorConvert, SixteenBitPngHalfIsPoint214InTheWorkingSpace)
{
    const std::string path = test::scratch_dir() + "/half.png";
    {
        auto out = OIIO::ImageOutput::create(path);
        ASSERT_TRUE(out);
        OIIO::ImageSpec spec(8, 4, 3, OIIO::TypeDesc::UINT16);
        ASSERT_TRUE(out->open(path, spec));
        std::vector<std::uint16_t> pixels(8 * 4 * 3, 32768);
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT16, pixels.data()));
        ASSERT_TRUE(out->close());
    }
    const ColorConfig c = test::shipped_config();
    ImageFileInfo info;
    Image img = read_image(path, {}, &info);
    ASSERT_FALSE(info.is_float);
    EXPECT_EQ(input_color_space(c, img, info), "sRGB - Texture");
    convert_input_to_working_space(img, c, info);
    EXPECT_EQ(img.color_space(), "Linear Rec.709 (sRGB)");
    const double expected = test::srgb_to_linear(32768.0 / 65535.0);  // 0.21404
    EXPECT_NEAR(expected, 0.2140, 1e-4);
    for (const char* ch : {"R", "G", "B"}) EXPECT_NEAR(img.find(ch)->data()[17], expected, 1e-6);
}

TEST(ColorConvert, InputColourSpaceRule)
{
    const ColorConfig c = test::shipped_config();
    Image img = ramp_image({0.5f}, 1);
    ImageFileInfo integer_file;
    ImageFileInfo float_file;
    float_file.is_float = true;
    // No metadata: by sample type.
    EXPECT_EQ(input_color_space(c, img, integer_file), "sRGB - Texture");
    EXPECT_EQ(input_color_space(c, img, float_file), "Linear Rec.709 (sRGB)");
    // What OIIO 2.4 reports, when the config knows it.
    img.metadata().set_string("oiio:ColorSpace", "Rec709");  // Netpbm
    EXPECT_EQ(input_color_space(c, img, integer_file), "Rec.709 - Camera");
    img.metadata().set_string("oiio:ColorSpace", "linear");  // Radiance HDR
    EXPECT_EQ(input_color_space(c, img, integer_file), "Linear Rec.709 (sRGB)");
    img.metadata().set_string("oiio:ColorSpace", "KodakLog");  // not in the config
    EXPECT_EQ(input_color_space(c, img, integer_file), "sRGB - Texture");
    EXPECT_EQ(input_color_space(c, img, float_file), "Linear Rec.709 (sRGB)");
    // An AOV file's own record beats OIIO's guess ("Linear" for every EXR).
    img.metadata().set_string("oiio:ColorSpace", "Linear");
    img.metadata().set_string("facerelight:workingSpace", "ACEScg");
    EXPECT_EQ(input_color_space(c, img, float_file), "ACEScg");
    // An explicit override wins over everything; an unknown one is an error.
    EXPECT_EQ(input_color_space(c, img, float_file, "srgb_tx"), "sRGB - Texture");
    EXPECT_THROW(input_color_space(c, img, float_file, "bogus"), Error);
}

TEST(ColorConvert, NoAutoccLabelsWithoutConverting)
{
    const ColorConfig c = test::shipped_config();
    Image img = ramp_image({0.5f}, 1);
    ImageFileInfo info;
    InputColorOptions options;
    options.auto_convert = false;
    convert_input_to_working_space(img, c, info, options);
    EXPECT_EQ(img.find("R")->data()[0], 0.5f);
    EXPECT_EQ(img.color_space(), "sRGB - Texture");
    // Written to PNG it comes back as it was: the default view undoes the label.
    prepare_for_output(img, c, false);
    EXPECT_NEAR(img.find("R")->data()[0], 0.5f, 1e-6);
}

TEST(ColorConvert, GreyImageIsConvertedAsGrey)
{
    const ColorConfig c = test::shipped_config();
    Image img(3, 1);
    float* y = img.add_channel("Y", PixelType::UInt8);
    y[0] = 0.0f;
    y[1] = 0.5f;
    y[2] = 1.0f;
    convert(img, c, "sRGB", "Linear");
    EXPECT_NEAR(img.find("Y")->data()[1], test::srgb_to_linear(0.5), 1e-6);
    EXPECT_NEAR(img.find("Y")->data()[2], 1.0, 1e-6);
    Image none(1, 1);
    none.add_channel("Z", PixelType::Float);
    EXPECT_THROW(convert(none, c, "sRGB", "Linear"), Error);  // depth is not a colour
}

TEST(ColorConvert, DisplayViewIsAppliedOnce)
{
    const ColorConfig c = test::shipped_config();
    Image img = ramp_image({0.18f, 0.0f, 1.0f}, 3);
    img.set_color_space(c.working_space());
    prepare_for_output(img, c, true);  // EXR: untouched
    EXPECT_EQ(img.find("R")->data()[0], 0.18f);
    EXPECT_FALSE(img.display_referred());

    prepare_for_output(img, c, false);
    EXPECT_TRUE(img.display_referred());
    EXPECT_EQ(img.color_space(), "sRGB - Display");
    const float once = img.find("R")->data()[0];
    EXPECT_NEAR(once, test::linear_to_srgb(0.18), 1e-5);  // 0.4614: plain sRGB encoding
    prepare_for_output(img, c, false);
    EXPECT_EQ(img.find("R")->data()[0], once);

    // An explicit --ociodisplay beforehand: the write adds nothing.
    Image aces = ramp_image({0.18f}, 1);
    apply_display_view(aces, c, "Linear Rec.709 (sRGB)", "sRGB - Display", "ACES 1.0 - SDR Video");
    const float tone_mapped = aces.find("G")->data()[0];
    EXPECT_GT(tone_mapped, 0.3f);  // the ACES tone scale darkens mid grey: ~0.356, not 0.461
    EXPECT_LT(tone_mapped, 0.4f);
    prepare_for_output(aces, c, false);
    EXPECT_EQ(aces.find("G")->data()[0], tone_mapped);

    Image raw = ramp_image({0.18f}, 1);
    apply_display_view(raw, c, "Linear Rec.709 (sRGB)", "sRGB - Display", "Raw");
    EXPECT_EQ(raw.find("R")->data()[0], 0.18f);
    EXPECT_THROW(apply_display_view(raw, c, "ACEScg", "sRGB - Display", "Filmic"), Error);
    EXPECT_THROW(apply_display_view(raw, c, "ACEScg", "P3 - Display", "Raw"), Error);
}

TEST(ColorConvert, Srgb8CopyForTheDetector)
{
    const ColorConfig c = test::shipped_config();
    Image img = ramp_image({0.0f, 0.18f, 1.0f, 2.0f, -1.0f, float(test::srgb_to_linear(0.2))}, 6);
    img.find("G")->mutable_data()[1] = 0.0f;
    const auto bytes = to_srgb8(img, c, "Linear Rec.709 (sRGB)");
    ASSERT_EQ(bytes.size(), 6u * 3u);
    EXPECT_EQ(bytes[0], 0);
    EXPECT_EQ(bytes[3 * 1 + 0], std::lround(test::linear_to_srgb(0.18) * 255.0));  // 118
    EXPECT_EQ(bytes[3 * 1 + 1], 0);
    EXPECT_EQ(bytes[3 * 2 + 2], 255);
    EXPECT_EQ(bytes[3 * 3 + 0], 255);  // clamped
    EXPECT_EQ(bytes[3 * 4 + 0], 0);
    EXPECT_EQ(bytes[3 * 5 + 1], 51);  // 0.2 · 255
    // The source is not modified.
    EXPECT_EQ(img.find("R")->data()[1], 0.18f);

    Image grey(2, 1);
    float* y = grey.add_channel("Y", PixelType::UInt8);
    y[0] = 0.2f;
    y[1] = 1.0f;
    const auto g = to_srgb8(grey, c, "sRGB - Texture");
    ASSERT_EQ(g.size(), 6u);
    EXPECT_EQ(g[0], 51);
    EXPECT_EQ(g[1], 51);
    EXPECT_EQ(g[2], 51);
    EXPECT_EQ(g[5], 255);
}

TEST(ColorConvert, ChromaticitiesOfKnownSpaces)
{
    const ColorConfig c = test::shipped_config();
    const auto rec709 = c.chromaticities("lin_rec709");
    ASSERT_TRUE(rec709);
    EXPECT_FLOAT_EQ((*rec709)[0], 0.64f);
    EXPECT_FLOAT_EQ((*rec709)[7], 0.3290f);
    const auto ap1 = c.chromaticities("ACEScg");
    ASSERT_TRUE(ap1);
    EXPECT_FLOAT_EQ((*ap1)[0], 0.713f);
    EXPECT_FLOAT_EQ((*ap1)[6], 0.32168f);
    EXPECT_FALSE(c.chromaticities("Rec.709 - Camera"));
}

TEST(ColorConvert, PerChannelConversionIsTheProcessorSampleForSample)
{
    // A processor without channel crosstalk runs once per distinct value of a band (an 8-bit
    // photo has at most 256 a channel): the result must be OCIO's own, sample for sample, for
    // repeated codes, arbitrary floats, negatives, NaN and infinities alike.
    const ColorConfig c = test::shipped_config();
    const int w = 613, h = 301;  // several bands, a ragged last one
    std::vector<float> values(std::size_t(w) * h);
    std::uint32_t seed = 12345;
    for (std::size_t i = 0; i < values.size(); ++i) {
        seed = seed * 1664525u + 1013904223u;
        const std::uint32_t k = seed >> 8;
        values[i] = i % 7 == 0 ? float(k % 100000) * 1e-4f - 2.0f : float(k % 256) / 255.0f;
    }
    values[17] = std::nanf("");
    values[18] = INFINITY;
    values[19] = -INFINITY;
    Image img(w, h);
    float* planes[3];
    for (int ch = 0; ch < 3; ++ch) {
        planes[ch] = img.add_channel(std::string(1, "RGB"[ch]), PixelType::Float);
        for (std::size_t i = 0; i < values.size(); ++i)
            planes[ch][i] = values[(i * std::size_t(ch + 1)) % values.size()];
    }
    std::vector<float> want[3];
    for (int ch = 0; ch < 3; ++ch) want[ch].assign(planes[ch], planes[ch] + values.size());
    auto config = OCIO::Config::CreateFromFile(c.path().c_str());
    auto cpu =
        config->getProcessor("sRGB - Texture", "Linear Rec.709 (sRGB)")->getDefaultCPUProcessor();
    OCIO::PlanarImageDesc desc(want[0].data(), want[1].data(), want[2].data(), nullptr, w, h);
    cpu->apply(desc);

    convert(img, c, "sRGB - Texture", "Linear Rec.709 (sRGB)");
    for (int ch = 0; ch < 3; ++ch) {
        const float* p = img.find(std::string(1, "RGB"[ch]))->data();
        for (std::size_t i = 0; i < values.size(); ++i) {
            if (std::isnan(want[ch][i])) {
                ASSERT_TRUE(std::isnan(p[i])) << ch << " " << i;
                continue;
            }
            ASSERT_EQ(p[i], want[ch][i]) << ch << " " << i << " input " << values[i];
        }
    }
}
