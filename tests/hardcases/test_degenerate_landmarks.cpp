// Family: collinear and out-of-image landmarks. A .pts whose points lie on a line (or on one
// point) determines no camera; a face entirely outside the photo covers no pixel. Both are clean
// one-line errors — from the library and from the command line, which then writes nothing —
// while a face half outside the frame is decomposed on the half that is inside.
#include "hardcase_util.h"

#include "cli_harness.h"
#include "test_data.h"

#include <facerelight/error.h>
#include <facerelight/image_io.h>

#include <gtest/gtest.h>

#include <fstream>
#include <utility>

using namespace facerelight;
using namespace facerelight::hardcase;
using facerelight::test::file_bytes;
using facerelight::test::line_count;
using facerelight::test::list_dir;
using facerelight::test::run_host;

namespace {

std::string write_landmarks(const std::string& dir, const std::string& name, const Landmarks& lm)
{
    const std::string path = dir + "/" + name + ".pts";
    write_pts(path, lm, 1);
    return path;
}

void expect_cli_refuses(const std::string& dir, const std::string& photo, const std::string& pts,
                        const std::string& why)
{
    const std::string before = file_bytes(photo), pts_before = file_bytes(pts);
    const auto files = list_dir(dir);
    const auto r = run_host({photo, "--decompose:landmarks=" + pts, "-o", dir + "/out.exr"});
    EXPECT_NE(r.status, 0) << why;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("facerelight: error: ", 0), 0u) << r.err;
    EXPECT_EQ(list_dir(dir), files) << why << ": a file was left behind";
    EXPECT_EQ(file_bytes(photo), before);
    EXPECT_EQ(file_bytes(pts), pts_before);
}

}  // namespace

TEST(DegenerateLandmarks, CollinearOrCoincidentLandmarksAreOneLineErrors)
{
    FR_REQUIRE_SHARED(photo_path, "data/faces/lfpw_image_0001.png");
    FR_REQUIRE_SHARED(model, "models/sfm/sfm_shape_3448.bin");
    const std::string dir = test::scratch_dir();
    Landmarks line, point, vertical;
    for (int i = 0; i < kLandmarkCount; ++i) {
        line[std::size_t(i)] = Eigen::Vector2f(100.0f + 3.0f * i, 200.0f + 1.5f * i);
        point[std::size_t(i)] = Eigen::Vector2f(206.0f, 300.0f);
        vertical[std::size_t(i)] = Eigen::Vector2f(206.0f, 100.0f + 5.0f * i);
    }
    const Image photo = load_photo(photo_path);
    for (const auto& [name, lm] :
         {std::pair{"collinear", line}, {"coincident", point}, {"vertical", vertical}}) {
        SCOPED_TRACE(name);
        const std::string pts = write_landmarks(dir, name, lm);
        DecomposeOptions o;
        o.landmarks_file = pts;
        try {
            shared_decomposer().decompose(photo, color_config(), o);
            ADD_FAILURE() << "no error";
        } catch (const Error& e) {
            const std::string m = e.what();
            EXPECT_EQ(m.find('\n'), std::string::npos) << m;
            EXPECT_FALSE(m.empty());
        }
    }
    // The same through the command line, which leaves no output and its inputs as they were.
    const std::string cli = test::scratch_dir();
    const std::string png = cli + "/face.png";
    {
        std::ifstream in(photo_path, std::ios::binary);
        std::ofstream(png, std::ios::binary) << in.rdbuf();  // a scratch copy, never committed
    }
    expect_cli_refuses(cli, png, write_landmarks(cli, "collinear", line), "collinear");
    expect_cli_refuses(cli, png, write_landmarks(cli, "coincident", point), "coincident");
}

TEST(DegenerateLandmarks, FaceOutsideTheImageIsAnErrorFaceHalfOutsideIsDecomposed)
{
    FR_REQUIRE_SHARED(photo_path, "data/faces/lfpw_image_0001.png");
    FR_REQUIRE_SHARED(pts_path, "data/faces/lfpw_image_0001.pts");
    FR_REQUIRE_SHARED(model, "models/sfm/sfm_shape_3448.bin");
    const std::string dir = test::scratch_dir();
    const Image photo = load_photo(photo_path);
    const Landmarks lm = read_pts(pts_path, 1);

    // Entirely outside (to the right and below): nothing to rasterise.
    Landmarks away = lm;
    for (auto& p : away) p += Eigen::Vector2f(5000.0f, 3000.0f);
    DecomposeOptions o;
    o.landmarks_file = write_landmarks(dir, "away", away);
    try {
        shared_decomposer().decompose(photo, color_config(), o);
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("outside the image"), std::string::npos) << e.what();
    }

    // Half outside the left edge: decomposed on what is inside.
    float x0 = 1e9f, x1 = -1e9f;
    for (const auto& p : lm) {
        x0 = std::min(x0, p.x());
        x1 = std::max(x1, p.x());
    }
    Landmarks half = lm;
    for (auto& p : half) p.x() -= x0 + 0.5f * (x1 - x0);
    o.landmarks_file = write_landmarks(dir, "half", half);
    const Image aov = decompose_twice(shared_decomposer(), photo, o);
    const float* mask = aov.find("mask.A")->data();
    std::size_t covered = 0;
    for (std::size_t i = 0; i < aov.pixel_count(); ++i) covered += mask[i] > 0.0f ? 1 : 0;
    EXPECT_GT(covered, 2000u);
    EXPECT_TRUE(channel_within(aov, "albedo.R", 0.0f, 20.0f));
    EXPECT_TRUE(channel_within(aov, "confidence.Y", 0.0f, 1.0f));
    // Landmarks are stored as given (outside the image too), finite.
    const auto stored = aov.metadata().get_floats("facerelight:landmarks");
    ASSERT_TRUE(stored && stored->size() == 136u);
    EXPECT_LT((*stored)[0], 0.0f);
}

TEST(DegenerateLandmarks, HugeCoordinatesAreMissingOrRefusedNeverNaN)
{
    FR_REQUIRE_SHARED(photo_path, "data/faces/lfpw_image_0001.png");
    FR_REQUIRE_SHARED(pts_path, "data/faces/lfpw_image_0001.pts");
    FR_REQUIRE_SHARED(model, "models/sfm/sfm_shape_3448.bin");
    const std::string dir = test::scratch_dir();
    const Image photo = load_photo(photo_path);
    const Landmarks lm = read_pts(pts_path, 1);
    // A few landmarks thrown far away (beyond ±1e9 px: treated as missing by the fit).
    Landmarks some = lm;
    for (int i : {0, 8, 16, 30, 48}) some[std::size_t(i)] = Eigen::Vector2f(3e9f, -3e9f);
    DecomposeOptions o;
    o.landmarks_file = write_landmarks(dir, "some_missing", some);
    const Image aov = decompose_twice(shared_decomposer(), photo, o);
    EXPECT_TRUE(channel_within(aov, "mask.A", 0.0f, 1.0f));
    // A face a million times too large: its projection misses the frame or covers it; either a
    // clean error or finite layers.
    Landmarks big = lm;
    for (auto& p : big) p = (p - lm[30]) * 1e6f + lm[30];
    o.landmarks_file = write_landmarks(dir, "huge", big);
    try {
        const Image huge = shared_decomposer().decompose(photo, color_config(), o);
        EXPECT_TRUE(all_finite(huge));
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
}
