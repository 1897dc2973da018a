// The Extended Yale B protocol on the shared data (docs/REFERENCE_FIGURES.md): Algorithm 1 with
// photometric-stereo normals must land on the reference figures; the default must beat it.
#include <facerelight/albedo.h>

#include <gtest/gtest.h>

#include "test_data.h"
#include "yale_protocol.h"

using namespace facerelight;

TEST(AlbedoYale, YaleB01LandsOnTheReferenceFigures)
{
    FR_REQUIRE_SHARED(dir, "data/multilight/lights.csv");
    const std::string data = dir.substr(0, dir.size() - std::string("/lights.csv").size());
    const yale::Subject s = yale::load_subject(data, "yaleB01", yale::read_lights(dir));
    EXPECT_EQ(s.lights.size(), 29u);
    // REFERENCE_FIGURES.md, yaleB01 row.
    EXPECT_NEAR(yale::identity_error(s), 0.1229, 0.0005);
    const yale::RelightError ps = yale::relight_error(s, s.ps_albedo.data());
    EXPECT_NEAR(ps.sh9, 0.0377, 0.0005);
    EXPECT_NEAR(ps.exact, 0.0361, 0.0005);
    // The reference script's Algorithm 1 updates the albedo twice: iterations = 1 here.
    AlbedoOptions thesis;
    thesis.method = AlbedoMethod::Thesis;
    thesis.iterations = 1;
    const yale::RelightError a1 =
        yale::relight_error(s, yale::albedo_on_ps_normals(s, thesis).data());
    EXPECT_NEAR(a1.sh9, 0.0754, 0.0005);
    EXPECT_NEAR(a1.exact, 0.0743, 0.0005);
    // The appendix's loop (iterations = 2) lands within 0.001 of it.
    thesis.iterations = 2;
    const double a2 = yale::relight_error(s, yale::albedo_on_ps_normals(s, thesis).data()).sh9;
    EXPECT_NEAR(a2, 0.0754, 0.001);
    // The default is measurably better (bench/yale: 0.070).
    const double d =
        yale::relight_error(s, yale::albedo_on_ps_normals(s, AlbedoOptions{}).data()).sh9;
    EXPECT_LT(d, a2 - 0.003);
}
