// Strict parsing of scene and style files (lighting.h, DESIGN §7).
#include <facerelight/error.h>
#include <facerelight/lighting.h>

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace facerelight {
namespace {

Scene parse(const std::string& text)
{
    return parse_scene(text, "test.json", "");
}

// The Error message of parsing `text`, or "" if it parsed.
std::string parse_error(const std::string& text)
{
    try {
        parse(text);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(LightingParse, ReadsEveryLightTypeAndEffect)
{
    const Scene s = parse(R"({
      "mode": "ratio", "strength": 0.5, "key_side": "short",
      "lights": [
        {"type": "directional", "name": "key", "azimuth": 90, "elevation": 0, "intensity": 2,
         "color": [1, 0.5, 0.25], "shadows": {"softness": 3},
         "specular": {"intensity": 0.3, "roughness": 0.5}, "wrap": 0.2},
        {"type": "directional", "direction": [0, 0, 5]},
        {"type": "point", "position": [10, 20, 300]},
        {"type": "sh", "sh": [1,2,3,4,5,6,7,8,9, 0,0,0,0,0,0,0,0,0, -1,-2,-3,-4,-5,-6,-7,-8,-9]}
      ]})");
    ASSERT_EQ(s.lights.size(), 4u);
    EXPECT_EQ(s.mode, RelightMode::Ratio);
    EXPECT_FLOAT_EQ(*s.strength, 0.5f);
    EXPECT_EQ(s.key_side, KeySide::Short);
    EXPECT_EQ(s.name, "test");  // no "name": the file's stem

    const Light& key = s.lights[0];
    EXPECT_EQ(key.type, LightType::Directional);
    EXPECT_EQ(key.name, "key");
    // Azimuth +90, elevation 0 is the image right: (1, 0, 0).
    EXPECT_NEAR(key.direction.x(), 1.0f, 1e-6f);
    EXPECT_NEAR(key.direction.y(), 0.0f, 1e-6f);
    EXPECT_NEAR(key.direction.z(), 0.0f, 1e-6f);
    EXPECT_FLOAT_EQ(key.intensity, 2.0f);
    EXPECT_FLOAT_EQ(key.color.y(), 0.5f);
    ASSERT_TRUE(key.shadows.has_value());
    EXPECT_FLOAT_EQ(key.shadows->softness_px, 3.0f);
    ASSERT_TRUE(key.specular.has_value());
    EXPECT_FLOAT_EQ(key.specular->roughness, 0.5f);
    EXPECT_FLOAT_EQ(key.wrap, 0.2f);
    EXPECT_TRUE(key.has_effects());

    const Light& front = s.lights[1];
    EXPECT_NEAR(front.direction.z(), 1.0f, 1e-6f);  // normalised
    EXPECT_FLOAT_EQ(front.intensity, 1.0f);         // defaults
    EXPECT_EQ(front.color, Eigen::Vector3f::Ones());
    EXPECT_FALSE(front.has_effects());

    EXPECT_EQ(s.lights[2].type, LightType::Point);
    EXPECT_FLOAT_EQ(s.lights[2].position.z(), 300.0f);
    EXPECT_EQ(s.lights[3].type, LightType::Sh);
    EXPECT_FLOAT_EQ(s.lights[3].sh.at(0, 8), 9.0f);
    EXPECT_FLOAT_EQ(s.lights[3].sh.at(2, 0), -1.0f);
}

TEST(LightingParse, ElevationAloneAndUnderscoreComments)
{
    const Scene s = parse(R"({"_comment": "ignored", "lights": [
        {"type": "directional", "elevation": 90, "_note": "straight up"}]})");
    EXPECT_NEAR(s.lights[0].direction.y(), 1.0f, 1e-6f);
}

TEST(LightingParse, TopLevelShIsOneShLight)
{
    std::string sh = "[";
    for (int i = 0; i < 27; ++i) sh += (i ? "," : "") + std::to_string(i);
    const Scene s = parse("{\"sh\": " + sh + "]}");
    ASSERT_EQ(s.lights.size(), 1u);
    EXPECT_EQ(s.lights[0].type, LightType::Sh);
    EXPECT_FLOAT_EQ(s.lights[0].sh.c[26], 26.0f);
}

struct BadCase {
    const char* json;
    const char* expect;  // a part of the message (path and reason)
};

TEST(LightingParse, RejectsBadFilesWithTheFileAndJsonPath)
{
    const BadCase cases[] = {
        {R"({"lights": [)", "malformed JSON"},
        {R"([1, 2])", "$: expected a JSON object"},
        {R"({"lights": []})", "$.lights: must hold at least one light"},
        {R"({"lights": {}})", "$.lights: expected an array"},
        {R"({"lights": [{"type": "spot", "azimuth": 0}]})",
         "$.lights[0].type: unknown light type \"spot\""},
        {R"({"lights": [{"azimuth": 0}]})", "$.lights[0]: missing \"type\""},
        {R"({"lights": [{"type": 3}]})", "$.lights[0].type: expected a string"},
        {R"({"lights": [{"type": "directional", "azimuth": 0, "intesity": 2}]})",
         "$.lights[0].intesity: unknown key"},
        {R"({"lights": [{"type": "directional", "azimuth": "left"}]})",
         "$.lights[0].azimuth: expected a number, got \"left\""},
        {R"({"lights": [{"type": "directional", "azimuth": 1e999}]})",
         "malformed JSON: number overflow parsing '1e999' (numbers must be finite)"},
        {R"({"lights": [{"type": "directional", "azimuth": 1e300}]})",
         "$.lights[0].azimuth: expected a number in [-360, 360], got 1e+300"},
        {R"({"lights": [{"type": "directional", "elevation": 100}]})",
         "$.lights[0].elevation: expected a number in [-90, 90], got 100"},
        {R"({"lights": [{"type": "directional", "azimuth": 0, "intensity": -2}]})",
         "$.lights[0].intensity: expected a number in [0, 1e+06], got -2"},
        {R"({"lights": [{"type": "directional", "azimuth": 0, "color": [1, 1]}]})",
         "$.lights[0].color: expected an array of 3 numbers"},
        {R"({"lights": [{"type": "directional", "direction": [0, 0, 0]}]})",
         "$.lights[0].direction: must not be zero"},
        {R"({"lights": [{"type": "directional", "direction": [0, 0, 1], "azimuth": 3}]})",
         "not both"},
        {R"({"lights": [{"type": "directional"}]})", "needs \"direction\""},
        {R"({"lights": [{"type": "directional", "azimuth": 0, "shadows": {"soft": 2}}]})",
         "$.lights[0].shadows.soft: unknown key"},
        {R"({"lights": [{"type": "directional", "azimuth": 0, "specular": {"roughness": 0}}]})",
         "$.lights[0].specular.roughness: expected a number in [0.02, 1]"},
        {R"({"lights": [{"type": "directional", "azimuth": 0, "wrap": 2}]})",
         "$.lights[0].wrap: expected a number in [0, 1]"},
        {R"({"lights": [{"type": "sh", "sh": [1, 2, 3]}]})",
         "$.lights[0].sh: expected an array of 27 numbers, got an array of 3"},
        {R"({"lights": [{"type": "sh", "sh": [1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,"x"]}]})",
         "$.lights[0].sh[26]: expected a number"},
        {R"({"lights": [{"type": "sh", "sh": [1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1e39]}]})",
         "$.lights[0].sh[26]: expected a finite number"},
        {R"({"lights": [{"type": "sh", "sh": [], "shadows": {}}]})",
         "$.lights[0].shadows: shadows apply to directional and point lights"},
        {R"({"lights": [{"type": "point"}]})", "$.lights[0]: missing \"position\""},
        {R"({"lights": [{"type": "env"}]})", "$.lights[0]: missing \"file\""},
        {R"({"lights": [{"type": "env", "file": "a.hdr", "rotate": 720}]})",
         "$.lights[0].rotate: expected a number in [-360, 360]"},
        {R"({"sh": [], "lights": []})", "$: give either \"sh\" or \"lights\""},
        {R"({"light": []})", "$.light: unknown key"},
        {R"({"lights": [{"type": "directional", "azimuth": 0}], "mode": "multiply"})",
         "$.mode: expected \"albedo\" or \"ratio\""},
        {R"({"lights": [{"type": "directional", "azimuth": 0}], "strength": 1.5})",
         "$.strength: expected a number in [0, 1]"},
        {R"({"lights": [{"type": "directional", "azimuth": 0}], "key_side": "left"})",
         "$.key_side: expected \"broad\" or \"short\""},
        {R"({"lights": [{"type": "directional", "azimuth": 0}], "name": "two words"})",
         "$.name: must be a non-empty word"},
    };
    for (const BadCase& c : cases) {
        SCOPED_TRACE(c.json);
        const std::string msg = parse_error(c.json);
        ASSERT_FALSE(msg.empty()) << "parsed without error";
        EXPECT_EQ(msg.rfind("test.json: ", 0), 0u) << msg;  // names the file first
        EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
    }
}

TEST(LightingParse, MalformedJsonSaysWhere)
{
    const std::string msg = parse_error("{\n  \"lights\": [\n    {\"type\": \"sh\",, }\n  ]\n}");
    EXPECT_NE(msg.find("line 3"), std::string::npos) << msg;
}

TEST(LightingParse, StyleNeedsNameDescriptionSource)
{
    const std::string lights = R"("lights": [{"type": "directional", "azimuth": 0}])";
    auto style_error = [&](const std::string& head) {
        try {
            parse_style("{" + head + lights + "}", "s.json", "");
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(style_error("").find("a style needs \"name\""), std::string::npos);
    EXPECT_NE(style_error(R"("name": "x", )").find("description"), std::string::npos);
    EXPECT_NE(style_error(R"("name": "x", "description": "d", )").find("source"),
              std::string::npos);
    EXPECT_NE(style_error(R"("name": "x", "description": "two\nlines", "source": "s", )")
                  .find("$.description: must be one line"),
              std::string::npos);
    const Style s = parse_style(
        R"({"name": "x", "description": "d", "source": "s", )" + lights + "}", "s.json", "");
    EXPECT_EQ(s.name, "x");
    EXPECT_EQ(s.scene.name, "x");
    EXPECT_FALSE(s.from_sh);
}

TEST(LightingParse, MissingFileIsAnError)
{
    try {
        load_scene("/nonexistent/scene.json");
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("cannot read /nonexistent/scene.json"),
                  std::string::npos);
    }
}

TEST(LightingParse, RelightModeNames)
{
    EXPECT_EQ(parse_relight_mode("ratio"), RelightMode::Ratio);
    EXPECT_EQ(parse_relight_mode("albedo"), RelightMode::Albedo);
    EXPECT_THROW(parse_relight_mode("Ratio", "--relight:mode"), Error);
}

}  // namespace
}  // namespace facerelight
