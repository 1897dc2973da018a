// The host's own behaviour: help, version, plugin listing, errors, input/output basics.
#include "cli_harness.h"
#include "test_data.h"

#include <facerelight/image_io.h>

#include <gtest/gtest.h>

using namespace facerelight;
using namespace facerelight::test;

TEST(Cli, HelpVersionPlugins)
{
    auto r = run_host({"--help"});
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("usage: facerelight"), std::string::npos);
    EXPECT_NE(r.out.find("--info"), std::string::npos);  // generated from plugin declarations
    r = run_host({"--version"});
    EXPECT_EQ(r.status, 0);
    EXPECT_EQ(r.out.rfind("facerelight ", 0), 0u);
    r = run_host({"--plugins"});
    EXPECT_EQ(r.status, 0);
    EXPECT_NE(r.out.find("info"), std::string::npos);
    r = run_host({"--help", "info"});
    EXPECT_EQ(r.status, 0);
    EXPECT_NE(r.out.find("--info"), std::string::npos);
}

TEST(Cli, ErrorsAreOneLineAndNonZero)
{
    const std::string dir = scratch_dir();
    for (const auto& args : std::vector<std::vector<std::string>>{
             {dir + "/missing.exr", "--info"},
             {dir + "/missing.exr", "-o", dir + "/out.exr"},
             {"--nonsense"},
             {"--threads", "many"},
             {"-o", dir + "/out.exr"},
         }) {
        const auto r = run_host(args);
        EXPECT_NE(r.status, 0) << args[0];
        EXPECT_EQ(line_count(r.err), 1) << r.err;
        EXPECT_EQ(r.err.rfind("facerelight: error: ", 0), 0u) << r.err;
    }
    EXPECT_TRUE(list_dir(dir).empty());  // nothing written
}

TEST(Cli, InfoPrintsShOfAFileAnotherToolWrote)
{
    const std::string dir = scratch_dir();
    const std::string path = dir + "/other.exr";
    std::string sh;
    for (int k = 0; k < 27; ++k) sh += (k ? "," : "") + std::to_string(0.5 * k);
    const auto w = run_program({"oiiotool", "--pattern", "constant:color=0.1,0.2,0.3", "32x32", "3",
                                "--attrib:type=float[27]", "facerelight:sh", sh, "-o", path});
    ASSERT_EQ(w.status, 0) << w.err;
    const auto r = run_host({path, "--info"});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("13.0000"), std::string::npos) << r.out;  // B8 = 0.5 * 26
    EXPECT_NE(r.out.find("facerelight:sh"), std::string::npos);
}

TEST(Cli, Png16SrgbToLinearExrThroughShippedConfig)
{
    const std::string dir = scratch_dir();
    const auto w = run_program({"oiiotool", "--pattern", "constant:color=0.5,0.5,0.5", "8x8", "3",
                                "-d", "uint16", "-o", dir + "/grey16.png"});
    ASSERT_EQ(w.status, 0) << w.err;
    const auto r = run_host({dir + "/grey16.png", "-o", dir + "/grey.exr"}, {{"OCIO", ""}});
    ASSERT_EQ(r.status, 0) << r.err;
    const Image img = read_image(dir + "/grey.exr");
    EXPECT_NEAR(img.find("R")->data()[0], 0.2140f, 1e-4f);
    EXPECT_NEAR(img.find("B")->data()[63], 0.2140f, 1e-4f);
}

TEST(Cli, RefusesToWriteOverItsInput)
{
    const std::string dir = scratch_dir();
    const auto w = run_program({"oiiotool", "--pattern", "constant:color=0.5,0.5,0.5", "8x8", "3",
                                "-d", "half", "-o", dir + "/a.exr"});
    ASSERT_EQ(w.status, 0);
    const std::string before = file_bytes(dir + "/a.exr");
    const auto r = run_host({dir + "/a.exr", "-o", dir + "/a.exr"});
    EXPECT_NE(r.status, 0);
    EXPECT_EQ(line_count(r.err), 1);
    EXPECT_EQ(file_bytes(dir + "/a.exr"), before);
    EXPECT_EQ(list_dir(dir).size(), 1u);
}
