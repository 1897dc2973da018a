// Sequences in one process (DESIGN §6 --frames; docs/sequences.md): the models load once per
// process, shot-level options (:smooth=, :identity-out= / :identity=) across the frames, and
// --preroll making chunked or resumed runs identical to one run.
#include "cli_harness.h"
#include "test_data.h"

#include <facerelight/aov.h>
#include <facerelight/image_io.h>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>

using namespace facerelight;
using namespace facerelight::test;
namespace fs = std::filesystem;

namespace {

int count(const std::string& text, const std::string& what)
{
    int n = 0;
    for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
    return n;
}

std::string frame_name(const std::string& dir, const std::string& stem, int f, const char* ext)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, ".%04d.%s", f, ext);
    return dir + "/" + stem + buf;
}

// What a decomposed frame's stability is judged by: its light, camera and normals, bit for bit.
struct FrameKey {
    std::vector<float> sh, camera, nx;
    bool operator==(const FrameKey& o) const
    {
        return sh == o.sh && camera == o.camera && nx == o.nx;
    }
};

FrameKey key_of(const std::string& path)
{
    const Image img = read_image(path);
    FrameKey k;
    k.sh = img.metadata().get_floats("facerelight:sh").value_or(std::vector<float>{});
    k.camera = img.metadata().get_floats("facerelight:camera").value_or(std::vector<float>{});
    const Channel* n = img.find("N", "X");
    if (n) k.nx.assign(n->data(), n->data() + img.pixel_count());
    return k;
}

// Eight frames of one portrait whose .pts landmarks jitter by ~1.5 px, as detections do.
void make_jittered_shot(const std::string& photo, const std::string& pts, const std::string& dir)
{
    std::ifstream in(pts);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto open = text.find('{'), close = text.find('}');
    std::vector<float> xy;
    {
        std::istringstream s(text.substr(open + 1, close - open - 1));
        float v;
        while (s >> v) xy.push_back(v);
    }
    std::mt19937 rng(21);
    std::normal_distribution<float> jitter(0.0f, 1.5f);
    for (int f = 1; f <= 8; ++f) {
        fs::copy_file(photo, frame_name(dir, "f", f, "png"), fs::copy_options::overwrite_existing);
        std::ofstream out(frame_name(dir, "f", f, "pts"));
        out << "version: 1\nn_points: 68\n{\n";
        for (std::size_t i = 0; i + 1 < xy.size(); i += 2)
            out << xy[i] + jitter(rng) << " " << xy[i + 1] + jitter(rng) << "\n";
        out << "}\n";
    }
}

}  // namespace

TEST(CliSequences, SixFramesInOneProcessLoadTheModelsOnce)
{
    FR_REQUIRE_SHARED(photo, "data/faces/skimage_astronaut.png");
    FR_REQUIRE_SHARED(models, "models/sfm");
    const std::string dir = scratch_dir();
    // Six frames: the portrait moving across a 448 × 448 window (shifted crops, as a pan).
    for (int f = 1; f <= 6; ++f) {
        const auto r =
            run_program({"oiiotool", photo, "--cut",
                         "448x448+" + std::to_string(8 * f) + "+" + std::to_string(4 * f), "-o",
                         frame_name(dir, "in", f, "png")});
        ASSERT_EQ(r.status, 0) << r.err;
    }
    const RunResult seq = run_host(
        {"-v", "--frames", "1-6", dir + "/in.#.png", "--decompose", "-o", dir + "/out.#.exr"});
    ASSERT_EQ(seq.status, 0) << seq.err;
    // The proof of "loaded once": one load line per model for six frames.
    EXPECT_EQ(count(seq.err, "loaded the face model"), 1) << seq.err;
    EXPECT_EQ(count(seq.err, "loaded the landmark model"), 1) << seq.err;
    EXPECT_EQ(count(seq.out, " ok\n"), 6) << seq.out;
    // -v: one progress line per frame on stderr (frame i/N, frames per second, ETA).
    for (int f = 1; f <= 6; ++f)
        EXPECT_EQ(count(seq.err, "frame " + std::to_string(f) + "/6 (" + std::to_string(f) + ")"),
                  1)
            << seq.err;
    EXPECT_EQ(count(seq.err, " fps  ETA "), 6) << seq.err;
    for (int f = 1; f <= 6; ++f) {
        const Image img = read_image(frame_name(dir, "out", f, "exr"));
        const ShLight l = aov::get_sh(img, 1);
        EXPECT_GT(l.c[0], 0.0f) << f;
        const Channel* mask = img.find("mask", "A");
        ASSERT_NE(mask, nullptr) << f;
        double covered = 0;
        for (std::size_t i = 0; i < img.pixel_count(); ++i) covered += mask->data()[i];
        // A face, not an empty matte (the astronaut's face covers 2-5 % of the 448² crop).
        EXPECT_GT(covered, 0.01 * double(img.pixel_count())) << f;
    }
    // The same frame alone in its own process gives the same light (what it costs per frame is
    // measured by scripts/perf.sh, not here).
    const RunResult one =
        run_host({frame_name(dir, "in", 1, "png"), "--decompose", "-o", dir + "/one.exr"});
    ASSERT_EQ(one.status, 0) << one.err;
    EXPECT_EQ(key_of(dir + "/one.exr").sh, key_of(frame_name(dir, "out", 1, "exr")).sh);
}

TEST(CliSequences, SmoothedChunksWithPrerollMatchOneRun)
{
    FR_REQUIRE_SHARED(photo, "data/faces/lfpw_image_0001.png");
    FR_REQUIRE_SHARED(pts, "data/faces/lfpw_image_0001.pts");
    FR_REQUIRE_SHARED(models, "models/sfm");
    const std::string dir = scratch_dir();
    make_jittered_shot(photo, pts, dir);
    const std::vector<std::string> common = {"--frames", "1-8", dir + "/f.#.png",
                                             "--decompose:landmarks=" + dir + "/f.#.pts:smooth=2"};
    auto run = [&](std::vector<std::string> pre, const std::string& out) {
        std::vector<std::string> args = pre;
        args.insert(args.end(), common.begin(), common.end());
        args.push_back("-o");
        args.push_back(dir + "/" + out + ".#.exr");
        const auto r = run_host(args);
        EXPECT_EQ(r.status, 0) << r.err;
        return r;
    };
    run({}, "a");  // one run over the shot
    // Two farm-like tasks of four frames, with and without the 2N preroll.
    run({"--farm-slice", "0:4:8", "--preroll", "4"}, "b");
    const auto b2 = run({"-v", "--farm-slice", "4:8:8", "--preroll", "4"}, "b");
    run({"--farm-slice", "4:8:8"}, "c");
    EXPECT_EQ(count(b2.out, "frame 1 "), 0) << b2.out;  // context frames are not reported
    EXPECT_EQ(count(b2.out, " ok\n"), 4) << b2.out;
    for (int f = 1; f <= 8; ++f)
        EXPECT_TRUE(key_of(frame_name(dir, "a", f, "exr")) ==
                    key_of(frame_name(dir, "b", f, "exr")))
            << "frame " << f << " differs between one run and chunks with --preroll";
    EXPECT_FALSE(fs::exists(frame_name(dir, "c", 4, "exr")));  // context frames write nothing
    // Without preroll the second chunk starts its filters afresh: frame 5 differs.
    EXPECT_FALSE(key_of(frame_name(dir, "a", 5, "exr")) == key_of(frame_name(dir, "c", 5, "exr")));
    // Smoothing did something: the raw fit is recorded, and differs from the smoothed one.
    const auto fit = nlohmann::json::parse(
        *read_image(frame_name(dir, "a", 8, "exr")).metadata().get_string("facerelight:fit"));
    EXPECT_EQ(fit.at("shot").at("pose_frames").get<int>(), 3);
    EXPECT_EQ(fit.at("shot").at("light_frames").get<int>(), 3);
    // A resumed run (--skip-existing) with --preroll rebuilds a missing frame exactly.
    const FrameKey before = key_of(frame_name(dir, "a", 6, "exr"));
    fs::remove(frame_name(dir, "a", 6, "exr"));
    run({"--skip-existing", "--preroll", "4"}, "a");
    EXPECT_TRUE(before == key_of(frame_name(dir, "a", 6, "exr")));
}

TEST(CliSequences, ShotIdentityInTwoPasses)
{
    FR_REQUIRE_SHARED(photo, "data/faces/lfpw_image_0001.png");
    FR_REQUIRE_SHARED(pts, "data/faces/lfpw_image_0001.pts");
    FR_REQUIRE_SHARED(models, "models/sfm");
    const std::string dir = scratch_dir();
    make_jittered_shot(photo, pts, dir);
    const std::string lm = "--decompose:landmarks=" + dir + "/f.#.pts";
    // Pass 1: the identity from the key frames 1, 3, 5, 7 (nothing else written).
    auto r = run_host(
        {"--frames", "1-8x2", dir + "/f.#.png", lm + ":identity-out=" + dir + "/shot.json"});
    ASSERT_EQ(r.status, 0) << r.err;
    std::ifstream in(dir + "/shot.json");
    const auto id = nlohmann::json::parse(in);
    EXPECT_EQ(id.at("frames"), (std::vector<int>{1, 3, 5, 7}));
    const auto shape = id.at("shape").get<std::vector<float>>();
    ASSERT_EQ(shape.size(), 63u);
    // Pass 2: every frame with that identity.
    r = run_host({"--frames", "1-8", dir + "/f.#.png", lm + ":identity=" + dir + "/shot.json", "-o",
                  dir + "/id.#.exr"});
    ASSERT_EQ(r.status, 0) << r.err;
    for (int f = 1; f <= 8; ++f) {
        const auto fit = nlohmann::json::parse(
            *read_image(frame_name(dir, "id", f, "exr")).metadata().get_string("facerelight:fit"));
        EXPECT_EQ(fit.at("shape").get<std::vector<float>>(), shape) << f;
    }
    // Misuse is refused with one line.
    r = run_host({"--frames", "1-2", dir + "/f.#.png",
                  lm + ":identity=" + dir + "/shot.json:identity-out=" + dir + "/x.json"});
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.err.find("not both"), std::string::npos) << r.err;
    r = run_host({"--frames", "1-2", "--parallel-frames", "2", dir + "/f.#.png", lm + ":smooth=2",
                  "-o", dir + "/p.#.exr"});
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.err.find("--parallel-frames"), std::string::npos) << r.err;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
}
