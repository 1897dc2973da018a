// .pts reading (strict, 1- or 0-based) and writing.
#include <facerelight/error.h>
#include <facerelight/landmarks.h>

#include "test_data.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace facerelight;
namespace fs = std::filesystem;

namespace {

std::string write_text(const std::string& dir, const std::string& name, const std::string& text)
{
    const std::string path = dir + "/" + name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

/// A well-formed file body with `n` points (i, 2i) and the given header lines.
std::string pts_text(int n, const std::string& header = "version: 1\nn_points: 68\n{\n",
                     const std::string& footer = "}\n")
{
    std::string s = header;
    for (int i = 0; i < n; ++i) s += std::to_string(i + 1) + ".5 " + std::to_string(2 * i) + "\n";
    return s + footer;
}

/// Expects read_pts to throw an Error whose message is one line, names the file and contains
/// `fragment`.
void expect_error(const std::string& path, const std::string& fragment, int base = 1)
{
    try {
        read_pts(path, base);
        ADD_FAILURE() << path << ": no error (expected '" << fragment << "')";
    } catch (const Error& e) {
        const std::string msg = e.what();
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
        EXPECT_NE(msg.find(fs::path(path).filename().string()), std::string::npos) << msg;
        EXPECT_NE(msg.find(fragment), std::string::npos) << "message: " << msg;
    }
}

}  // namespace

TEST(Pts, ReadsShared300WFileOneBased)
{
    FR_REQUIRE_SHARED(path, "data/faces/lfpw_image_0001.pts");
    const Landmarks p = read_pts(path);
    // First and last lines of the file: "115.167660 220.807529", "...", subtract 1.
    EXPECT_FLOAT_EQ(p[0].x(), 114.167660f);
    EXPECT_FLOAT_EQ(p[0].y(), 219.807529f);
    const Landmarks p0 = read_pts(path, 0);
    for (int i = 0; i < kLandmarkCount; ++i) {
        EXPECT_FLOAT_EQ(p0[std::size_t(i)].x() - 1.0f, p[std::size_t(i)].x());
        EXPECT_FLOAT_EQ(p0[std::size_t(i)].y() - 1.0f, p[std::size_t(i)].y());
    }
    // Outer eye corners 37 and 46 are about 106 px apart on this face (inter-ocular distance).
    const float iod = (p[36] - p[45]).norm();
    EXPECT_GT(iod, 80.0f);
    EXPECT_LT(iod, 140.0f);
}

TEST(Pts, ReadsEverySharedFile)
{
    FR_REQUIRE_SHARED(dir, "data/faces");
    int files = 0;
    for (const auto& entry : fs::directory_iterator(dir)) {
        if (entry.path().extension() != ".pts") continue;
        ++files;
        const Landmarks p = read_pts(entry.path().string());
        EXPECT_GT((p[36] - p[45]).norm(), 20.0f) << entry.path();
    }
    EXPECT_EQ(files, 8);
}

TEST(Pts, ReadsVocFileZeroBased)
{
    FR_REQUIRE_SHARED(path, "data/faces/voc_2008_002506_face0.pts");
    const Landmarks p = read_pts(path, 0);
    EXPECT_EQ(p[0], Eigen::Vector2f(117, 92));  // first line "117 92", kept as is
    EXPECT_EQ(p[1], Eigen::Vector2f(116, 105));
}

TEST(Pts, WriteReadRoundTripIsExact)
{
    const std::string dir = test::scratch_dir();
    Landmarks p{};
    for (int i = 0; i < kLandmarkCount; ++i)
        p[std::size_t(i)] = Eigen::Vector2f(0.1f * float(i) - 3.3f, 1000.0f / float(i + 3));
    write_pts(dir + "/a.pts", p);
    EXPECT_EQ(read_pts(dir + "/a.pts"), p);
    write_pts(dir + "/b.pts", p, 0);
    EXPECT_EQ(read_pts(dir + "/b.pts", 0), p);

    // 1-based on write: a point at the centre of the top-left pixel is written as "1 1".
    Landmarks q{};
    for (auto& v : q) v = Eigen::Vector2f(0, 0);
    write_pts(dir + "/c.pts", q);
    std::ifstream in(dir + "/c.pts");
    std::string l1, l2, l3, l4;
    std::getline(in, l1);
    std::getline(in, l2);
    std::getline(in, l3);
    std::getline(in, l4);
    EXPECT_EQ(l1, "version: 1");
    EXPECT_EQ(l2, "n_points: 68");
    EXPECT_EQ(l3, "{");
    EXPECT_EQ(l4, "1 1");
    // No temporary file is left behind.
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string()[0] == '.';
    EXPECT_EQ(n, 0);
}

TEST(Pts, AcceptsCrLfAndBlankLines)
{
    const std::string dir = test::scratch_dir();
    std::string text = pts_text(68, "\nversion: 1\r\nn_points:  68\r\n\r\n{\r\n");
    const Landmarks p = read_pts(write_text(dir, "crlf.pts", text));
    EXPECT_FLOAT_EQ(p[67].x(), 67.5f);
    EXPECT_FLOAT_EQ(p[67].y(), 133.0f);
}

TEST(Pts, RejectsMalformedFiles)
{
    const std::string d = test::scratch_dir();
    expect_error(d + "/missing.pts", "cannot read");
    expect_error(write_text(d, "empty.pts", ""), "empty file");
    expect_error(write_text(d, "blank.pts", "\n \n\t\n"), "empty file");
    expect_error(write_text(d, "noversion.pts", pts_text(68, "n_points: 68\n{\n")),
                 "expected 'version: N'");
    expect_error(write_text(d, "version2.pts", pts_text(68, "version: 2\nn_points: 68\n{\n")),
                 "unsupported .pts version 2");
    expect_error(write_text(d, "versionx.pts", pts_text(68, "version: one\nn_points: 68\n{\n")),
                 "expected an integer");
    expect_error(write_text(d, "count67.pts", pts_text(67, "version: 1\nn_points: 67\n{\n")),
                 "has 67 points, expected 68");
    expect_error(write_text(d, "count_nan.pts", pts_text(68, "version: 1\nn_points: 6x8\n{\n")),
                 "expected an integer");
    expect_error(write_text(d, "nobrace.pts", pts_text(68, "version: 1\nn_points: 68\n")),
                 "expected '{'");
    expect_error(write_text(d, "truncated.pts", pts_text(30, "version: 1\nn_points: 68\n{\n", "")),
                 "truncated after 30 of 68 points");
    expect_error(write_text(d, "early_close.pts", pts_text(67)), "'}' after 67 of 68 points");
    expect_error(write_text(d, "noclose.pts", pts_text(68, "version: 1\nn_points: 68\n{\n", "")),
                 "missing '}'");
    expect_error(write_text(d, "extra_point.pts", pts_text(69)), "expected '}' after 68 points");
    expect_error(write_text(d, "trailing.pts", pts_text(68) + "junk\n"), "unexpected text");

    // Point lines: each a whole pair of finite numbers.
    const std::string head = "version: 1\nn_points: 68\n{\n";
    for (const std::string& bad :
         {"1.0 abc", "nan 3", "3 inf", "-inf 2", "1 2 3", "1", "1.5x 2", "1,5 2", "0x10 2"}) {
        std::string text = head + bad + "\n" + pts_text(67, "");
        expect_error(write_text(d, "bad_point.pts", text), "expected two finite numbers");
    }
    expect_error(write_text(d, "binary.pts",
                            std::string("\x7f"
                                        "ELF\x01\x02\x00\x00",
                                        8)),
                 "expected 'version: N'");
    fs::create_directories(d + "/dir.pts");
    expect_error(d + "/dir.pts", "is a directory");
    expect_error(write_text(d, "ok.pts", pts_text(68)), "landmark base must be 0 or 1", 2);
}

TEST(Pts, WriteFailureNamesTheFile)
{
    Landmarks p{};
    for (auto& v : p) v = Eigen::Vector2f(1, 2);
    EXPECT_THROW(write_pts("/nonexistent-dir/x.pts", p), Error);
    p[3] = Eigen::Vector2f(std::nanf(""), 1);
    const std::string dir = test::scratch_dir();
    EXPECT_THROW(write_pts(dir + "/nan.pts", p), Error);
    EXPECT_FALSE(fs::exists(dir + "/nan.pts"));
}

TEST(LandmarkError, InterOcularNormalisation)
{
    Landmarks ref{};
    for (int i = 0; i < kLandmarkCount; ++i) ref[std::size_t(i)] = Eigen::Vector2f(float(i), 0);
    ref[36] = Eigen::Vector2f(0, 0);
    ref[45] = Eigen::Vector2f(100, 0);  // inter-ocular distance 100
    EXPECT_DOUBLE_EQ(landmark_error(ref, ref), 0.0);
    Landmarks moved = ref;
    for (auto& v : moved) v += Eigen::Vector2f(3, 4);  // every point 5 px off
    EXPECT_NEAR(landmark_error(moved, ref), 0.05, 1e-12);
    Landmarks one = ref;
    one[10] += Eigen::Vector2f(68, 0);  // one point 68 px off: mean 1 px
    EXPECT_NEAR(landmark_error(one, ref), 0.01, 1e-12);
    Landmarks degenerate = ref;
    degenerate[45] = degenerate[36];
    EXPECT_THROW(landmark_error(ref, degenerate), Error);
}
