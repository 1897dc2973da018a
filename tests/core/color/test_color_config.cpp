#include <facerelight/color.h>
#include <facerelight/error.h>
#include <facerelight/paths.h>

#include "color/color_impl.h"
#include "color_test_util.h"
#include "test_data.h"

#include <OpenColorIO/OpenColorIO.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace facerelight;
namespace fs = std::filesystem;

namespace {

// A small valid config of our own, unlike the shipped one in every name.
const char* kTinyConfig = R"(ocio_profile_version: 2
roles:
  scene_linear: tiny linear
  data: tiny data
  default: tiny linear
file_rules:
  - !<Rule> {name: Default, colorspace: default}
displays:
  tiny display:
    - !<View> {name: tiny view, colorspace: tiny encoded}
colorspaces:
  - !<ColorSpace>
    name: tiny linear
  - !<ColorSpace>
    name: tiny encoded
    to_scene_reference: !<ExponentTransform> {value: 2.0, style: pass_thru}
  - !<ColorSpace>
    name: tiny data
    isdata: true
)";

std::string write_text(const std::string& path, const std::string& text)
{
    std::ofstream(path) << text;
    return path;
}

std::string run_capture(const std::string& command, int* status)
{
    const std::string out = test::scratch_dir() + "/cmd.txt";
    *status = std::system((command + " > '" + out + "' 2>&1").c_str());
    std::ifstream in(out);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

}  // namespace

TEST(ColorConfig, ShippedConfigIsFoundAndHasTheContractNames)
{
    ASSERT_FALSE(shipped_ocio_config().empty());
    const ColorConfig c = test::shipped_config();
    EXPECT_EQ(c.working_space(), "Linear Rec.709 (sRGB)");
    for (const char* name : {"Linear Rec.709 (sRGB)", "ACEScg", "ACES2065-1", "sRGB - Texture",
                             "Rec.709 - Camera", "Raw"})
        EXPECT_EQ(c.canonical_name(name), name);
    EXPECT_EQ(c.canonical_name("data"), "Raw");
    EXPECT_TRUE(c.is_data("Raw"));
    EXPECT_FALSE(c.is_data("ACEScg"));
    EXPECT_EQ(c.canonical_name("color_picking"), "sRGB - Texture");
    EXPECT_EQ(c.default_display(), "sRGB - Display");
    const auto views = c.views("sRGB - Display");
    ASSERT_EQ(views.size(), 3u);
    EXPECT_EQ(views[0], "Un-tone-mapped");  // the default
    EXPECT_NE(std::find(views.begin(), views.end(), "ACES 1.0 - SDR Video"), views.end());
    EXPECT_NE(std::find(views.begin(), views.end(), "Raw"), views.end());
    EXPECT_EQ(c.default_view(), "Un-tone-mapped");
    EXPECT_EQ(c.views("srgb - display").size(), 3u);  // case-insensitive, as OCIO
}

TEST(ColorConfig, AliasesResolveToCanonicalNames)
{
    const ColorConfig c = test::shipped_config();
    EXPECT_EQ(c.canonical_name("Linear"), "Linear Rec.709 (sRGB)");
    EXPECT_EQ(c.canonical_name("lin_rec709"), "Linear Rec.709 (sRGB)");
    EXPECT_EQ(c.canonical_name("linear"), "Linear Rec.709 (sRGB)");  // OIIO's name for HDR
    EXPECT_EQ(c.canonical_name("scene_linear"), "Linear Rec.709 (sRGB)");
    EXPECT_EQ(c.canonical_name("sRGB"), "sRGB - Texture");
    EXPECT_EQ(c.canonical_name("srgb_tx"), "sRGB - Texture");
    EXPECT_EQ(c.canonical_name("Rec709"), "Rec.709 - Camera");
    EXPECT_EQ(c.canonical_name("Camera Rec.709"), "Rec.709 - Camera");  // ASWF studio name
    EXPECT_EQ(c.canonical_name("lin_ap1"), "ACEScg");
    EXPECT_EQ(c.canonical_name("ACES - ACES2065-1"), "ACES2065-1");
    EXPECT_EQ(c.canonical_name("acescg"), "ACEScg");
    EXPECT_EQ(c.canonical_name("GammaCorrected2.2"), "Gamma 2.2 Rec.709 - Texture");
}

TEST(ColorConfig, UnknownNameIsAOneLineErrorListingValidNames)
{
    const ColorConfig c = test::shipped_config();
    EXPECT_FALSE(c.has_space("no such space"));
    try {
        c.canonical_name("no such space");
        FAIL() << "no error";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("'no such space'"), std::string::npos) << m;
        EXPECT_NE(m.find("valid:"), std::string::npos) << m;
        EXPECT_NE(m.find("ACEScg"), std::string::npos) << m;
        EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
    EXPECT_THROW(c.views("no display"), Error);
}

TEST(ColorConfig, LinearityOfSpaces)
{
    const ColorConfig c = test::shipped_config();
    EXPECT_TRUE(c.is_linear("Linear Rec.709 (sRGB)"));
    EXPECT_TRUE(c.is_linear("ACEScg"));
    EXPECT_TRUE(c.is_linear("ACES2065-1"));
    EXPECT_FALSE(c.is_linear("sRGB - Texture"));
    EXPECT_FALSE(c.is_linear("Rec.709 - Camera"));
    EXPECT_FALSE(c.is_linear("ACEScct"));
    EXPECT_FALSE(c.is_linear("Raw"));
    EXPECT_THROW(c.linear_matrix("sRGB - Texture", "ACEScg"), Error);
    EXPECT_THROW(c.linear_matrix("Raw", "ACEScg"), Error);
    EXPECT_TRUE(c.linear_matrix("ACEScg", "ACEScg").isIdentity(1e-6f));
}

TEST(ColorConfig, ShippedConfigPassesOciocheck)
{
    const std::string tool = "/usr/bin/ociocheck";
    std::error_code ec;
    if (!fs::exists(tool, ec)) GTEST_SKIP() << "ociocheck not installed (opencolorio-tools)";
    int status = 0;
    const std::string out =
        run_capture(tool + " --iconfig '" + shipped_ocio_config() + "'", &status);
    EXPECT_EQ(status, 0) << out;
    EXPECT_NE(out.find("passed"), std::string::npos) << out;
    EXPECT_EQ(out.find("WARNING"), std::string::npos) << out;
    EXPECT_EQ(out.find("ERROR"), std::string::npos) << out;
}

TEST(ColorConfig, UnsetOcioUsesTheShippedConfig)
{
    test::ScopedOcioEnv env(std::nullopt);
    const ColorConfig c = ColorConfig::load();
    EXPECT_EQ(c.source(), ColorConfigSource::Shipped);
    EXPECT_EQ(fs::canonical(c.path()), fs::canonical(shipped_ocio_config()));
    EXPECT_TRUE(c.warning().empty());
}

TEST(ColorConfig, OcioEnvironmentConfigIsUsedInsteadOfOurs)
{
    const std::string path = write_text(test::scratch_dir() + "/tiny.ocio", kTinyConfig);
    test::ScopedOcioEnv env(path);
    const ColorConfig c = ColorConfig::load();
    EXPECT_EQ(c.source(), ColorConfigSource::Environment);
    EXPECT_EQ(c.path(), path);
    EXPECT_EQ(c.working_space(), "tiny linear");
    EXPECT_FALSE(c.has_space("ACEScg"));
    EXPECT_EQ(c.default_display(), "tiny display");
    EXPECT_TRUE(c.warning().empty());
}

TEST(ColorConfig, ExplicitPathBeatsOcioEnvironment)
{
    const std::string path = write_text(test::scratch_dir() + "/tiny.ocio", kTinyConfig);
    test::ScopedOcioEnv env(path);
    const ColorConfig c = ColorConfig::load(shipped_ocio_config());
    EXPECT_EQ(c.source(), ColorConfigSource::Explicit);
    EXPECT_EQ(c.working_space(), "Linear Rec.709 (sRGB)");
    // And the other way round: an explicit tiny config with $OCIO unset.
    test::ScopedOcioEnv unset(std::nullopt);
    EXPECT_EQ(ColorConfig::load(path).working_space(), "tiny linear");
}

TEST(ColorConfig, RawConfigIsDetected)
{
    EXPECT_TRUE(color_detail::is_raw_config(*OCIO::Config::CreateRaw()));
    EXPECT_FALSE(color_detail::is_raw_config(*test::shipped_config().impl().config));

    // $OCIO naming a file that holds OCIO's raw config: ours is used, and the warning says why.
    const std::string raw = test::scratch_dir() + "/raw.ocio";
    {
        std::ofstream out(raw);
        OCIO::Config::CreateRaw()->serialize(out);
    }
    {
        test::ScopedOcioEnv env(raw);
        const ColorConfig c = ColorConfig::load();
        EXPECT_EQ(c.source(), ColorConfigSource::Shipped);
        EXPECT_NE(c.warning().find("raw"), std::string::npos) << c.warning();
    }
    // An empty $OCIO is what makes OCIO 2.1 hand out the raw config silently.
    {
        test::ScopedOcioEnv env{std::string()};
        const ColorConfig c = ColorConfig::load();
        EXPECT_EQ(c.source(), ColorConfigSource::Shipped);
        EXPECT_FALSE(c.warning().empty());
    }
    // Given explicitly, a raw config is an error.
    EXPECT_THROW(ColorConfig::from_file(raw), Error);
}

TEST(ColorConfig, UnusableOcioFallsBackWithAWarning)
{
    test::ScopedOcioEnv env(test::scratch_dir() + "/missing.ocio");
    const ColorConfig c = ColorConfig::load();
    EXPECT_EQ(c.source(), ColorConfigSource::Shipped);
    EXPECT_NE(c.warning().find("missing.ocio"), std::string::npos) << c.warning();
}

TEST(ColorConfig, BadExplicitFileIsAOneLineError)
{
    const std::string dir = test::scratch_dir();
    const std::string bad = write_text(dir + "/bad.ocio", "ocio_profile_version: 2\nroles: [\n");
    const std::string nolinear = write_text(
        dir + "/nolinear.ocio",
        "ocio_profile_version: 2\nroles:\n  default: a\ndisplays:\n  d:\n"
        "    - !<View> {name: v, colorspace: a}\ncolorspaces:\n  - !<ColorSpace>\n    name: a\n"
        "  - !<ColorSpace>\n    name: b\n");
    for (const std::string& path : {bad, nolinear, dir + "/absent.ocio"}) {
        try {
            ColorConfig::load(path);
            FAIL() << path << " loaded";
        } catch (const Error& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find(path), std::string::npos) << m;
            EXPECT_EQ(m.find('\n'), std::string::npos) << m;
        }
    }
}

