// Family: determinism on the command line (DESIGN §5). The same photo and .pts decomposed, then
// relit by a style and by a scene with cast shadows and a specular lobe, with --threads 1 and
// --threads 2, and twice with the same count: the EXR pixel data and facerelight:sh must be
// bit-identical; only the timing fields of facerelight:fit and OIIO's DateTime may differ.
#include "hardcase_util.h"

#include "cli_harness.h"
#include "test_data.h"

#include <facerelight/aov.h>
#include <facerelight/image_io.h>

#include <gtest/gtest.h>

#include <fstream>

using namespace facerelight;
using namespace facerelight::hardcase;
using facerelight::test::run_host;

TEST(CliThreads, DecomposeAndRelightAreBitIdenticalForAnyThreadCount)
{
    FR_REQUIRE_SHARED(photo, "data/faces/lfpw_image_0001.png");
    FR_REQUIRE_SHARED(pts, "data/faces/lfpw_image_0001.pts");
    FR_REQUIRE_SHARED(model, "models/sfm/sfm_shape_3448.bin");
    const std::string dir = test::scratch_dir();
    const std::string scene = dir + "/scene.json";
    std::ofstream(scene)
        << R"({"lights": [{"type": "directional", "azimuth": -35, "elevation": 25,)"
        << R"( "intensity": 1.2, "shadows": {"softness": 3},)"
        << R"( "specular": {"intensity": 0.3, "roughness": 0.35}},)"
        << R"( {"type": "sh", "sh": [0.3,0,0,0,0,0,0,0,0, 0.3,0,0,0,0,0,0,0,0,)"
        << R"( 0.3,0,0,0,0,0,0,0,0]}]})";
    const std::vector<std::string> runs = {"1", "2", "1b"};
    for (const std::string& run : runs) {
        const std::string t = run.substr(0, 1);
        const std::string aov = dir + "/aov" + run + ".exr";
        auto r = run_host({"--threads", t, photo, "--decompose:landmarks=" + pts, "-o", aov,
                           "--relight", "rembrandt", "-o", dir + "/style" + run + ".exr"});
        ASSERT_EQ(r.status, 0) << r.err;
        r = run_host({"--threads", t, aov, "--scene", scene, "-o", dir + "/scene" + run + ".exr"});
        ASSERT_EQ(r.status, 0) << r.err;
        r = run_host({"--threads", t, aov, "--relight:mode=ratio:strength=0.7", "split", "-o",
                      dir + "/ratio" + run + ".exr"});
        ASSERT_EQ(r.status, 0) << r.err;
    }
    for (const char* kind : {"aov", "style", "scene", "ratio"}) {
        SCOPED_TRACE(kind);
        const Image a = read_image(dir + "/" + kind + "1.exr");
        EXPECT_TRUE(all_finite(a));
        for (const std::string& run : {std::string("2"), std::string("1b")}) {
            const Image b = read_image(dir + "/" + kind + run + ".exr");
            EXPECT_TRUE(bit_identical(a, b)) << "run " << run;
            const ShLight sa = aov::get_sh(a, 1), sb = aov::get_sh(b, 1);
            EXPECT_TRUE(bit_identical(sa.c.data(), sb.c.data(), 27)) << "facerelight:sh";
        }
    }
}
