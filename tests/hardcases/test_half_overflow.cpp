// Family: half-float overflow on output. The AOV layers R,G,B (of an 8/16-bit input), albedo,
// shading, N, mask and confidence are half: a value above 65504 would be written as Inf, which the
// format allows but the contract (finite everywhere, DESIGN §5) does not. Policy: the EXR write
// path clamps to ±65504 (the largest finite half) and writes NaN as 0, with a warning naming the
// channels; float channels keep their values (only ±Inf → ±FLT_MAX).
#include "hardcase_util.h"

#include "cli_harness.h"
#include "test_data.h"

#include <facerelight/image_io.h>
#include <facerelight/relight.h>

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <fstream>
#include <limits>

using namespace facerelight;
using namespace facerelight::hardcase;
using facerelight::test::line_count;
using facerelight::test::list_dir;
using facerelight::test::run_host;

TEST(HalfOverflow, WriteClampsHalfChannelsToTheLargestFiniteHalf)
{
    const float inf = std::numeric_limits<float>::infinity();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const std::vector<float> values = {1e5f,     -1e6f, inf,   -inf,    nan,   65504.0f,
                                       65519.0f, 1e-8f, 6e-8f, 3.0e38f, -0.0f, 1.0f};
    Image img(int(values.size()), 1);
    std::copy(values.begin(), values.end(), img.add_channel("shading.R", PixelType::Half));
    std::copy(values.begin(), values.end(), img.add_channel("P.Z", PixelType::Float));
    const std::string path = test::scratch_dir() + "/overflow.exr";
    const WriteReport rep = write_image(path, img);
    const Image back = read_image(path, ReadOptions{1 << 28, false});
    const float* h = back.find("shading.R")->data();
    const float* f = back.find("P.Z")->data();
    const std::vector<float> half_expect = {65504.0f, -65504.0f, 65504.0f, -65504.0f,
                                            0.0f,     65504.0f,  65504.0f};
    for (std::size_t i = 0; i < half_expect.size(); ++i) {
        EXPECT_EQ(h[i], half_expect[i]) << i;
    }
    EXPECT_EQ(h[9], 65504.0f);
    for (std::size_t i = 0; i < values.size(); ++i) {
        EXPECT_TRUE(std::isfinite(h[i])) << i;
        EXPECT_TRUE(std::isfinite(f[i])) << i;
    }
    // Half denormals survive as denormals (or 0), never as Inf/NaN; ordinary values are exact.
    EXPECT_GE(h[7], 0.0f);
    EXPECT_LT(h[7], 1e-7f);
    EXPECT_NEAR(h[8], 6e-8f, 1e-8f);
    EXPECT_EQ(h[11], 1.0f);
    // Float: finite values untouched, ±Inf → ±FLT_MAX, NaN → 0.
    EXPECT_EQ(f[0], 1e5f);
    EXPECT_EQ(f[1], -1e6f);
    EXPECT_EQ(f[2], FLT_MAX);
    EXPECT_EQ(f[3], -FLT_MAX);
    EXPECT_EQ(f[4], 0.0f);
    EXPECT_EQ(f[9], 3.0e38f);
    // Reported: 6 half samples clamped (1e5, −1e6, ±Inf, 65519, 3e38) and the float channel's
    // two infinities, and one NaN per channel.
    EXPECT_EQ(rep.clamped_samples, 6u + 2u);
    EXPECT_EQ(rep.nan_samples, 2u);
    ASSERT_EQ(rep.warnings.size(), 2u);
    for (const auto& w : rep.warnings) {
        EXPECT_EQ(w.find('\n'), std::string::npos);
        EXPECT_NE(w.find("shading.R"), std::string::npos) << w;
    }
}

TEST(HalfOverflow, CliRelightWithAHugeLightWritesFiniteHalvesAndWarns)
{
    const std::string dir = test::scratch_dir();
    SyntheticAovOptions so;
    so.width = so.height = 64;
    const std::string in = dir + "/face.exr";
    write_image(in, make_synthetic_aov(so));
    const std::string scene = dir + "/huge.json";
    std::ofstream(scene) << R"({"lights": [{"type": "directional", "azimuth": 20, "elevation": 20,)"
                         << R"( "intensity": 1000000, "color": [1000000, 1000000, 1000000]}]})";
    std::string first;
    for (const char* threads : {"1", "2"}) {
        const std::string out = dir + "/lit" + threads + ".exr";
        const auto r = run_host({"--threads", threads, in, "--scene", scene, "-o", out});
        ASSERT_EQ(r.status, 0) << r.err;
        EXPECT_NE(r.err.find("facerelight: warning: "), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("clamped"), std::string::npos) << r.err;
        EXPECT_EQ(r.err.find("error"), std::string::npos) << r.err;
        const Image lit = read_image(out, ReadOptions{1 << 28, false});
        EXPECT_TRUE(all_finite(lit));
        for (const char* c : {"R", "G", "B", "shading.R"})
            EXPECT_TRUE(channel_within(lit, c, -65504.0f, 65504.0f)) << c;
        EXPECT_EQ(
            *std::max_element(lit.find("R")->data(), lit.find("R")->data() + lit.pixel_count()),
            65504.0f);
        if (first.empty()) {
            first = out;
        } else {
            EXPECT_TRUE(bit_identical(read_image(first), lit)) << "--threads 1 vs 2";
        }
    }
    EXPECT_EQ(list_dir(dir).size(), 4u);  // face.exr, huge.json, lit1.exr, lit2.exr: no temp file
}
