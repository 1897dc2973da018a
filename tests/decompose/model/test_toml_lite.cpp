// The TOML subset of the landmark-mapping files.
#include <facerelight/error.h>
#include <facerelight/face_model.h>

#include "model/toml_lite.h"
#include "test_data.h"

#include <gtest/gtest.h>

#include <fstream>

using namespace facerelight;

TEST(TomlLite, ParsesTablesKeysValuesArraysAndComments)
{
    const std::string text =
        "# header comment\n"
        "top = -12  # root table\n"
        "\n"
        "[landmark_mappings]\n"
        "            # indented comment line\n"
        " 9 =    33  # chin\n"
        "\"quoted key\" = \"a \\\"b\\\" \\u00e9\"\n"
        "lit = 'C:\\path'\n"
        "big = 1_000\n"
        "[contour_landmarks]\r\n"
        "right = [ 1,\n"
        "          2, # two\n"
        "\n"
        "          \"3\",\n"
        "        ]\n"
        "empty = []\n"
        "nested = [[1], []]";
    const auto tables = parse_toml_lite(text, "t.toml");
    ASSERT_EQ(tables.size(), 3u);
    EXPECT_EQ(tables[0].name, "");
    ASSERT_EQ(tables[0].entries.size(), 1u);
    EXPECT_EQ(tables[0].entries[0].value.integer, -12);
    EXPECT_EQ(tables[1].name, "landmark_mappings");
    ASSERT_EQ(tables[1].entries.size(), 4u);
    EXPECT_EQ(tables[1].entries[0].key, "9");
    EXPECT_EQ(tables[1].entries[0].value.integer, 33);
    EXPECT_EQ(tables[1].entries[0].value.line, 6);
    EXPECT_EQ(tables[1].entries[1].key, "quoted key");
    EXPECT_EQ(tables[1].entries[1].value.string, "a \"b\" \xc3\xa9");
    EXPECT_EQ(tables[1].entries[2].value.string, "C:\\path");
    EXPECT_EQ(tables[1].entries[3].value.integer, 1000);
    const TomlEntry* right = tables[2].find("right");
    ASSERT_TRUE(right);
    ASSERT_EQ(right->value.array.size(), 3u);
    EXPECT_EQ(right->value.array[1].integer, 2);
    EXPECT_EQ(right->value.array[2].kind, TomlValue::Kind::String);
    EXPECT_EQ(right->value.array[2].string, "3");
    EXPECT_TRUE(tables[2].find("empty")->value.array.empty());
    EXPECT_EQ(tables[2].find("nested")->value.array.size(), 2u);
}

TEST(TomlLite, RejectsWhatItDoesNotRead)
{
    for (const std::string bad : {"a = 1.5",
                                  "a = true",
                                  "a = {x = 1}",
                                  "a.b = 1",
                                  "[[t]]",
                                  "a = \"open",
                                  "a = [1, 2",
                                  "a = [1 2]",
                                  "a 1",
                                  "= 1",
                                  "a = ",
                                  "a = 1 b",
                                  "[t",
                                  "[t]\n[t]",
                                  "a = 1\na = 2",
                                  "a = 99999999999999999999",
                                  "a = 01",
                                  "a = 1__0",
                                  "a = \"\"\"x\"\"\"",
                                  "a = 1979-05-27",
                                  "a = \"\\q\"",
                                  "a = 0x10"}) {
        try {
            parse_toml_lite(bad, "bad.toml");
            ADD_FAILURE() << "accepted: " << bad;
        } catch (const Error& e) {
            EXPECT_EQ(std::string(e.what()).rfind("bad.toml:", 0), 0u) << e.what();
        }
    }
}

TEST(TomlLite, LandmarkMappingFileChecksKeysAndValues)
{
    const std::string dir = test::scratch_dir();
    const std::string path = dir + "/ibug_to_x.txt";
    auto write = [&](const std::string& text) { std::ofstream(path) << text; };
    write("[landmark_mappings]\n9 = 33\n18 = \"name\"\n[contour_landmarks]\nright = [1, \"2\"]\n");
    const LandmarkMappingFile f = read_landmark_mapping(path);
    ASSERT_EQ(f.mappings.size(), 2u);
    EXPECT_EQ(f.mappings[1], (std::pair<int, std::string>{18, "name"}));
    EXPECT_EQ(f.contour_right, (std::vector<int>{1, 2}));
    EXPECT_TRUE(f.contour_left.empty());
    for (const std::string bad :
         {"[other]\n9 = 1\n", "[landmark_mappings]\n", "[landmark_mappings]\n0 = 1\n",
          "[landmark_mappings]\n69 = 1\n", "[landmark_mappings]\nnose = 1\n",
          "[landmark_mappings]\n9 = -1\n", "[landmark_mappings]\n9 = [1]\n",
          "[landmark_mappings]\n9 = 1\n09 = 2\n",
          "[landmark_mappings]\n9 = 1\n[contour_landmarks]\nright = 1\n",
          "[landmark_mappings]\n9 = 1\n[contour_landmarks]\nleft = [70]\n",
          "[landmark_mappings]\n9 = 1\n[contour_landmarks]\nleft = [\"x\"]\n"}) {
        write(bad);
        try {
            read_landmark_mapping(path);
            ADD_FAILURE() << "accepted: " << bad;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("ibug_to_x.txt"), std::string::npos) << e.what();
        }
    }
}
