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
