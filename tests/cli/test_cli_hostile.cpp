// Hostile input for the `facerelight` command: missing, empty, truncated and mislabelled image
// files, a PNG header claiming 100000 × 100000 pixels, EXRs without the AOV layers or cut short,
// malformed and wrong-typed style/scene JSON, unknown styles, light types, options and option
// values, unwritable output paths. Each run must end with exactly one stderr line
// "facerelight: error: …", a non-zero exit status, no output (or temporary) file left behind and
// every input byte-identical afterwards (DESIGN §6).
#include "cli_harness.h"
#include "hostile_util.h"
#include "test_data.h"

#include <facerelight/image_io.h>
#include <facerelight/relight.h>

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>

using namespace facerelight;
using namespace facerelight::test;
namespace fs = std::filesystem;

namespace {

std::uint32_t crc32(const std::string& bytes)
{
    std::uint32_t c = 0xffffffffu;
    for (unsigned char b : bytes) {
        c ^= b;
        for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return ~c;
}

std::string be32(std::uint32_t v)
{
    return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
}

// A valid PNG signature and IHDR (correct CRC) claiming width × height 8-bit RGB, then an IDAT
// of a few bytes and IEND: a header that lies about its size.
std::string png_header_claiming(std::uint32_t width, std::uint32_t height)
{
    std::string png = "\x89PNG\r\n\x1a\n";
    auto chunk = [&](const std::string& type, const std::string& data) {
        png += be32(std::uint32_t(data.size())) + type + data + be32(crc32(type + data));
    };
    chunk("IHDR", be32(width) + be32(height) + std::string("\x08\x02\x00\x00\x00", 5));
    chunk("IDAT", std::string("\x78\x9c\x63\x60\x00\x00\x00\x02\x00\x01", 10));
    chunk("IEND", "");
    return png;
}

}  // namespace

TEST(CliHostile, MissingEmptyAndTruncatedImages)
{
    const std::string dir = scratch_dir();
    const std::string out = dir + "/out.exr";
    expect_clean_failure({dir + "/missing.png", "-o", out}, dir, {}, "no such file");
    expect_clean_failure({dir + "/missing.exr", "--relight", "loop", "-o", out}, dir, {});
    for (const char* name : {"empty.png", "empty.jpg", "empty.exr", "empty.tif"}) {
        write_file(dir + "/" + name, "");
        expect_clean_failure({dir + "/" + name, "-o", out}, dir, {dir + "/" + name});
    }
    const std::string png = make_png(dir, "whole.png");
    const std::string bytes = file_bytes(png);
    const auto jpg = run_program({"oiiotool", png, "-o", dir + "/whole.jpg"});
    ASSERT_EQ(jpg.status, 0) << jpg.err;
    const std::string jbytes = file_bytes(dir + "/whole.jpg");
    // Cut in the signature, in IHDR, in the pixel data (IDAT), and just before IEND.
    for (std::size_t cut : {std::size_t(8), std::size_t(30), bytes.size() / 2, bytes.size() - 13}) {
        write_file(dir + "/cut.png", bytes.substr(0, cut));
        expect_clean_failure({dir + "/cut.png", "-o", out}, dir, {dir + "/cut.png"});
    }
    for (std::size_t cut : {std::size_t(2), std::size_t(100), jbytes.size() / 3}) {
        write_file(dir + "/cut.jpg", jbytes.substr(0, cut));
        expect_clean_failure({dir + "/cut.jpg", "-o", out}, dir, {dir + "/cut.jpg"});
    }
    // A folder where a file is expected.
    fs::create_directories(dir + "/folder.png");
    expect_clean_failure({dir + "/folder.png", "-o", out}, dir, {}, "is a folder");
}

TEST(CliHostile, MislabelledFiles)
{
    const std::string dir = scratch_dir();
    const std::string out = dir + "/out.exr";
    // Text named as images.
    write_file(dir + "/text.exr", "this is not an OpenEXR file\n");
    write_file(dir + "/text.png", "{\"lights\": []}\n");
    expect_clean_failure({dir + "/text.exr", "--info"}, dir, {dir + "/text.exr"});
    expect_clean_failure({dir + "/text.exr", "--relight", "loop", "-o", out}, dir,
                         {dir + "/text.exr"});
    expect_clean_failure({dir + "/text.png", "-o", out}, dir, {dir + "/text.png"});
    // A JPEG named .png is a valid image under the wrong name: OIIO reads files by their content,
    // so it is read as the JPEG it is (as oiiotool does), and gives the same pixels.
    const std::string png = make_png(dir, "src.png");
    ASSERT_EQ(run_program({"oiiotool", png, "-o", dir + "/real.jpg"}).status, 0);
    fs::copy_file(dir + "/real.jpg", dir + "/fake.png");
    auto r = run_host({dir + "/fake.png", "-o", dir + "/a.exr"});
    ASSERT_EQ(r.status, 0) << r.err;
    r = run_host({dir + "/real.jpg", "-o", dir + "/b.exr"});
    ASSERT_EQ(r.status, 0) << r.err;
    const Image a = read_image(dir + "/a.exr"), b = read_image(dir + "/b.exr");
    ASSERT_EQ(a.pixel_count(), b.pixel_count());
    for (const char* c : {"R", "G", "B"})
        for (std::size_t i = 0; i < a.pixel_count(); ++i)
            ASSERT_EQ(a.find(c)->data()[i], b.find(c)->data()[i]) << c << i;
    // …and a JPEG named .png that is cut short is an error like any truncated file.
    const std::string jb = file_bytes(dir + "/real.jpg");
    write_file(dir + "/cutfake.png", jb.substr(0, jb.size() / 3));
    expect_clean_failure({dir + "/cutfake.png", "-o", out}, dir, {dir + "/cutfake.png"});
    // An AOV EXR named .png.
    const std::string aov = make_aov(dir, "aov.exr");
    fs::copy_file(aov, dir + "/aov.png");
    r = run_host({dir + "/aov.png", "--relight", "loop", "-o", dir + "/lit.exr"});
    EXPECT_EQ(r.status, 0) << r.err;  // read as the EXR it is
}

TEST(CliHostile, PngHeaderClaimingTenGigapixelsIsRefusedBeforeAllocating)
{
    const std::string dir = scratch_dir();
    const std::string huge = dir + "/huge.png";
    write_file(huge, png_header_claiming(100000, 100000));
    expect_clean_failure({huge, "-o", dir + "/out.exr"}, dir, {huge}, "above the limit of");
    expect_clean_failure({huge, "--info"}, dir, {huge}, "100000x100000");
    // The limit is documented and configurable.
    const auto help = run_host({"--help"});
    EXPECT_NE(help.out.find("--max-pixels N"), std::string::npos);
    EXPECT_NE(help.out.find("134217728"), std::string::npos);
    const std::string png = make_png(dir, "small.png");  // 64 × 64 = 4096 pixels
    expect_clean_failure({"--max-pixels", "4095", png, "-o", dir + "/out.exr"}, dir, {png},
                         "above the limit of 4095 pixels");
    auto r = run_host({"--max-pixels", "4096", png, "-o", dir + "/ok.exr"});
    EXPECT_EQ(r.status, 0) << r.err;
    fs::remove(dir + "/ok.exr");
    for (const char* bad : {"0", "-5", "many", "1e9", "99999999999999999999"})
        expect_clean_failure({"--max-pixels", bad, png, "-o", dir + "/out.exr"}, dir, {png},
                             "--max-pixels");
    // The limit also applies to images read by commands.
    const std::string aov = make_aov(dir, "face.exr");
    expect_clean_failure({"--max-pixels", "100", aov, "--relight", "loop", "-o", dir + "/o.exr"},
                         dir, {aov}, "above the limit");
    const std::string big = make_aov(dir, "other.exr");
    r = run_host({"--max-pixels", "5000", aov, "--relight-from", big, "-o", dir + "/o.exr"});
    EXPECT_EQ(r.status, 0) << r.err;
    fs::remove(dir + "/o.exr");
    write_file(dir + "/huge.exr", file_bytes(huge));  // a PNG named .exr claiming 10 Gpx
    expect_clean_failure({aov, "--relight-from", dir + "/huge.exr", "-o", dir + "/o.exr"}, dir,
                         {aov, dir + "/huge.exr"}, "above the limit");
}

TEST(CliHostile, ExrWithoutAovLayersOrCutShort)
{
    const std::string dir = scratch_dir();
    const std::string out = dir + "/out.exr";
    const auto w = run_program({"oiiotool", "--pattern", "constant:color=0.2,0.3,0.4", "32x32", "3",
                                "-d", "half", "-o", dir + "/plain.exr"});
    ASSERT_EQ(w.status, 0) << w.err;
    const std::string plain = dir + "/plain.exr";
    expect_clean_failure({plain, "--relight", "loop", "-o", out}, dir, {plain}, "missing layer");
    expect_clean_failure({plain, "--scene", "/nonexistent.json", "-o", out}, dir, {plain});
    expect_clean_failure({plain, "--savestyle", dir + "/s.json"}, dir, {plain}, "facerelight:sh");
    // Only some layers: the first missing one is named.
    SyntheticAovOptions so;
    so.width = so.height = 32;
    Image partial = make_synthetic_aov(so);
    for (const char* c : {"albedo.R", "albedo.G", "albedo.B"}) partial.remove_channel(c);
    write_image(dir + "/partial.exr", partial);
    expect_clean_failure({dir + "/partial.exr", "--relight", "loop", "-o", out}, dir,
                         {dir + "/partial.exr"}, "albedo");
    // Truncated AOV EXRs: in the header, in the offset table, in the pixel data, at the end.
    const std::string aov = make_aov(dir, "aov.exr");
    const std::string bytes = file_bytes(aov);
    for (std::size_t cut :
         {std::size_t(4), std::size_t(40), std::size_t(300), bytes.size() / 2, bytes.size() - 1}) {
        const std::string cutp = dir + "/cut.exr";
        write_file(cutp, bytes.substr(0, cut));
        expect_clean_failure({cutp, "--relight", "loop", "-o", out}, dir, {cutp});
        expect_clean_failure({aov, "--relight-from", cutp, "-o", out}, dir, {aov, cutp});
    }
    // Flipped bytes in the pixel data of an uncompressed copy and of the ZIP one.
    std::string corrupt = bytes;
    for (std::size_t i = bytes.size() / 2; i < bytes.size() / 2 + 64; ++i)
        corrupt[i] = char(~corrupt[i]);
    write_file(dir + "/corrupt.exr", corrupt);
    const auto r = run_host({dir + "/corrupt.exr", "--relight", "loop", "-o", out});
    if (r.status != 0) {
        EXPECT_EQ(line_count(r.err), 1) << r.err;
        EXPECT_FALSE(fs::exists(out));
    }
    EXPECT_LT(r.status, 128) << "killed by a signal";
}

TEST(CliHostile, MalformedAndWrongTypedStyleAndSceneJson)
{
    const std::string dir = scratch_dir();
    const std::string aov = make_aov(dir, "face.exr");
    const std::string out = dir + "/out.exr";
    const std::pair<const char*, const char*> cases[] = {
        {"{\"lights\": [", "scene"},
        {"", "scene"},
        {"\xff\xfe\x00garbage", "scene"},
        {"[1, 2, 3]", "scene"},
        {"{\"lights\": 5}", "lights"},
        {"{\"lights\": []}", "scene"},
        {"{\"lights\": [{\"type\": \"directional\", \"azimuth\": 0, \"intensity\": \"bright\"}]}",
         "intensity"},
        {"{\"lights\": [{\"type\": \"directional\", \"azimuth\": 0, \"intensity\": -2}]}",
         "intensity"},
        {"{\"lights\": [{\"type\": \"directional\", \"azimuth\": 0, \"intesity\": 2}]}",
         "intesity"},
        {"{\"lights\": [{\"type\": \"laser\"}]}", "laser"},
        {"{\"lights\": [{\"type\": 7}]}", "type"},
        {"{\"lights\": [{\"type\": \"sh\", \"sh\": [1, 2, 3]}]}", "sh"},
        {"{\"lights\": [{\"type\": \"directional\", \"direction\": [0, 0, 0]}]}", "direction"},
        {"{\"lights\": [{\"type\": \"directional\", \"azimuth\": 1e999}]}", "scene"},
        {"{\"lights\": [{\"type\": \"directional\", \"azimuth\": 0, \"color\": [1, 1]}]}", "color"},
        {"{\"lights\": [{\"type\": \"env\", \"file\": \"nowhere.hdr\"}]}", "nowhere.hdr"},
        {"{\"lights\": [{\"type\": \"directional\", \"azimuth\": 0}], \"mode\": \"sideways\"}",
         "mode"},
        {"{\"lights\": [{\"type\": \"directional\", \"azimuth\": 0}], \"strength\": 3}",
         "strength"},
        {"{\"lights\": [{\"type\": \"directional\", \"azimuth\": 0, \"shadows\": {\"softness\": "
         "\"soft\"}}]}",
         "softness"},
    };
    int i = 0;
    for (const auto& [text, expect] : cases) {
        SCOPED_TRACE(text);
        const std::string scene = dir + "/scene" + std::to_string(i++) + ".json";
        write_file(scene, text);
        expect_clean_failure({aov, "--scene", scene, "-o", out}, dir, {aov, scene},
                             std::string(expect) == "scene" ? "" : expect);
        // The same text as a style.
        expect_clean_failure({aov, "--relight", scene, "-o", out}, dir, {aov, scene});
    }
    // A style missing its required keys, and one with both sh and lights.
    write_file(dir + "/nodesc.json",
               "{\"name\": \"x\", \"sh\": [" +
                   std::string("1,0,0,0,0,0,0,0,0,1,0,0,0,0,0,0,0,0,1,0,0,0,0,0,0,0,0") + "]}");
    expect_clean_failure({aov, "--relight", dir + "/nodesc.json", "-o", out}, dir,
                         {aov, dir + "/nodesc.json"}, "description");
    expect_clean_failure({aov, "--scene", dir + "/missing.json", "-o", out}, dir, {aov});
}

TEST(CliHostile, UnknownStylesCommandsOptionsAndValues)
{
    const std::string dir = scratch_dir();
    const std::string aov = make_aov(dir, "face.exr");
    const std::string out = dir + "/out.exr";
    const std::vector<std::vector<std::string>> runs = {
        {aov, "--relight", "nosuchstyle", "-o", out},
        {aov, "--relight:bogus=1", "loop", "-o", out},
        {aov, "--relight:mode=sideways", "loop", "-o", out},
        {aov, "--relight:strength=2", "loop", "-o", out},
        {aov, "--relight:strength=nan", "loop", "-o", out},
        {aov, "--relight:strength=", "loop", "-o", out},
        {aov, "--relight:feather=-3", "loop", "-o", out},
        {aov, "--relight:face=0", "loop", "-o", out},
        {aov, "--relight:face=7", "loop", "-o", out},
        {aov, "--relight:exact=maybe", "loop", "-o", out},
        {aov, "--relight"},
        {aov, "--relit", "loop", "-o", out},
        {aov, "-o:compression=lzw", out},
        {aov, "-o:bits=12", dir + "/out.png"},
        {aov, "-i:colorspace=NoSuchSpace", aov, "-o", out},
        {aov, "--colorconvert", "NoSuchSpace", "ACEScg", "-o", out},
        {"--threads", "-1", aov, "-o", out},
        {"--threads", "2x", aov, "-o", out},
        {"--frames", "1-", aov, "-o", out},
        {"--frames", "x-3", aov, "-o", out},  // (10-1 is a backwards range, as in oiiotool)
        {"--farm", "pbs", aov, "-o", out},
        {aov, "--farm", "slurm", "-o", out},
        {aov, "--decompose:order=3", "-o", out},
        {aov, "--decompose:albedo=magic", "-o", out},
        {aov, "--decompose:stride=-1", "-o", out},
        {aov, "--relight-env", dir + "/nomap.hdr", "-o", out},
        {"--colorconfig", dir + "/none.ocio", aov, "-o", out},
        {"--relight", "loop", "-o", out},  // nothing on the stack
    };
    for (const auto& args : runs) expect_clean_failure(args, dir, {aov});
}

TEST(CliHostile, UnwritableOutputPaths)
{
    const std::string dir = scratch_dir();
    const std::string aov = make_aov(dir, "face.exr");
    expect_clean_failure({aov, "-o", dir + "/no/such/folder/out.exr"}, dir, {aov}, "no folder");
    expect_clean_failure({aov, "--relight", "loop", "-o", dir + "/nofolder/out.png"}, dir, {aov});
    fs::create_directories(dir + "/isafolder.exr");
    expect_clean_failure({aov, "-o", dir + "/isafolder.exr"}, dir, {aov}, "is a folder");
    expect_clean_failure({aov, "-o", dir + "/out.unknownformat"}, dir, {aov});
    expect_clean_failure({aov, "-o", aov}, dir, {aov}, "inputs");
    expect_clean_failure({aov, "--relight", "loop", "--savestyle", dir + "/nofolder/s.json"}, dir,
                         {aov});

    // A read-only folder. Root ignores permission bits, so the case then uses a folder of
    // /proc, where nobody can create files.
    const std::string ro = dir + "/readonly";
    fs::create_directories(ro);
    ::chmod(ro.c_str(), 0555);
    const bool can_write = ::access(ro.c_str(), W_OK) == 0;
    const std::string target = can_write ? "/proc/self/facerelight-out.exr" : ro + "/out.exr";
    expect_clean_failure({aov, "-o", target}, dir, {aov});
    expect_clean_failure({aov, "--relight", "loop", "-o", target}, dir, {aov});
    if (!can_write) {
        EXPECT_TRUE(list_dir(ro).empty());
    }
    ::chmod(ro.c_str(), 0755);
    // A second output that fails after a first one succeeded: the first stays, complete; the
    // failing one leaves nothing, and the exit status says it failed.
    const auto r = run_host({aov, "-o", dir + "/first.exr", "-o", dir + "/missing/second.exr"});
    EXPECT_NE(r.status, 0);
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_TRUE(fs::exists(dir + "/first.exr"));
    for (const auto& name : list_dir(dir)) {
        EXPECT_EQ(name.find(".tmp"), std::string::npos) << name;
    }
}
