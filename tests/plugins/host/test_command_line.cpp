#include "command_line.h"

#include <facerelight/error.h>

#include <gtest/gtest.h>

using namespace facerelight;
using namespace facerelight::host;

namespace {

void noop(CommandContext&) {}

CommandRegistry make_registry()
{
    CommandRegistry reg;
    CommandSpec relight;
    relight.name = "relight";
    relight.args = {"STYLE"};
    relight.options = {{"mode", "albedo", "", {"albedo", "ratio"}}, {"strength", "1", "", {}}};
    reg.add<&noop>(relight);
    CommandSpec styles;
    styles.name = "styles";
    styles.inputs = 0;
    styles.output = false;
    reg.add<&noop>(styles);
    return reg;
}

}  // namespace

TEST(CommandLine, StackProgramLeftToRight)
{
    const CommandRegistry reg = make_registry();
    const auto cl = parse_command_line({"face.exr", "--relight:mode=ratio:strength=0.8", "loop",
                                        "-o", "out.exr", "--threads", "2"},
                                       reg);
    ASSERT_EQ(cl.steps.size(), 3u);
    EXPECT_EQ(cl.steps[0].kind, Step::Kind::Read);
    EXPECT_EQ(cl.steps[0].args[0], "face.exr");
    EXPECT_EQ(cl.steps[1].kind, Step::Kind::Command);
    EXPECT_EQ(cl.steps[1].name, "relight");
    EXPECT_EQ(cl.steps[1].options.at("mode"), "ratio");
    EXPECT_EQ(cl.steps[1].options.at("strength"), "0.8");
    EXPECT_EQ(cl.steps[1].args, (std::vector<std::string>{"loop"}));
    EXPECT_EQ(cl.steps[2].kind, Step::Kind::Write);
    EXPECT_EQ(cl.globals.threads, 2);
}

TEST(CommandLine, RejectsUnknownCommandsOptionsAndValues)
{
    const CommandRegistry reg = make_registry();
    EXPECT_THROW(parse_command_line({"a.exr", "--nope"}, reg), Error);
    EXPECT_THROW(parse_command_line({"a.exr", "--relight:colour=red", "loop"}, reg), Error);
    EXPECT_THROW(parse_command_line({"a.exr", "--relight:mode=weird", "loop"}, reg), Error);
    EXPECT_THROW(parse_command_line({"a.exr", "--relight"}, reg), Error);  // missing STYLE
    EXPECT_THROW(parse_command_line({"a.exr", "-o"}, reg), Error);
    EXPECT_THROW(parse_command_line({"a.exr", "-o", "a.exr"}, reg), Error);  // own input
    EXPECT_THROW(parse_command_line({"--threads", "x"}, reg), Error);
    EXPECT_THROW(parse_command_line({"--frames", "3-"}, reg), Error);
    EXPECT_THROW(parse_command_line({"--frames", "1-3 5"}, reg), Error);  // oiiotool: ignores " 5"
    EXPECT_THROW(parse_command_line({"--preroll", "-1"}, reg), Error);
    EXPECT_THROW(parse_command_line({"--farm-slice", "4:2:8"}, reg), Error);
    EXPECT_THROW(parse_command_line({"a.exr", "--farm", "slurm"}, reg), Error);  // not first
    EXPECT_THROW(parse_command_line({"--farm", "condor", "a.exr"}, reg), Error);
    try {
        parse_command_line({"a.exr", "--relight:colour=red", "loop"}, reg);
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("colour"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("mode"), std::string::npos);  // lists known ones
    }
}

TEST(CommandLine, OptionsNeverAttachToFileNames)
{
    const CommandRegistry reg = make_registry();
    const auto cl = parse_command_line({"dir:with:colons/a.exr", "--styles"}, reg);
    ASSERT_EQ(cl.steps.size(), 2u);
    EXPECT_EQ(cl.steps[0].args[0], "dir:with:colons/a.exr");
    EXPECT_TRUE(cl.steps[0].options.empty());
}

TEST(CommandLine, FarmTakesTheRest)
{
    const CommandRegistry reg = make_registry();
    const auto cl = parse_command_line({"--farm:chunk=2", "slurm", "--frames", "1-6", "p.#.exr",
                                        "--relight", "loop", "-o", "o.#.exr"},
                                       reg);
    EXPECT_TRUE(cl.globals.farm);
    EXPECT_EQ(cl.globals.farm_options.at("chunk"), "2");
    EXPECT_EQ(cl.farm_args.size(), 7u);
    EXPECT_EQ(cl.globals.frames, "1-6");
}

TEST(CommandLine, NegativeNumbersAreValues)
{
    CommandRegistry reg;
    CommandSpec s;
    s.name = "exposure";
    s.args = {"STOPS"};
    reg.add<&noop>(s);
    const auto cl = parse_command_line({"a.exr", "--exposure", "-1.5"}, reg);
    EXPECT_EQ(cl.steps[1].args[0], "-1.5");
}
