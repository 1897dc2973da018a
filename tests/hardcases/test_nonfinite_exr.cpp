// Family: NaN and Inf anywhere in an input EXR — in R, G, B, A, every AOV layer (albedo, shading,
// N, P, Z, mask, confidence) and in float attributes. The files are written raw through OIIO (our
// own writer would refuse to write them). Policy (image_io.h): on reading, NaN → 0 and ±Inf →
// ±65504, and numeric attributes holding a NaN or an Inf are dropped, each with one warning line;
// so relighting and decomposing such files give finite output everywhere, and the input file is
// left as it was.
#include "hardcase_util.h"

#include "cli_harness.h"
#include "test_data.h"

#include <facerelight/aov.h>
#include <facerelight/image_io.h>
#include <facerelight/relight.h>

#include <OpenImageIO/imageio.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

using namespace facerelight;
using namespace facerelight::hardcase;
using facerelight::test::file_bytes;
using facerelight::test::line_count;
using facerelight::test::list_dir;
using facerelight::test::run_host;

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();

// Writes `img` as a scanline EXR exactly as it is (no clamping), channel types and attributes
// included (float attributes only, which is all these cases need).
void write_raw_exr(const std::string& path, const Image& img)
{
    OIIO::ImageSpec spec(img.width(), img.height(), int(img.channels().size()),
                         OIIO::TypeDesc::HALF);
    spec.channelnames.clear();
    for (const Channel& c : img.channels()) {
        spec.channelnames.push_back(c.name());
        spec.channelformats.push_back(c.type() == PixelType::Float ? OIIO::TypeDesc::FLOAT
                                                                   : OIIO::TypeDesc::HALF);
    }
    for (const Attribute& a : img.metadata().attributes()) {
        auto v = img.metadata().get_floats(a.name);
        if (a.type.rfind("float", 0) == 0 && v)
            spec.attribute(a.name, OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, int(v->size())),
                           v->data());
        else if (a.strings.size() == 1)
            spec.attribute(a.name, a.strings[0]);
        else if (a.type == "int")
            spec.attribute(a.name, *img.metadata().get_int(a.name));
    }
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out && out->open(path, spec));
    const std::size_t n = img.pixel_count(), nch = img.channels().size();
    std::vector<float> buf(n * nch);
    for (std::size_t c = 0; c < nch; ++c)
        for (std::size_t i = 0; i < n; ++i) buf[i * nch + c] = img.channels()[c].data()[i];
    ASSERT_TRUE(out->write_image(OIIO::TypeFloat, buf.data()));
    ASSERT_TRUE(out->close());
}

Image face_aov()
{
    SyntheticAovOptions so;
    so.width = so.height = 64;
    return make_synthetic_aov(so);
}

// Three face pixels of the synthetic face (the centre row).
std::vector<std::size_t> face_pixels(const Image& aov)
{
    const std::size_t row = std::size_t(aov.height() / 2) * std::size_t(aov.width());
    return {row + std::size_t(aov.width() / 2) - 3, row + std::size_t(aov.width() / 2),
            row + std::size_t(aov.width() / 2) + 5};
}

void poison(Image& img, const std::string& channel, const std::vector<std::size_t>& at)
{
    float* p = img.find(channel)->mutable_data();
    p[at[0]] = kNaN;
    p[at[1]] = kInf;
    p[at[2]] = -kInf;
}

// Output of the host, read without any replacement: what the file really holds.
Image read_raw(const std::string& path)
{
    ReadOptions ro;
    ro.replace_non_finite = false;
    return read_image(path, ro);
}

}  // namespace

TEST(NonFiniteExr, ReadReplacesNonFiniteSamplesAndDropsAttributesWithAWarning)
{
    const std::string dir = test::scratch_dir();
    Image aov = face_aov();
    const auto at = face_pixels(aov);
    poison(aov, "N.X", at);
    poison(aov, "Z", at);
    const float bad[3] = {kNaN, 1.0f, 2.0f};
    aov.metadata().set_floats("facerelight:pose", bad, 3);
    write_raw_exr(dir + "/bad.exr", aov);

    const Image raw = read_raw(dir + "/bad.exr");
    EXPECT_TRUE(std::isnan(raw.find("N.X")->data()[at[0]]));
    ImageFileInfo info;
    const Image img = read_image(dir + "/bad.exr", {}, &info);
    EXPECT_TRUE(all_finite(img));
    EXPECT_EQ(img.find("N.X")->data()[at[0]], 0.0f);
    EXPECT_EQ(img.find("N.X")->data()[at[1]], 65504.0f);
    EXPECT_EQ(img.find("Z")->data()[at[2]], -65504.0f);
    EXPECT_EQ(img.find("Z")->data()[0], 1e30f);  // a finite far depth is kept as it is
    EXPECT_FALSE(img.metadata().contains("facerelight:pose"));
    EXPECT_EQ(info.non_finite_samples, 6u);
    ASSERT_EQ(info.warnings.size(), 2u);
    EXPECT_NE(info.warnings[0].find("N.X"), std::string::npos) << info.warnings[0];
    EXPECT_NE(info.warnings[1].find("facerelight:pose"), std::string::npos) << info.warnings[1];
}

TEST(NonFiniteExr, RelightOfAFilePoisonedInAnyLayerIsFiniteEverywhere)
{
    const std::string dir = test::scratch_dir();
    const Image base = face_aov();
    const auto at = face_pixels(base);
    const std::string scene = dir + "/shadows.json";
    std::ofstream(scene) << R"({"lights": [{"type": "directional", "azimuth": 40, "elevation": 30,)"
                         << R"( "shadows": {"softness": 2}, "specular": {"intensity": 0.5}},)"
                         << R"( {"type": "point", "position": [40, 40, 60], "intensity": 0.5}]})";
    for (const char* ch : {"R", "G", "B", "A", "albedo.R", "shading.G", "N.X", "N.Z", "P.Z", "Z",
                           "mask.A", "confidence.Y"}) {
        SCOPED_TRACE(ch);
        Image aov = base;
        poison(aov, ch, at);
        const std::string in = dir + "/poisoned.exr", out = dir + "/out.exr";
        write_raw_exr(in, aov);
        const std::string before = file_bytes(in);
        for (const std::vector<std::string>& cmd :
             {std::vector<std::string>{"--relight", "rembrandt"},
              std::vector<std::string>{"--relight:mode=ratio", "loop"},
              std::vector<std::string>{"--scene", scene}}) {
            std::vector<std::string> args = {in};
            args.insert(args.end(), cmd.begin(), cmd.end());
            args.insert(args.end(), {"-o", out});
            const auto r = run_host(args);
            ASSERT_EQ(r.status, 0) << r.err;
            EXPECT_NE(r.err.find(std::string("non-finite samples in ") + ch), std::string::npos)
                << r.err;
            const Image lit = read_raw(out);
            EXPECT_TRUE(all_finite(lit)) << cmd[0];
            for (const char* c : {"R", "G", "B"}) {
                EXPECT_TRUE(channel_within(lit, c, 0.0f, 65504.0f));
            }
        }
        EXPECT_EQ(file_bytes(in), before) << "the input was modified";
    }
}

TEST(NonFiniteExr, NonFiniteAttributesAreDroppedAndNeverWritten)
{
    const std::string dir = test::scratch_dir();
    Image aov = face_aov();
    std::vector<float> sh(27, 0.5f);
    sh[4] = kNaN;
    aov.metadata().set_floats("facerelight:sh", sh);
    const float pose[3] = {kInf, 0.0f, 0.0f};
    aov.metadata().set_floats("facerelight:pose", pose, 3);
    std::vector<float> cam(12, 1.0f);
    cam[11] = -kInf;
    aov.metadata().set_floats("facerelight:camera", cam);
    aov.metadata().set_float("facerelight:shCondition", kNaN);
    write_raw_exr(dir + "/attrs.exr", aov);
    // Relight with a strength < 1 mixes in the old facerelight:sh: dropped, so the new light is
    // used unmixed — and every attribute written is finite.
    auto r = run_host({dir + "/attrs.exr", "--relight:strength=0.5", "loop", "-o", dir + "/o.exr"});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("facerelight:sh"), std::string::npos) << r.err;
    const Image lit = read_raw(dir + "/o.exr");
    EXPECT_TRUE(all_finite(lit));
    EXPECT_TRUE(lit.metadata().contains("facerelight:sh"));
    EXPECT_FALSE(lit.metadata().contains("facerelight:pose"));
    // --relight-from a file whose lighting is not finite: a clean one-line error, no output.
    r = run_host({dir + "/o.exr", "--relight-from", dir + "/attrs.exr", "-o", dir + "/p.exr"});
    EXPECT_NE(r.status, 0);
    EXPECT_EQ(line_count(r.err.substr(r.err.find("facerelight: error: "))), 1) << r.err;
    EXPECT_NE(r.err.find("facerelight:sh"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/p.exr"));
}

TEST(NonFiniteExr, DecomposeOfAFloatPhotoWithNaNAndInfIsFinite)
{
    FR_REQUIRE_SHARED(photo_path, "data/faces/lfpw_image_0001.png");
    FR_REQUIRE_SHARED(pts, "data/faces/lfpw_image_0001.pts");
    FR_REQUIRE_SHARED(model, "models/sfm/sfm_shape_3448.bin");
    const std::string dir = test::scratch_dir();
    Image photo = load_photo(photo_path);
    for (const char* c : {"R", "G", "B"}) photo.find(c)->set_type(PixelType::Float);
    const Landmarks lm = read_pts(pts, 1);
    const std::size_t nose =
        std::size_t(lm[30].y()) * std::size_t(photo.width()) + std::size_t(lm[30].x());
    poison(photo, "R", {nose, nose + 1, nose + 2});
    poison(photo, "G", {nose + 3 * std::size_t(photo.width()), 0, 1});
    const std::string in = dir + "/photo.exr";
    write_raw_exr(in, photo);
    const std::string before = file_bytes(in);
    std::string first;
    for (const char* threads : {"1", "2"}) {
        const std::string out = dir + "/aov" + threads + ".exr";
        const auto r =
            run_host({"--threads", threads, in, "--decompose:landmarks=" + pts, "-o", out});
        ASSERT_EQ(r.status, 0) << r.err;
        EXPECT_NE(r.err.find("non-finite samples in R, G"), std::string::npos) << r.err;
        const Image aov = read_raw(out);
        EXPECT_TRUE(all_finite(aov));
        EXPECT_TRUE(channel_within(aov, "confidence.Y", 0.0f, 1.0f));
        if (first.empty())
            first = out;
        else
            EXPECT_TRUE(bit_identical(read_raw(first), aov)) << "--threads 1 vs 2";
    }
    EXPECT_EQ(file_bytes(in), before);
}
