// The AOV EXR of DESIGN §5 through a file: every channel and attribute, per-channel pixel types,
// checked access naming what is missing, several faces, and survival through oiiotool.
#include "test_data.h"

#include <facerelight/aov.h>
#include <facerelight/error.h>
#include <facerelight/image_io.h>
#include <facerelight/relight.h>

#include <gtest/gtest.h>

#include <cstdlib>

using namespace facerelight;

namespace {

// A full AOV image as the decomposition writes it (synthetic face, every layer and attribute),
// plus a second face and plate metadata.
Image full_aov()
{
    SyntheticAovOptions o;
    o.width = 64;
    o.height = 48;
    Image img = make_synthetic_aov(o);
    Metadata& md = img.metadata();
    md.set_int("facerelight:aovVersion", 1);
    md.set_string("facerelight:shBasis", kShBasisName);
    md.set_string("facerelight:workingSpace", "Linear Rec.709 (sRGB)");
    const float camera[12] = {0.6f,  0.02f, 0.0f, 32.0f, 0.02f, -0.6f,
                              0.03f, 24.0f, 0.0f, 0.03f, 0.6f,  0.0f};
    md.set_floats("facerelight:camera", camera, 12);
    std::vector<float> lm(136);
    for (int i = 0; i < 136; ++i) lm[std::size_t(i)] = 10.0f + 0.25f * float(i);
    md.set_floats("facerelight:landmarks", lm);
    const float pose[3] = {12.5f, -3.0f, 1.0f};
    md.set_floats("facerelight:pose", pose, 3);
    md.set_string(
        "facerelight:fit",
        R"({"rms_px":1.5,"iterations":5,"lambda":8,"shape":[],"expression":[],"timings_ms":{}})");
    md.set_float("facerelight:shCondition", 1234.5f);
    md.set_string("facerelight:version", "test");
    md.set_string("Copyright", "plate owner");  // OpenEXR "owner" (OIIO names it Copyright)
    md.set_float("framesPerSecond", 24.0f);
    // Face 2: the same layers with the "face2." prefix.
    for (const char* layer : {"albedo", "shading", "N", "P", "mask", "confidence"})
        for (const auto& c : std::vector<Channel>(img.channels()))
            if (c.name().rfind(std::string(layer) + ".", 0) == 0)
                img.add_channel("face2." + c.name(), c);
    img.add_channel("face2.Z", *img.find("Z"));
    ShLight second;
    second.at(0, 0) = 0.5f;
    aov::set_sh(img, 2, second);
    return img;
}

bool have_oiiotool()
{
    return std::system("oiiotool --version >/dev/null 2>&1") == 0;
}

}  // namespace

TEST(Aov, NamesFollowTheContract)
{
    EXPECT_EQ(aov::channel(1, "albedo", "R"), "albedo.R");
    EXPECT_EQ(aov::channel(2, "albedo", "R"), "face2.albedo.R");
    EXPECT_EQ(aov::channel(1, "Z", ""), "Z");
    EXPECT_EQ(aov::channel(3, "Z", ""), "face3.Z");
    EXPECT_EQ(aov::attribute(1, "sh"), "facerelight:sh");
    EXPECT_EQ(aov::attribute(2, "sh"), "facerelight:face2:sh");
}

TEST(Aov, RoundTripOfEveryChannelAndAttribute)
{
    const std::string path = test::scratch_dir() + "/aov.exr";
    const Image img = full_aov();
    write_image(path, img);
    const Image back = read_image(path);
    ASSERT_EQ(back.channels().size(), img.channels().size());
    for (const Channel& c : img.channels()) {
        const Channel* b = back.find(c.name());
        ASSERT_NE(b, nullptr) << c.name();
        EXPECT_EQ(b->type(), c.type()) << c.name();
        for (std::size_t i = 0; i < c.size(); ++i) {
            const float tol = c.type() == PixelType::Float
                                  ? 0.0f
                                  : 1e-3f * std::max(1.0f, std::fabs(c.data()[i]));
            ASSERT_NEAR(b->data()[i], c.data()[i], tol) << c.name() << " pixel " << i;
        }
    }
    // DESIGN §5 types: P and Z float, the rest half.
    for (const char* f : {"P.X", "P.Y", "P.Z", "Z"})
        EXPECT_EQ(back.find(f)->type(), PixelType::Float) << f;
    for (const char* h : {"albedo.R", "shading.G", "N.Z", "mask.A", "confidence.Y"})
        EXPECT_EQ(back.find(h)->type(), PixelType::Half) << h;
    for (const auto& a : img.metadata().attributes()) {
        if (a.strings.size() == 1) {
            EXPECT_EQ(back.metadata().get_string(a.name), a.strings[0]) << a.name;
        } else {
            EXPECT_EQ(back.metadata().get_floats(a.name), img.metadata().get_floats(a.name))
                << a.name;
        }
    }
    EXPECT_EQ(back.metadata().get_int("facerelight:aovVersion"), 1);
    EXPECT_EQ(aov::get_sh(back, 1), aov::get_sh(img, 1));
    EXPECT_EQ(aov::get_sh(back, 2).at(0, 0), 0.5f);
    EXPECT_EQ(aov::face_count(back), 2);
}

TEST(Aov, MissingLayersAndAttributesAreNamed)
{
    Image img = full_aov();
    img.set_source_path("shot.exr");
    img.remove_channel("N.Y");
    try {
        aov::face_layers(img, 1, aov::kNormals);
        FAIL() << "no error for a missing N.Y";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("shot.exr: missing layer N (N.X, N.Y, N.Z)"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_NO_THROW(aov::face_layers(img, 1, aov::kAlbedo | aov::kShading));
    img.metadata().erase("facerelight:sh");
    EXPECT_THROW(aov::get_sh(img, 1), Error);
    const float bad[5] = {1, 2, 3, 4, 5};
    img.metadata().set_floats("facerelight:sh", bad, 5);
    EXPECT_THROW(aov::get_sh(img, 1), Error);
}

TEST(Aov, LowercaseAndColourNamedComponentsAreAccepted)
{
    Image img = full_aov();
    for (auto& c : img.channels()) {
        if (c.name() == "N.X") c.set_name("N.x");
        if (c.name() == "N.Y") c.set_name("N.green");
        if (c.name() == "albedo.R") c.set_name("albedo.r");
    }
    const auto L = aov::face_layers(img, 1, aov::kNormals | aov::kAlbedo);
    EXPECT_NE(L.normal[0], nullptr);
    EXPECT_NE(L.normal[1], nullptr);
    EXPECT_NE(L.albedo[0], nullptr);
}

TEST(Aov, ShAttributeSurvivesOiiotool)
{
    if (!have_oiiotool()) GTEST_SKIP() << "oiiotool not installed";
    const std::string dir = test::scratch_dir();
    write_image(dir + "/in.exr", full_aov());
    ASSERT_EQ(std::system(("oiiotool " + dir + "/in.exr -o " + dir + "/copy.exr").c_str()), 0);
    ASSERT_EQ(
        std::system(("oiiotool " + dir + "/in.exr --ch R,G,B -o " + dir + "/rgb.exr").c_str()), 0);
    const ShLight want = aov::get_sh(read_image(dir + "/in.exr"), 1);
    for (const char* f : {"copy.exr", "rgb.exr"}) {
        const Image img = read_image(dir + "/" + f);
        EXPECT_EQ(aov::get_sh(img, 1), want) << f;
        EXPECT_EQ(img.metadata().get_floats("facerelight:landmarks")->size(), 136u) << f;
        EXPECT_EQ(img.metadata().get_floats("facerelight:camera")->size(), 12u) << f;
        EXPECT_EQ(img.metadata().get_floats("facerelight:pose")->size(), 3u) << f;
    }
    // A plain oiiotool copy keeps every layer (as float: oiiotool converts on a plain copy).
    EXPECT_NE(read_image(dir + "/copy.exr").find("face2.N.X"), nullptr);
}
