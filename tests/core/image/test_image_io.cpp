#include <facerelight/error.h>
#include <facerelight/image_io.h>

#include "test_data.h"

#include <OpenImageIO/imageio.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <tuple>

using namespace facerelight;
namespace fs = std::filesystem;

namespace {

Image sample_aov_like(int w, int h)
{
    Image img(w, h);
    float* r = img.add_channel("R", PixelType::Half);
    float* z = img.add_channel("Z", PixelType::Float);
    float* px = img.add_channel("P.X", PixelType::Float);
    for (int i = 0; i < w * h; ++i) {
        r[i] = float(i) / float(w * h);
        z[i] = 1e30f;
        px[i] = 1000.0f + float(i) * 0.001f;  // not representable in half
    }
    std::vector<float> sh(27);
    for (int k = 0; k < 27; ++k) sh[std::size_t(k)] = float(k) * 0.25f - 3.0f;
    img.metadata().set_floats("facerelight:sh", sh);
    img.metadata().set_string("facerelight:shBasis", "lambert9");
    img.metadata().set_int("facerelight:aovVersion", 1);
    return img;
}

}  // namespace

TEST(ImageIO, ExrRoundTripKeepsTypesAndAttributes)
{
    const std::string dir = test::scratch_dir();
    const std::string path = dir + "/a.exr";
    Image img = sample_aov_like(37, 19);
    write_image(path, img);
    ImageFileInfo info;
    Image back = read_image(path, {}, &info);
    EXPECT_EQ(info.format, "openexr");
    ASSERT_EQ(back.width(), 37);
    ASSERT_EQ(back.height(), 19);
    ASSERT_NE(back.find("Z"), nullptr);
    EXPECT_EQ(back.find("Z")->type(), PixelType::Float);
    EXPECT_EQ(back.find("R")->type(), PixelType::Half);
    EXPECT_EQ(back.find("Z")->data()[5], 1e30f);
    EXPECT_EQ(back.find("P.X")->data()[100], img.find("P.X")->data()[100]);  // float, exact
    EXPECT_NEAR(back.find("R")->data()[100], img.find("R")->data()[100], 1e-3);
    auto sh = back.metadata().get_floats("facerelight:sh");
    ASSERT_TRUE(sh);
    ASSERT_EQ(sh->size(), 27u);
    EXPECT_EQ((*sh)[26], 26 * 0.25f - 3.0f);
    EXPECT_EQ(back.metadata().get_int("facerelight:aovVersion"), 1);
    // No temporary file left behind.
    int files = 0;
    for (auto& e : fs::directory_iterator(dir)) (void)e, ++files;
    EXPECT_EQ(files, 1);
}

TEST(ImageIO, MissingAndTruncatedFilesThrowOneLine)
{
    const std::string dir = test::scratch_dir();
    EXPECT_THROW(read_image(dir + "/nope.exr"), Error);
    write_image(dir + "/a.exr", sample_aov_like(64, 64));
    {
        std::ifstream in(dir + "/a.exr", std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), {});
        std::ofstream out(dir + "/cut.exr", std::ios::binary);
        out.write(bytes.data(), std::streamsize(bytes.size() / 2));
    }
    try {
        read_image(dir + "/cut.exr");
        FAIL() << "truncated file read without error";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
}

TEST(ImageIO, RefusesOversizeBeforeAllocating)
{
    const std::string dir = test::scratch_dir();
    write_image(dir + "/a.exr", sample_aov_like(64, 64));
    ReadOptions opt;
    opt.max_pixels = 1000;
    EXPECT_THROW(read_image(dir + "/a.exr", opt), Error);
}

TEST(ImageIO, FailedWriteLeavesNothingAndProtectsInputs)
{
    const std::string dir = test::scratch_dir();
    Image img = sample_aov_like(8, 8);
    EXPECT_THROW(write_image(dir + "/missing-folder/a.exr", img), Error);
    write_image(dir + "/in.exr", img);
    WriteOptions wo;
    wo.protected_paths = {dir + "/in.exr"};
    EXPECT_THROW(write_image(dir + "/./in.exr", img, wo), Error);
}

TEST(ImageIO, EightBitOutputQuantises)
{
    const std::string dir = test::scratch_dir();
    Image img(4, 4);
    img.add_channel("R", PixelType::Half, 0.5f);
    img.add_channel("G", PixelType::Half, 1.0f);
    img.add_channel("B", PixelType::Half, 0.0f);
    write_image(dir + "/a.png", img);
    ImageFileInfo info;
    Image back = read_image(dir + "/a.png", {}, &info);
    EXPECT_EQ(info.bits_per_sample, 8);
    EXPECT_NEAR(back.find("R")->data()[0], 128.0f / 255.0f, 1e-6);
    EXPECT_EQ(back.find("G")->data()[0], 1.0f);
}

TEST(ImageIO, WindowedChannelsWriteAsTheirFullPlanes)
{
    // The writer packs a windowed layer from its box and its outside value; the file must hold
    // exactly what the full plane holds (half and float layers, a far outside, a NaN made 0).
    const int w = 41, h = 23;
    const Box2i box{5, 17, 30, 22};  // touches the bottom edge
    auto pixels = std::make_shared<std::vector<float>>();
    for (int i = 0; i < box.width() * box.height(); ++i) pixels->push_back(0.25f + 0.5f * float(i));
    (*pixels)[3] = std::nanf("");
    const std::shared_ptr<const float> shared(pixels, pixels->data());
    Image windowed(w, h);
    windowed.add_channel("R", PixelType::Half, 0.5f);
    for (auto [name, type, outside] :
         {std::tuple{"N.X", PixelType::Half, 0.0f}, std::tuple{"Z", PixelType::Float, 1e30f}}) {
        ChannelWindow win;
        win.box = box;
        win.frame_width = w;
        win.frame_height = h;
        win.outside = outside;
        win.pixels = shared;
        windowed.add_channel(name, Channel(name, type, win));
    }
    Image full = windowed;
    for (Channel& c : full.channels()) c.mutable_data();  // plain planes, same values
    const std::string dir = test::scratch_dir();
    const WriteReport ra = write_image(dir + "/windowed.exr", windowed);
    const WriteReport rb = write_image(dir + "/full.exr", full);
    EXPECT_EQ(ra.nan_samples, 2u);
    EXPECT_EQ(rb.nan_samples, 2u);
    ASSERT_NE(windowed.find("Z")->window(), nullptr);  // the writer did not build the plane
    const Image a = read_image(dir + "/windowed.exr");
    const Image b = read_image(dir + "/full.exr");
    for (const char* name : {"R", "N.X", "Z"}) {
        const float* pa = a.find(name)->data();
        const float* pb = b.find(name)->data();
        for (int i = 0; i < w * h; ++i) ASSERT_EQ(pa[i], pb[i]) << name << " " << i;
    }
    EXPECT_EQ(a.find("Z")->data()[0], 1e30f);
    EXPECT_EQ(a.find("Z")->data()[17 * w + 5], 0.25f);
    EXPECT_EQ(a.find("N.X")->data()[17 * w + 8], 0.0f);  // the NaN
}
