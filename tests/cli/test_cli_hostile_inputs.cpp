// Hostile inputs of the `facerelight` command found by the campaign of issue 20: small files that
// cost unbounded memory (an EXR channel bomb, a --frames list, a JSON file that never ends),
// files that are no files (FIFOs, devices), shared libraries in the plugin path, control bytes
// in arguments, and the smaller findings (multi-part EXRs, a future aovVersion, EXIF orientation,
// a model folder that does not exist). Each must end in one clean error line, without hanging,
// without a large allocation, without running foreign code.
#include "cli_harness.h"
#include "exr_bytes.h"
#include "hostile_util.h"
#include "test_data.h"

#include <facerelight/image_io.h>
#include <facerelight/relight.h>

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

using namespace facerelight;
using namespace facerelight::test;
namespace fs = std::filesystem;

namespace {

// Peak resident size a refused input may cost, far below what the bombs asked for (gigabytes) and
// above what a run costs under AddressSanitizer.
constexpr long kSmallRunKb = 1024 * 1024;

// A FIFO that has a writer (this process) for as long as it lives.
struct LiveFifo {
    explicit LiveFifo(const std::string& path)
    {
        EXPECT_EQ(::mkfifo(path.c_str(), 0600), 0);
        fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK);
        EXPECT_GE(fd, 0);
        if (fd >= 0) (void)!::write(fd, "\x89PNG", 4);
    }
    ~LiveFifo()
    {
        if (fd >= 0) ::close(fd);
    }
    int fd = -1;
};

}  // namespace

TEST(CliHostileInputs, ChannelBombsAreRefusedFromTheHeader)
{
    const std::string dir = scratch_dir();
    const std::string out = dir + "/out.exr";
    // A 20 kB header claiming 1024 channels of 1024 x 1024 and holding no pixel (4 GiB of planes
    // before issue 20 noticed the file was cut).
    const std::string bomb = dir + "/bomb.exr";
    write_file(bomb, exr_header(1024, 1024, 1024));
    auto r = expect_clean_failure({bomb, "-o", out}, dir, {bomb},
                                  "the file ends inside its table of chunk offsets");
    EXPECT_LT(r.max_rss_kb, kSmallRunKb);
    r = expect_clean_failure({bomb, "--info"}, dir, {bomb}, "truncated EXR");
    EXPECT_LT(r.max_rss_kb, kSmallRunKb);
    // 64 half channels of 16384 x 8192 (a valid such file is 16 MB of ZIP): 2^33 samples, the
    // pixels at the limit of 2^27.
    const std::string wide = dir + "/wide.exr";
    write_file(wide, exr_header(16384, 8192, 64));
    r = expect_clean_failure({wide, "-o", out}, dir, {wide},
                             "16384x8192 pixels of 64 channels is above the limit of "
                             "2147483648 samples");
    EXPECT_LT(r.max_rss_kb, kSmallRunKb);
    // Every image a command reads, any format; --max-samples sets the limit.
    const std::string png = make_png(dir, "small.png");  // 64 x 64 x 3 = 12288 samples
    expect_clean_failure({"--max-samples", "12287", png, "-o", out}, dir, {png},
                         "above the limit of 12287 samples");
    const std::string aov = make_aov(dir, "face.exr");
    expect_clean_failure({"--max-samples", "12288", aov, "--relight-from", wide, "-o", out}, dir,
                         {aov, wide}, "above the limit");
    for (const char* bad : {"0", "-1", "lots", "99999999999999999999"})
        expect_clean_failure({"--max-samples", bad, png, "-o", out}, dir, {png}, "--max-samples");
    r = run_host({"--max-samples", "12288", png, "-o", out});
    EXPECT_EQ(r.status, 0) << r.err;
    const auto help = run_host({"--help"});
    EXPECT_NE(help.out.find("--max-samples N"), std::string::npos);
}

TEST(CliHostileInputs, FrameListsAreBoundedAsAWholeAndFailuresSummarised)
{
    const std::string dir = scratch_dir();
    const std::string png = make_png(dir, "f.0001.png");
    // 49 bytes: five items of 10^7 frames, 5 * 10^7 frames (2.1 GB and 8 s before issue 20).
    const std::string spec = "1-9999999,1-9999999,1-9999999,1-9999999,1-9999999";
    ASSERT_EQ(spec.size(), 49u);
    auto r = expect_clean_failure({"--frames", spec, dir + "/f.#.png", "-o", dir + "/o.#.exr"}, dir,
                                  {png}, "too many frames (more than 1000000 in one run)");
    EXPECT_LT(r.max_rss_kb, kSmallRunKb);
    r = expect_clean_failure(
        {"--frames", "1-600000,1-600000", dir + "/f.#.png", "-o", dir + "/o.#.exr"}, dir, {png},
        "too many frames");
    // An embedded range is a frame list too.
    expect_clean_failure({dir + "/f.1-2000000#.png", "-o", dir + "/o.#.exr"}, dir, {png},
                         "too many frames");

    // Every frame of 20000 failing: one short line, not a list of 20000 numbers.
    r = expect_clean_failure(
        {"--frames", "1-20000", "--skip-bad-frames", dir + "/none.#.png", "-o", dir + "/o.#.exr"},
        dir, {png}, "20000 of 20000 frames failed: 1-20000 (first: ");
    EXPECT_LT(r.err.size(), 1000u) << r.err.substr(0, 2000);
    // Scattered failures: runs of frames, at most 20 of them, then a count.
    for (int f = 1; f <= 60; f += 2) {
        char name[64];
        std::snprintf(name, sizeof name, "/g.%04d.png", f);
        fs::copy_file(png, dir + name);
    }
    r = run_host(
        {"--frames", "1-60", "--skip-bad-frames", dir + "/g.#.png", "-o", dir + "/h.#.exr"});
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("30 of 60 frames failed: 2, 4, 6"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(", 40 and 10 more (first: "), std::string::npos) << r.err;
}

TEST(CliHostileInputs, TextInputsAreBoundedRegularFiles)
{
    // /dev/zero as a style, /dev/urandom as a scene: they never end (2.3 GB, then bad_alloc
    // without naming the file, before issue 20). A FIFO without a writer blocked for ever.
    const std::string dir = scratch_dir();
    const std::string aov = make_aov(dir, "face.exr");
    const std::string out = dir + "/out.exr";
    auto r = expect_clean_failure({aov, "--relight", "/dev/zero", "-o", out}, dir, {aov},
                                  "cannot read /dev/zero: is a device", {}, 120);
    EXPECT_LT(r.max_rss_kb, kSmallRunKb);
    r = expect_clean_failure({aov, "--scene", "/dev/urandom", "-o", out}, dir, {aov},
                             "cannot read /dev/urandom: is a device", {}, 120);
    EXPECT_LT(r.max_rss_kb, kSmallRunKb);
    ASSERT_EQ(::mkfifo((dir + "/style.json").c_str(), 0600), 0);
    expect_clean_failure({aov, "--relight", dir + "/style.json", "-o", out}, dir, {aov}, "FIFO", {},
                         120);
    expect_clean_failure({aov, "--scene", dir + "/style.json", "-o", out}, dir, {aov}, "FIFO", {},
                         120);
    // A regular file far larger than any style: refused from its size.
    const std::string huge = dir + "/huge.json";
    {
        std::ofstream f(huge, std::ios::binary);
        f << "{\"lights\": [], \"_pad\": \"";
        f << std::string((std::size_t(17) << 20), 'x') << "\"}";
    }
    expect_clean_failure({aov, "--scene", huge, "-o", out}, dir, {aov},
                         "above the limit of 16777216 bytes");
    // The decomposition's text inputs: landmarks and the shot identity.
    const std::string png = make_png(dir, "photo.png");
    expect_clean_failure({png, "--decompose:landmarks=/dev/zero", "-o", out}, dir, {png},
                         "/dev/zero", {}, 120);
    expect_clean_failure({png, "--decompose:identity=/dev/urandom", "-o", out}, dir, {png},
                         "/dev/urandom", {}, 120);
    expect_clean_failure({png, "--decompose:landmarks=" + dir + "/style.json", "-o", out}, dir,
                         {png}, "FIFO", {}, 120);
}

TEST(CliHostileInputs, ImagesAreReadOnlyFromRegularFiles)
{
    // /dev/zero as an image never ended; an image FIFO hung even with a live writer, because the
    // file is opened several times (structure checks, then OIIO).
    const std::string dir = scratch_dir();
    const std::string out = dir + "/out.exr";
    auto r = expect_clean_failure({"/dev/zero", "-o", out}, dir, {}, "is a device", {}, 120);
    EXPECT_LT(r.max_rss_kb, kSmallRunKb);
    {
        LiveFifo fifo(dir + "/live.png");
        expect_clean_failure({dir + "/live.png", "-o", out}, dir, {}, "FIFO", {}, 120);
        const std::string aov = make_aov(dir, "face.exr");
        expect_clean_failure({aov, "--relight-from", dir + "/live.png", "-o", out}, dir, {aov},
                             "FIFO", {}, 120);
        expect_clean_failure({aov, "--relight-env", dir + "/live.png", "-o", out}, dir, {aov},
                             "FIFO", {}, 120);
    }
    ASSERT_EQ(::mkfifo((dir + "/dead.exr").c_str(), 0600), 0);
    expect_clean_failure({dir + "/dead.exr", "--info"}, dir, {}, "FIFO", {}, 120);
    // Files the host hands to libraries that would block on them.
    const std::string aov = dir + "/face.exr";
    expect_clean_failure({"--colorconfig", dir + "/dead.exr", aov, "-o", out}, dir, {aov}, "FIFO",
                         {}, 120);
    expect_clean_failure({"--landmark-model", "/dev/zero", aov, "-o", out}, dir, {aov},
                         "is a device", {}, 120);
}

TEST(CliHostileInputs, PluginPathLibrariesRunNoCodeUnlessTheyArePluginsAndNeeded)
{
    // A library without the entry point is refused from its dynamic symbol table: its
    // constructor never runs. A real plugin is loaded only when the command line needs a command.
    const std::string dir = scratch_dir();
    const std::string path = dir + "/plugins";
    fs::create_directories(path);
    for (const char* so : {"constructor_only.so", "marker_plugin.so"})
        fs::copy_file(std::string(FACERELIGHT_TEST_PLUGIN_DIR) + "/" + so, path + "/" + so);
    write_file(path + "/text.so", "not a library\n");
    const std::string real = file_bytes(path + "/marker_plugin.so");
    write_file(path + "/cut.so", real.substr(0, real.size() / 3));
    ASSERT_EQ(::mkfifo((path + "/fifo.so").c_str(), 0600), 0);
    const std::string marker = dir + "/marker.txt";
    const std::map<std::string, std::string> env = {{"FACERELIGHT_PLUGIN_PATH", path},
                                                    {"FACERELIGHT_TEST_MARKER", marker}};
    const std::string png = make_png(dir, "in.png");

    auto r = run_host({"--version"}, env, 120);
    EXPECT_EQ(r.status, 0) << r.err;
    r = run_host({png, "-o", dir + "/out.exr"}, env, 120);
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_FALSE(fs::exists(marker)) << file_bytes(marker);

    r = run_host({"--plugins"}, env, 120);
    EXPECT_FALSE(r.timed_out) << "a FIFO in the plugin path hangs the host";
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(file_bytes(marker), "marker_plugin\n");
    EXPECT_NE(r.out.find("test_marker"), std::string::npos) << r.out;
    for (const std::string& refusal :
         {"constructor_only.so: not a facerelight plugin (no facerelight_plugin_entry)",
          "fifo.so: not a regular file", "text.so: not an ELF file"})
        EXPECT_NE(r.out.find(refusal), std::string::npos) << refusal << "\n" << r.out;
    EXPECT_NE(r.out.find("refused " + path + "/cut.so"), std::string::npos) << r.out;

    fs::remove(marker);
    r = run_host({"--test-marker"}, env, 120);
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(file_bytes(marker), "marker_plugin\n");
    EXPECT_NE(run_host({"--help"}).out.find("trust"), std::string::npos);
}

TEST(CliHostileInputs, ControlBytesInArgumentsAreEscapedInMessages)
{
    const std::string dir = scratch_dir();
    const std::string aov = make_aov(dir, "face.exr");
    const std::string esc = "\x1b]0;owned\x07\x1b[2J";
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{dir + "/" + esc + ".png", "-o", dir + "/o.exr"},
          {aov, "--relight", esc + "loop", "-o", dir + "/o.exr"},
          {aov, "--" + esc},
          {aov, "--relight:mode=" + esc, "loop"}}) {
        const auto r = expect_clean_failure(args, dir, {aov});
        EXPECT_EQ(r.err.find('\x1b'), std::string::npos) << r.err;
        EXPECT_EQ(r.err.find('\x07'), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("\\x1b]0;owned\\x07\\x1b[2J"), std::string::npos) << r.err;
    }
}

TEST(CliHostileInputs, MultiPartExrsAndFutureAovVersionsAreSaidAloud)
{
    const std::string dir = scratch_dir();
    // A two-part EXR: its first part is read, with a warning.
    for (const char* p : {"a", "b"}) {
        const auto r = run_program({"oiiotool", "--pattern", "constant:color=0.5", "16x8", "1",
                                    "-d", "half", "-o", dir + "/" + p + ".exr"});
        ASSERT_EQ(r.status, 0) << r.err;
    }
    auto r = run_program(
        {"oiiotool", dir + "/a.exr", dir + "/b.exr", "--siappend", "-o", dir + "/parts.exr"});
    ASSERT_EQ(r.status, 0) << r.err;
    r = run_host({dir + "/parts.exr", "-o", dir + "/one.exr"});
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("warning: " + dir + "/parts.exr: a multi-part OpenEXR file of 2 parts"),
              std::string::npos)
        << r.err;
    // An AOV file of a version this facerelight does not know.
    SyntheticAovOptions so;
    so.width = so.height = 32;
    Image future = make_synthetic_aov(so);
    future.metadata().set_int("facerelight:aovVersion", 99);
    write_image(dir + "/future.exr", future);
    expect_clean_failure({dir + "/future.exr", "--relight", "loop", "-o", dir + "/lit.exr"}, dir,
                         {dir + "/future.exr"}, "facerelight:aovVersion 99 is not a version");
}

TEST(CliHostileInputs, ASidewaysPhonePhotoIsDecomposedUpright)
{
    // The photo's pixels stored turned 90 degrees clockwise, with EXIF Orientation 8 saying how
    // to show it: before issue 20 the detector saw a sideways face ("no face found").
    FR_REQUIRE_SHARED(photo, "data/faces/lfpw_image_0004.png");
    const std::string dir = scratch_dir();
    const std::string sideways = dir + "/sideways.tif";
    const auto r0 = run_program({"oiiotool", photo, "--rotate90", "--attrib:type=int",
                                 "Orientation", "8", "-d", "uint8", "-o", sideways});
    ASSERT_EQ(r0.status, 0) << r0.err;
    const auto r = run_host({sideways, "--decompose", "-o", dir + "/face.exr"});
    ASSERT_EQ(r.status, 0) << r.err;
    const Image upright = read_image(photo), aov = read_image(dir + "/face.exr");
    EXPECT_EQ(aov.width(), upright.width());
    EXPECT_EQ(aov.height(), upright.height());
}

TEST(CliHostileInputs, AModelFolderThatDoesNotExistIsAnErrorNamingIt)
{
    // $FACERELIGHT_MODEL_DIR names the one folder searched: a wrong one is not silently replaced
    // by a model compiled in from the build tree.
    const std::string dir = scratch_dir();
    const std::string png = make_png(dir, "photo.png");
    expect_clean_failure({png, "--decompose", "-o", dir + "/face.exr"}, dir, {png},
                         "/nonexistent-sfm-folder",
                         {{"FACERELIGHT_MODEL_DIR", "/nonexistent-sfm-folder"}});
}
