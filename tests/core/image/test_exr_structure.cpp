// EXR files that break OpenEXR or OIIO before our own checks could run: tiled files (OIIO 2.4's
// read_scanlines dies of SIGFPE on them), header attributes that claim more bytes than the file
// holds (OpenEXR allocates the claim first: 1.8 GB for a 1 kB file, found by fuzz_aov_exr), and
// data windows beyond the pixel limit (refused before OpenEXR sizes its offset tables).
#include <facerelight/error.h>
#include <facerelight/image_io.h>

#include "exr_bytes.h"
#include "test_data.h"

#include <OpenEXR/ImfRgba.h>
#include <OpenEXR/ImfTiledRgbaFile.h>
#include <OpenImageIO/imageio.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

using namespace facerelight;

namespace {

// x + 100 y + 10000 c: exact in float, different everywhere.
float sample(int x, int y, int c)
{
    return float(x + 100 * y + 10000 * c);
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

const std::string kMagic = test::exr_magic();

std::string file_bytes_of(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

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
    test::exr_attribute(bytes, "capDate", "string", 4, "2026");
    test::exr_attribute(bytes, "blob", "opaqueThing", 0x70000000, "xxxx");
    bytes += '\0';
    const std::string e = error_of(write_bytes("huge-attribute.exr", bytes));
    EXPECT_NE(e.find("header attribute 'blob' claims 1879048192 bytes"), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
}

TEST(ExrStructure, DataWindowAboveTheLimitIsRefusedFromTheHeader)
{
    std::string bytes = kMagic;
    test::exr_attribute(bytes, "dataWindow", "box2i", 16, test::le32s({0, 0, 99999, 99999}));
    bytes += '\0';
    const std::string e = error_of(write_bytes("huge-window.exr", bytes));
    EXPECT_NE(e.find("100000x100000 pixels is above the limit"), std::string::npos) << e;

    std::string empty = kMagic;
    test::exr_attribute(empty, "dataWindow", "box2i", 16, test::le32s({10, 0, 0, 5}));
    empty += '\0';
    const std::string e2 = error_of(write_bytes("empty-window.exr", empty));
    EXPECT_NE(e2.find("empty data window"), std::string::npos) << e2;
}

TEST(ExrStructure, HeaderCutShortIsTruncated)
{
    std::string bytes = kMagic;
    test::exr_attribute(bytes, "capDate", "string", 4, "2026");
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
    test::exr_attribute(bytes, "displayWindow", "box2i", 1040, test::le32s({0, 0, 9, 9}));
    test::exr_attribute(bytes, "pixelAspectRatio", "float", 64, test::le32s({0x3f800000}));
    test::exr_attribute(bytes, std::string("\x01", 1), "", 0x59300000, "xxxx");
    bytes += std::string(1100, '\0');  // enough bytes for the misread size to look plausible
    const std::string e = error_of(write_bytes("fixed-size-desync.exr", bytes));
    EXPECT_NE(e.find("header attribute '\\x01' claims 1496317952 bytes"), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
}

TEST(ExrStructure, PreviewLargerThanTheFileIsRefused)
{
    // A preview's width × height × 4 bytes are allocated before they are read.
    std::string bytes = kMagic;
    test::exr_attribute(bytes, "preview", "preview", 8, test::le32s({60000, 60000}));
    bytes += '\0';
    const std::string e = error_of(write_bytes("huge-preview.exr", bytes));
    EXPECT_NE(e.find("a 60000x60000 preview image"), std::string::npos) << e;
}

namespace {

// A 70 × 150 RGB half image (rows span several chunks of every compression), written by OIIO.
std::string write_oiio_exr(const std::string& dir, const std::string& name,
                           const std::string& compression, int tile = 0)
{
    const int w = 70, h = 150;
    OIIO::ImageSpec spec(w, h, 3, OIIO::TypeHalf);
    spec.attribute("compression", compression);
    if (tile) spec.tile_width = spec.tile_height = tile;
    std::vector<float> pixels(std::size_t(w) * h * 3);
    for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = float(i % 997) / 997.0f;
    const std::string path = dir + "/" + name;
    auto out = OIIO::ImageOutput::create(path);
    EXPECT_TRUE(out && out->open(path, spec));
    EXPECT_TRUE(out->write_image(OIIO::TypeFloat, pixels.data()));
    out->close();
    return path;
}

// A tiled mip-map or rip-map written by OpenEXR itself (OIIO writes no rip-maps).
std::string write_levels(const std::string& dir, const std::string& name, Imf::LevelMode mode,
                         Imf::LevelRoundingMode round)
{
    const int w = 70, h = 150;
    const std::string path = dir + "/" + name;
    Imf::TiledRgbaOutputFile out(path.c_str(), w, h, 16, 16, mode, round, Imf::WRITE_RGBA);
    for (int ly = 0; ly < out.numYLevels(); ++ly)
        for (int lx = 0; lx < out.numXLevels(); ++lx) {
            if (mode == Imf::MIPMAP_LEVELS && lx != ly) continue;
            const int lw = out.levelWidth(lx), lh = out.levelHeight(ly);
            std::vector<Imf::Rgba> px(std::size_t(lw) * lh, Imf::Rgba(0.25f, 0.5f, 0.75f, 1.0f));
            out.setFrameBuffer(px.data(), 1, std::size_t(lw));
            out.writeTiles(0, out.numXTiles(lx) - 1, 0, out.numYTiles(ly) - 1, lx, ly);
        }
    return path;
}

}  // namespace

TEST(ExrChunks, EveryCompressionAndTileLayoutPassesTheChunkCheck)
{
    // The chunk counts the check computes (scan lines per chunk of each compression, tiles per
    // level of each level and rounding mode) must be OpenEXR's: a miscount refuses valid files.
    const std::string dir = test::scratch_dir();
    std::vector<std::string> files;
    for (const char* c :
         {"none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab"})
        files.push_back(write_oiio_exr(dir, std::string(c) + ".exr", c));
    files.push_back(write_oiio_exr(dir, "tiled.exr", "zip", 16));
    files.push_back(write_levels(dir, "mip-down.exr", Imf::MIPMAP_LEVELS, Imf::ROUND_DOWN));
    files.push_back(write_levels(dir, "mip-up.exr", Imf::MIPMAP_LEVELS, Imf::ROUND_UP));
    files.push_back(write_levels(dir, "rip-down.exr", Imf::RIPMAP_LEVELS, Imf::ROUND_DOWN));
    files.push_back(write_levels(dir, "rip-up.exr", Imf::RIPMAP_LEVELS, Imf::ROUND_UP));
    for (const std::string& f : files) {
        SCOPED_TRACE(f);
        Image img;
        ASSERT_NO_THROW(img = read_image(f));
        EXPECT_EQ(img.width(), 70);
        EXPECT_EQ(img.height(), 150);
    }
}

TEST(ExrChunks, FilesCutShortAreRefusedBeforeTheirPixelsAreAllocated)
{
    const std::string dir = test::scratch_dir();
    for (const auto& [name, tile] :
         {std::pair<const char*, int>{"zip.exr", 0}, {"tiled.exr", 16}}) {
        const std::string whole = file_bytes_of(write_oiio_exr(dir, name, "zip", tile));
        // In the offset table, in the middle of the pixel data, one byte short.
        for (std::size_t keep : {whole.size() / 20, whole.size() / 2, whole.size() - 1}) {
            SCOPED_TRACE(std::string(name) + " cut at " + std::to_string(keep));
            const std::string e = error_of(write_bytes("cut.exr", whole.substr(0, keep)));
            EXPECT_NE(e.find("truncated EXR"), std::string::npos) << e;
            EXPECT_EQ(e.find('\n'), std::string::npos) << e;
        }
    }
    // A file whose writer died before it wrote its offset table (OpenEXR writes it last): the
    // table of a 150-line uncompressed file (150 chunks) is where an entry points 1200 bytes on.
    std::string bytes = file_bytes_of(write_oiio_exr(dir, "none.exr", "none"));
    std::size_t table = 0;
    for (std::size_t p = 8; p + 8 <= bytes.size() && !table; ++p) {
        std::uint64_t v = 0;
        for (int k = 7; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(bytes[p + k]);
        if (v == p + 8 * 150) table = p;
    }
    ASSERT_NE(table, 0u);
    ASSERT_NO_THROW(read_image(write_bytes("whole.exr", bytes)));
    std::fill(bytes.begin() + long(table), bytes.begin() + long(table + 8 * 150), '\0');
    const std::string e = error_of(write_bytes("no-table.exr", bytes));
    EXPECT_NE(e.find("incomplete EXR: chunk 1 of 150 was never written"), std::string::npos) << e;
}

TEST(ExrChunks, HeaderOnlyChannelBombsCostNothing)
{
    // 1024 channels of 1024 x 1024 in a 20 kB header: 4 GiB of planes for a file that holds no
    // pixel. Refused at its missing offset table, before any allocation.
    const std::string bomb = write_bytes("bomb.exr", test::exr_header(1024, 1024, 1024));
    std::string e = error_of(bomb);
    EXPECT_NE(e.find("truncated EXR: the file ends inside its table of chunk offsets"),
              std::string::npos)
        << e;
    // 64 channels of 16384 x 8192 (a valid file of them compresses to 16 MB): 2^33 samples, above
    // the default limit of 2^31, refused from the header (the pixels are at their limit, 2^27).
    e = error_of(write_bytes("wide.exr", test::exr_header(16384, 8192, 64)));
    EXPECT_NE(e.find("16384x8192 pixels of 64 channels is above the limit of 2147483648 samples"),
              std::string::npos)
        << e;
    // The limit applies to any format, after the header is read; a smaller one is an option.
    const std::string ok = write_oiio_exr(test::scratch_dir(), "small.exr", "zip");
    ReadOptions ro;
    ro.max_samples = 70 * 150 * 3 - 1;
    try {
        read_image(ok, ro);
        ADD_FAILURE() << "no error";
    } catch (const Error& err) {
        EXPECT_NE(std::string(err.what()).find("70x150 pixels of 3 channels is above the limit"),
                  std::string::npos)
            << err.what();
    }
    ro.max_samples = 70 * 150 * 3;
    EXPECT_NO_THROW(read_image(ok, ro));
}

TEST(ExrChunks, MultiPartFilesGiveTheirFirstPartWithAWarning)
{
    const std::string path = test::scratch_dir() + "/parts.exr";
    // (The parts of a multi-part file share their display window.)
    OIIO::ImageSpec specs[2] = {OIIO::ImageSpec(8, 4, 3, OIIO::TypeHalf),
                                OIIO::ImageSpec(8, 4, 1, OIIO::TypeFloat)};
    specs[0].attribute("oiio:subimagename", "beauty");
    specs[1].attribute("oiio:subimagename", "depth");
    {
        auto out = OIIO::ImageOutput::create(path);
        ASSERT_TRUE(out && out->open(path, 2, specs));
        std::vector<float> a(8 * 4 * 3, 0.5f), b(8 * 4, 2.0f);
        ASSERT_TRUE(out->write_image(OIIO::TypeFloat, a.data()));
        ASSERT_TRUE(out->open(path, specs[1], OIIO::ImageOutput::AppendSubimage));
        ASSERT_TRUE(out->write_image(OIIO::TypeFloat, b.data()));
        out->close();
    }
    ImageFileInfo info;
    const Image img = read_image(path, {}, &info);
    EXPECT_EQ(img.width(), 8);
    ASSERT_EQ(info.warnings.size(), 1u);
    EXPECT_NE(info.warnings[0].find("multi-part OpenEXR file of 2 parts: only its first part"),
              std::string::npos)
        << info.warnings[0];
    const std::string whole = file_bytes_of(path);
    const std::string e = error_of(write_bytes("cut-parts.exr", whole.substr(0, whole.size() / 2)));
    EXPECT_NE(e.find("EXR"), std::string::npos) << e;
}
