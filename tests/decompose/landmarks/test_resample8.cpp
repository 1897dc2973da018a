// Scaled 8-bit copies for detection: linear ramps are reproduced exactly away from the edges.
#include <facerelight/error.h>

#include "landmarks/resample8.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace facerelight;

namespace {

/// Channel c of pixel (x, y) = x + y + 10c: a linear function of the position.
Image8 ramp(int w, int h, int channels)
{
    Image8 img;
    img.width = w;
    img.height = h;
    img.channels = channels;
    img.pixels.resize(std::size_t(w * h * channels));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < channels; ++c)
                img.pixels[std::size_t((y * w + x) * channels + c)] = std::uint8_t(x + y + 10 * c);
    return img;
}

}  // namespace

TEST(Resample8, ReducesLinearRampsToTheirValueAtTheFootprintCentre)
{
    const Image8 src = ramp(100, 60, 3);
    Image8 dst;
    resample_image8(dst, src.view(), 50, 30);  // s = 0.5: tent of radius 2 around 2d + 0.5
    ASSERT_EQ(dst.width, 50);
    ASSERT_EQ(dst.height, 30);
    ASSERT_EQ(dst.channels, 3);
    for (int y = 2; y < 28; ++y)
        for (int x = 2; x < 48; ++x)
            for (int c = 0; c < 3; ++c) {
                const double cx = 2 * x + 0.5, cy = 2 * y + 0.5;
                const double expect = cx + cy + 10 * c;  // an integer
                EXPECT_EQ(int(dst.pixels[std::size_t((y * 50 + x) * 3 + c)]),
                          int(std::lround(expect)))
                    << x << "," << y << "," << c;
            }
}

TEST(Resample8, ReducesByANonIntegerRatio)
{
    // 2.5: a 2×2 box average, then a tent of radius 1.25 box pixels; a linear ramp stays
    // linear, so the result is the ramp at (d + 0.5)·2.5 − 0.5 up to rounding.
    const Image8 src = ramp(100, 75, 3);
    Image8 dst;
    resample_image8(dst, src.view(), 40, 30);
    for (int y = 2; y < 28; ++y)
        for (int x = 2; x < 38; ++x)
            for (int c = 0; c < 3; ++c) {
                const double expect = (x + 0.5) * 2.5 - 0.5 + (y + 0.5) * 2.5 - 0.5 + 10 * c;
                EXPECT_NEAR(int(dst.pixels[std::size_t((y * 40 + x) * 3 + c)]), expect, 0.5 + 1e-6)
                    << x << "," << y << "," << c;
            }
    // 3600 → 1024 (the 13 MP case): k = 3 and a constant stays constant.
    Image8 flat;
    flat.width = 3600;
    flat.height = 8;
    flat.channels = 1;
    flat.pixels.assign(3600 * 8, 200);
    resample_image8(dst, flat.view(), 1024, 3);
    for (std::uint8_t p : dst.pixels) ASSERT_EQ(p, 200);
}

TEST(Resample8, EnlargesBilinearly)
{
    const Image8 src = ramp(40, 30, 1);
    Image8 dst;
    resample_image8(dst, src.view(), 80, 60);  // s = 2: source position (d + 0.5)/2 − 0.5
    for (int y = 2; y < 56; ++y)
        for (int x = 2; x < 76; ++x) {
            const double sx = (x + 0.5) / 2 - 0.5, sy = (y + 0.5) / 2 - 0.5;
            const double expect = sx + sy;
            EXPECT_NEAR(int(dst.pixels[std::size_t(y * 80 + x)]), expect, 0.5 + 1e-9);
        }
}

TEST(Resample8, ConstantStaysConstantAndStrideIsHonoured)
{
    // A 37×23 grey image of value 77 stored with 5 bytes of padding per row.
    const int w = 37, h = 23, stride = w + 5;
    std::vector<std::uint8_t> buf(std::size_t(stride * h), 255);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) buf[std::size_t(y * stride + x)] = 77;
    const ImageView8 v{buf.data(), w, h, 1, stride};
    for (auto [dw, dh] : {std::pair{11, 7}, std::pair{74, 46}, std::pair{100, 13}}) {
        Image8 dst;
        resample_image8(dst, v, dw, dh);
        for (std::uint8_t p : dst.pixels) ASSERT_EQ(p, 77);
    }
    Image8 rgb;
    copy_to_rgb8(rgb, v);
    ASSERT_EQ(rgb.channels, 3);
    for (std::uint8_t p : rgb.pixels) ASSERT_EQ(p, 77);
    EXPECT_THROW(resample_image8(rgb, ImageView8{buf.data(), w, h, 2, 0}, 10, 10), Error);
    EXPECT_THROW(resample_image8(rgb, v, 0, 10), Error);
}
