// EXR files that break OpenEXR or OIIO before our own checks could run: tiled files (OIIO 2.4's
// read_scanlines dies of SIGFPE on them), header attributes that claim more bytes than the file
// holds (OpenEXR allocates the claim first: 1.8 GB for a 1 kB file, found by fuzz_aov_exr), and
// data windows beyond the pixel limit (refused before OpenEXR sizes its offset tables).
#include <facerelight/error.h>
#include <facerelight/image_io.h>

#include "test_data.h"

#include <OpenImageIO/imageio.h>

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

using namespace facerelight;

namespace {

// x + 100 y + 10000 c: exact in float, different everywhere.
float sample(int x, int y, int c)
{
    return float(x + 100 * y + 10000 * c);
}

void append_attribute(std::string& out, const std::string& name, const std::string& type,
                      std::int32_t size, const std::string& value)
{
    out += name;
    out += '\0';
    out += type;
    out += '\0';
    for (int k = 0; k < 4; ++k) out += char((std::uint32_t(size) >> (8 * k)) & 0xffu);
    out += value;
}

std::string le32s(std::initializer_list<std::int32_t> values)
{
    std::string s;
    for (std::int32_t v : values)
        for (int k = 0; k < 4; ++k) s += char((std::uint32_t(v) >> (8 * k)) & 0xffu);
    return s;
}

std::string write_bytes(const std::string& name, const std::string& bytes)
{
    const std::string path = test::scratch_dir() + "/" + name;
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
}

std::string error_of(const std::string& path)
{
    try {
        read_image(path);
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

const std::string kMagic = std::string("\x76\x2f\x31\x01\x02\x00\x00\x00", 8);

}  // namespace

TEST(ExrStructure, TiledExrReadsLikeScanlines)
{
    // 70 x 150 in 16 x 16 tiles: neither side is a multiple of the tile size, and the rows span
    // more than one band of the reader (64 rows, rounded up to whole tiles: 64).
    const int w = 70, h = 150, nch = 3;
    OIIO::ImageSpec spec(w, h, nch, OIIO::TypeFloat);
    spec.tile_width = 16;
    spec.tile_height = 16;
    std::vector<float> pixels(std::size_t(w) * h * nch);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < nch; ++c)
                pixels[(std::size_t(y) * w + x) * nch + c] = sample(x, y, c);
    const std::string path = test::scratch_dir() + "/tiled.exr";
    {
        auto out = OIIO::ImageOutput::create(path);
        ASSERT_TRUE(out && out->open(path, spec));
        ASSERT_TRUE(out->write_image(OIIO::TypeFloat, pixels.data()));
        out->close();
    }
    const Image img = read_image(path);
    ASSERT_EQ(img.width(), w);
    ASSERT_EQ(img.height(), h);
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < nch; ++c) {
        const Channel* channel = img.find(names[c]);
        ASSERT_NE(channel, nullptr) << names[c];
        const float* plane = channel->data();
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                ASSERT_EQ(plane[std::size_t(y) * w + x], sample(x, y, c))
                    << names[c] << " at " << x << "," << y;
    }
}

TEST(ExrStructure, AttributeLargerThanFileIsRefused)
{
    std::string bytes = kMagic;
    append_attribute(bytes, "capDate", "string", 4, "2026");
    append_attribute(bytes, "blob", "opaqueThing", 0x70000000, "xxxx");
    bytes += '\0';
    const std::string e = error_of(write_bytes("huge-attribute.exr", bytes));
    EXPECT_NE(e.find("header attribute 'blob' claims 1879048192 bytes"), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
}

TEST(ExrStructure, DataWindowAboveTheLimitIsRefusedFromTheHeader)
{
    std::string bytes = kMagic;
    append_attribute(bytes, "dataWindow", "box2i", 16, le32s({0, 0, 99999, 99999}));
    bytes += '\0';
    const std::string e = error_of(write_bytes("huge-window.exr", bytes));
    EXPECT_NE(e.find("100000x100000 pixels is above the limit"), std::string::npos) << e;

    std::string empty = kMagic;
    append_attribute(empty, "dataWindow", "box2i", 16, le32s({10, 0, 0, 5}));
    empty += '\0';
    const std::string e2 = error_of(write_bytes("empty-window.exr", empty));
    EXPECT_NE(e2.find("empty data window"), std::string::npos) << e2;
}

TEST(ExrStructure, HeaderCutShortIsTruncated)
{
    std::string bytes = kMagic;
    append_attribute(bytes, "capDate", "string", 4, "2026");
    bytes += "compres";
    const std::string e = error_of(write_bytes("cut.exr", bytes));
    EXPECT_NE(e.find("truncated EXR"), std::string::npos) << e;
}

TEST(ExrStructure, FixedSizeValuesAreWalkedAtTheirOwnSize)
{
    // OpenEXR reads a box2i (int, v3f, …) at its natural size whatever the size field says. A walk
    // that trusted the size field here (1040) would skip the huge attribute OpenEXR reads next
    // (found by fuzz_aov_exr: a 1.5 GB allocation from a 4 kB file).
    std::string bytes = kMagic;
    append_attribute(bytes, "displayWindow", "box2i", 1040, le32s({0, 0, 9, 9}));
    append_attribute(bytes, "pixelAspectRatio", "float", 64, le32s({0x3f800000}));
    append_attribute(bytes, std::string("\x01", 1), "", 0x59300000, "xxxx");
    bytes += std::string(1100, '\0');  // enough bytes for the misread size to look plausible
    const std::string e = error_of(write_bytes("fixed-size-desync.exr", bytes));
    EXPECT_NE(e.find("header attribute '?' claims 1496317952 bytes"), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
}

TEST(ExrStructure, PreviewLargerThanTheFileIsRefused)
{
    // A preview's width × height × 4 bytes are allocated before they are read.
    std::string bytes = kMagic;
    append_attribute(bytes, "preview", "preview", 8, le32s({60000, 60000}));
    bytes += '\0';
    const std::string e = error_of(write_bytes("huge-preview.exr", bytes));
    EXPECT_NE(e.find("a 60000x60000 preview image"), std::string::npos) << e;
}
