#include <facerelight/image.h>

#include <gtest/gtest.h>

using namespace facerelight;

TEST(Image, ChannelLookupAcceptsUsualSpellings)
{
    Image img(4, 3);
    img.add_channel("N.x", PixelType::Half, 1.0f);
    img.add_channel("albedo.red", PixelType::Half, 0.5f);
    img.add_channel("R", PixelType::Half);
    ASSERT_NE(img.find("N", "X"), nullptr);
    EXPECT_EQ(img.find("N", "X")->name(), "N.x");
    ASSERT_NE(img.find("albedo", "R"), nullptr);
    EXPECT_EQ(img.find("albedo", "R")->data()[5], 0.5f);
    EXPECT_NE(img.find("", "R"), nullptr);
    EXPECT_EQ(img.find("N", "Y"), nullptr);
    EXPECT_EQ(img.find("shading", "R"), nullptr);
}

TEST(Image, ChannelsAreCopyOnWrite)
{
    Image a(2, 2);
    a.add_channel("R", PixelType::Float, 1.0f);
    Image b = a;
    b.find("R")->mutable_data()[0] = 7.0f;
    EXPECT_EQ(a.find("R")->data()[0], 1.0f);
    EXPECT_EQ(b.find("R")->data()[0], 7.0f);
}

TEST(Metadata, TypedAccessConverts)
{
    Metadata md;
    md.set_int("i", 3);
    const float v[3] = {1, 2, 3};
    md.set_floats("v", v, 3);
    md.set_string("s", "hello");
    EXPECT_EQ(md.get_int("i"), 3);
    EXPECT_EQ(md.get_float("i"), 3.0f);
    ASSERT_TRUE(md.get_floats("v"));
    EXPECT_EQ(md.get_floats("v")->size(), 3u);
    EXPECT_EQ(md.find("v")->type, "float[3]");
    EXPECT_EQ(md.get_string("s"), "hello");
    EXPECT_FALSE(md.get_int("s"));
    EXPECT_FALSE(md.get_string("missing"));
    md.set_int("i", 4);
    EXPECT_EQ(md.get_int("i"), 4);
    md.erase("i");
    EXPECT_FALSE(md.contains("i"));
}

namespace {

// A 7 × 5 channel holding the box (2, 1)–(4, 3) with pixels 10, 11, …; `outside` elsewhere.
Channel windowed_sample(float outside)
{
    ChannelWindow w;
    w.box = {2, 1, 4, 3};
    w.frame_width = 7;
    w.frame_height = 5;
    w.outside = outside;
    auto pixels = std::make_shared<std::vector<float>>();
    for (int i = 0; i < 9; ++i) pixels->push_back(10.0f + float(i));
    w.pixels = std::shared_ptr<const float>(pixels, pixels->data());
    return Channel("Z", PixelType::Float, std::move(w));
}

}  // namespace

TEST(Image, WindowedChannelReadsAsItsFullPlane)
{
    const Channel ch = windowed_sample(1e30f);
    ASSERT_NE(ch.window(), nullptr);
    EXPECT_EQ(ch.size(), 35u);
    const float* p = ch.data();
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 7; ++x) {
            const bool in = x >= 2 && x <= 4 && y >= 1 && y <= 3;
            const float want = in ? 10.0f + float((y - 1) * 3 + (x - 2)) : 1e30f;
            EXPECT_EQ(p[y * 7 + x], want) << x << "," << y;
        }
    EXPECT_EQ(ch.data(), p);  // built once
}

TEST(Image, WritingAWindowedChannelMakesItFullAndLeavesCopiesAlone)
{
    Image img(7, 5);
    img.add_channel("Z", windowed_sample(0.0f));
    Image copy = img;
    float* z = img.find("Z")->mutable_data();
    EXPECT_EQ(img.find("Z")->window(), nullptr);
    z[0] = 5.0f;
    z[7 * 1 + 2] = 6.0f;
    EXPECT_NE(copy.find("Z")->window(), nullptr);
    EXPECT_EQ(copy.find("Z")->data()[0], 0.0f);
    EXPECT_EQ(copy.find("Z")->data()[7 * 1 + 2], 10.0f);
    EXPECT_EQ(img.find("Z")->data()[7 * 3 + 4], 18.0f);
}

TEST(Image, WindowOutsideItsFrameIsRefused)
{
    ChannelWindow w;
    w.box = {0, 0, 7, 0};  // one column too wide
    w.frame_width = 7;
    w.frame_height = 5;
    w.pixels = std::make_shared<const float>(0.0f);
    EXPECT_THROW(Channel("N.X", PixelType::Half, w), std::exception);
}
