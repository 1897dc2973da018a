// Reading synthetic eos files of every format version, and corrupt or truncated files: every
// fault gives a one-line Error naming the file, never a crash, an out-of-bounds read or a giant
// allocation. Corrupt copies go to scratch_dir().
#include <facerelight/error.h>
#include <facerelight/face_model.h>

#include "test_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace facerelight;
namespace fs = std::filesystem;

namespace {

// cereal BinaryArchive bytes (little-endian host).
struct Writer {
    std::string bytes;
    template <class T>
    void raw(T v)
    {
        bytes.append(reinterpret_cast<const char*>(&v), sizeof(T));
    }
    void u8(std::uint8_t v) { raw(v); }
    void i32(std::int32_t v) { raw(v); }
    void u32(std::uint32_t v) { raw(v); }
    void u64(std::uint64_t v) { raw(v); }
    void str(const std::string& s)
    {
        u64(s.size());
        bytes += s;
    }
    void matrix(const Eigen::MatrixXf& m)
    {
        i32(std::int32_t(m.rows()));
        i32(std::int32_t(m.cols()));
        bytes.append(reinterpret_cast<const char*>(m.data()), std::size_t(m.size()) * 4);
    }
    void tris(const std::vector<std::array<int, 3>>& t)
    {
        u64(t.size());
        for (auto& a : t)
            for (int k : a) i32(k);
    }
    void pca(const Eigen::VectorXf& mean, const Eigen::MatrixXf& basis, const Eigen::VectorXf& ev,
             const std::vector<std::array<int, 3>>& t)
    {
        matrix(mean);
        matrix(basis);
        matrix(ev);
        tris(t);
    }
    void empty_pca() { pca(Eigen::VectorXf(0), Eigen::MatrixXf(0, 0), Eigen::VectorXf(0), {}); }
};

struct Tiny {
    Eigen::VectorXf mean = Eigen::VectorXf::LinSpaced(12, -5.0f, 6.0f);
    Eigen::MatrixXf basis = Eigen::MatrixXf::Zero(12, 2);
    Eigen::VectorXf ev = Eigen::Vector2f(4.0f, 1.0f);
    std::vector<std::array<int, 3>> tris = {{0, 1, 2}, {0, 2, 3}};
    Eigen::MatrixXf blend = Eigen::MatrixXf::Constant(12, 2, 0.25f);
    Tiny()
    {
        basis(0, 0) = 1.0f;
        basis(4, 1) = 1.0f;
        blend(3, 1) = -2.0f;
    }
    // A MorphableModel of `version` with blendshapes (expr = 1), PCA expressions (expr = 0) or
    // none (expr = -1); landmark definitions and texture triangles where the version has them.
    std::string model(std::uint32_t version, int expr) const
    {
        Writer w;
        w.u32(version);
        w.pca(mean, basis, ev, tris);
        w.empty_pca();
        if (version >= 2) {
            w.u8(expr < 0 ? 1 : 0);
            if (expr == 1) {
                w.i32(1);
                w.u64(2);
                w.str("smile");
                w.matrix(blend.col(0));
                w.str("frown");
                w.matrix(blend.col(1));
            } else if (expr == 0) {
                w.i32(0);
                w.pca(Eigen::VectorXf::Constant(12, 0.5f), basis, Eigen::Vector2f(9.0f, 16.0f),
                      tris);
            }
        }
        if (version >= 3) {
            w.u8(0);
            w.u64(1);
            w.str("nose_tip");
            w.i32(3);
        }
        const int nuv = version >= 4 ? 6 : 4;
        w.u64(std::uint64_t(nuv));
        for (int i = 0; i < nuv; ++i) {
            w.raw(double(i) / 8.0);
            w.raw(1.0 - double(i) / 8.0);
        }
        if (version >= 4) w.tris({{0, 1, 2}, {3, 4, 5}});
        return w.bytes;
    }
};

void write_file(const std::string& path, const std::string& bytes)
{
    // Replacing the file instead of truncating it: truncating a just-written file makes ext4
    // flush it to disk first (auto_da_alloc), ~10 ms per copy.
    std::error_code ec;
    fs::remove(path, ec);
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), std::streamsize(bytes.size()));
}

// Overwrites bytes in place (cheaper than a new copy of a 2.7 MB file per corruption).
void patch_file(const std::string& path, std::size_t offset, const std::string& bytes)
{
    std::fstream io(path, std::ios::binary | std::ios::in | std::ios::out);
    io.seekp(std::streamoff(offset));
    io.write(bytes.data(), std::streamsize(bytes.size()));
}

std::string read_file(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// Expects an Error whose one-line message names the file.
template <class F>
void expect_file_error(F&& f, const std::string& path, const std::string& context)
{
    try {
        f();
        ADD_FAILURE() << context << ": no error";
    } catch (const Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(fs::path(path).filename().string()), std::string::npos)
            << context << ": " << msg;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << context << ": " << msg;
    }
}

void write_tiny_companions(const std::string& dir)
{
    write_file(dir + "/ibug_to_tiny.txt",
               "[landmark_mappings]\n31 = 3\n37 = \"nose_tip\"\n9 = '1'\n"
               "[contour_landmarks]\nright = [1, 2]\nleft = [\"10\", 11]\n");
}

}  // namespace

TEST(ModelFiles, ReadsEveryFormatVersion)
{
    const Tiny tiny;
    const std::string dir = test::scratch_dir();
    for (std::uint32_t version = 1; version <= 4; ++version)
        for (int expr = -1; expr <= (version >= 2 ? 1 : -1); ++expr) {
            const std::string path = dir + "/tiny_shape_v" + std::to_string(version) + ".bin";
            write_file(path, tiny.model(version, expr));
            SCOPED_TRACE("version " + std::to_string(version) + " expr " + std::to_string(expr));
            const FaceModel m = read_morphable_model(path);
            EXPECT_EQ(m.format_version, int(version));
            EXPECT_EQ(m.num_vertices(), 4);
            EXPECT_EQ(m.num_components(), 2);
            EXPECT_EQ(m.mean, tiny.mean);
            EXPECT_FLOAT_EQ(m.rescaled_basis(0, 0), 2.0f);  // 1 · √4
            EXPECT_FLOAT_EQ(m.rescaled_basis(4, 1), 1.0f);
            EXPECT_EQ(m.triangles, tiny.tris);
            if (expr == 1) {
                EXPECT_EQ(m.expression_kind, ExpressionKind::Blendshapes);
                EXPECT_EQ(m.expression_names, (std::vector<std::string>{"smile", "frown"}));
                EXPECT_EQ(m.expressions, tiny.blend);
            } else if (expr == 0) {
                EXPECT_EQ(m.expression_kind, ExpressionKind::Pca);
                EXPECT_FLOAT_EQ(m.expressions(0, 0), 3.0f);  // √9
                EXPECT_FLOAT_EQ(m.expressions(4, 1), 4.0f);  // √16
                EXPECT_FLOAT_EQ(m.expression_mean[5], 0.5f);
            } else {
                EXPECT_EQ(m.expression_kind, ExpressionKind::None);
                EXPECT_EQ(m.num_expressions(), 0);
            }
            if (version >= 3) EXPECT_EQ(m.landmark_definitions.at("nose_tip"), 3);
            if (version >= 4) {
                EXPECT_EQ(m.texcoords.cols(), 6);
                EXPECT_EQ(m.texture_triangles.size(), 2u);
            } else {
                EXPECT_EQ(m.texcoords.cols(), 4);
                EXPECT_FLOAT_EQ(m.texcoords(1, 2), 0.75f);
            }
        }
}

TEST(ModelFiles, LoadsAFolderAndResolvesNamedLandmarks)
{
    const Tiny tiny;
    const std::string dir = test::scratch_dir();
    write_file(dir + "/tiny_shape_4.bin", tiny.model(3, -1));
    write_tiny_companions(dir);
    Writer b;  // a blendshapes file for the model without embedded expressions
    b.u64(1);
    b.str("open");
    b.matrix(tiny.blend.col(1));
    write_file(dir + "/expression_blendshapes_4.bin", b.bytes);
    const FaceModel m = load_face_model(dir);
    EXPECT_EQ(m.expression_kind, ExpressionKind::Blendshapes);
    EXPECT_EQ(m.expression_names, (std::vector<std::string>{"open"}));
    ASSERT_EQ(m.landmark_vertices.size(), 3u);
    EXPECT_EQ(m.landmark_vertices[0].landmark, 9);
    EXPECT_EQ(m.landmark_vertices[0].vertex, 1);
    EXPECT_EQ(m.landmark_vertices[1].landmark, 31);
    EXPECT_EQ(m.landmark_vertices[2].vertex, 3);  // "nose_tip"
    EXPECT_EQ(m.contour_landmarks_left, (std::vector<int>{10, 11}));
    // No edge-topology file: computed from the two triangles (5 edges, 1 shared).
    ASSERT_EQ(m.edges.adjacent_vertices.size(), 5u);
    int shared = 0;
    for (auto& f : m.edges.adjacent_faces) shared += f[0] >= 0;
    EXPECT_EQ(shared, 1);
    EXPECT_TRUE(m.model_contour.right.empty());
}

TEST(ModelFiles, TruncatedShapeModelIsAnErrorAtEveryCut)
{
    FR_REQUIRE_SHARED(src, "models/sfm/sfm_shape_3448.bin");
    const std::string bytes = read_file(src);
    ASSERT_EQ(bytes.size(), 2784392u);
    const std::string path = test::scratch_dir() + "/sfm_shape_3448.bin";
    // Every field boundary of sfm_format.md §1.3 ± 1, plus cuts inside the large arrays.
    std::vector<std::size_t> cuts = {0,       1,       3,       4,       5,       8,       11,
                                     12,      13,      41387,   41388,   41392,   41395,   41396,
                                     41397,   1000000, 2648083, 2648084, 2648092, 2648343, 2648344,
                                     2648352, 2648353, 2700000, 2729183, 2729184, 2729200, 2729215,
                                     2729216, 2729224, 2729225, 2784391};
    for (std::size_t i = 1; i < 16; ++i) cuts.push_back(bytes.size() * i / 16 + 3);
    // One copy, cut shorter and shorter in place.
    std::sort(cuts.rbegin(), cuts.rend());
    write_file(path, bytes);
    for (std::size_t cut : cuts) {
        fs::resize_file(path, cut);
        expect_file_error([&] { read_morphable_model(path); }, path,
                          "cut at " + std::to_string(cut));
    }
    write_file(path, bytes + std::string(1, '\0'));
    expect_file_error([&] { read_morphable_model(path); }, path, "one byte too many");
}

TEST(ModelFiles, CorruptCountsInTheShapeModelAreErrors)
{
    FR_REQUIRE_SHARED(src, "models/sfm/sfm_shape_3448.bin");
    const std::string bytes = read_file(src);
    const std::string path = test::scratch_dir() + "/sfm_shape_3448.bin";
    struct Patch {
        std::size_t offset;
        std::string data;
        const char* what;
    };
    auto i32 = [](std::int32_t v) { return std::string(reinterpret_cast<char*>(&v), 4); };
    auto u64 = [](std::uint64_t v) { return std::string(reinterpret_cast<char*>(&v), 8); };
    const std::vector<Patch> patches = {
        {0, i32(0), "version 0"},
        {0, i32(5), "version 5"},
        {4, i32(0x7fffffff), "mean rows huge"},
        {4, i32(-3), "mean rows negative"},
        {4, i32(10343), "mean rows not a multiple of 3"},
        {8, i32(2), "mean cols 2"},
        {41388, i32(10345), "basis rows differ from mean"},
        {41392, i32(0x40000000), "basis cols huge"},
        {41392, i32(62), "basis cols 62"},
        {2648084, i32(64), "64 eigenvalues"},
        {2648092, i32(0xbf800000), "negative eigenvalue"},
        {2648092, i32(0x7fc00000), "NaN eigenvalue"},
        {2648344, u64(~0ull), "triangle count all ones"},
        {2648344, u64(6737), "triangle count + 1"},
        {2648344 + 8, i32(3448), "vertex index 3448"},
        {2648344 + 8, i32(-1), "vertex index -1"},
        {2648344 + 15, std::string(1, '\x80'), "flipped high byte of a triangle index"},
        {2729184, i32(7), "colour mean of 7 rows"},
        {2729216, u64(3449), "one texcoord too many"},
        {2729216, u64(1ull << 40), "texcoord count huge"},
        {2729216 + 7, std::string(1, '\x01'), "flipped byte of the texcoord count"},
        {2729216 + 8, u64(0x7ff8000000000000ull), "NaN texcoord"},
    };
    write_file(path, bytes);
    for (const Patch& p : patches) {
        patch_file(path, p.offset, p.data);
        expect_file_error([&] { read_morphable_model(path); }, path, p.what);
        patch_file(path, p.offset, bytes.substr(p.offset, p.data.size()));
    }
    EXPECT_EQ(read_morphable_model(path).num_vertices(), 3448);  // restored intact
}

TEST(ModelFiles, CorruptOptionalAndVariantFieldsAreErrors)
{
    const Tiny tiny;
    const std::string dir = test::scratch_dir();
    const std::string path = dir + "/tiny_shape_x.bin";
    const std::string v4 = tiny.model(4, 1);
    // The expression optional flag sits right after the (empty) colour model.
    const std::size_t flag = 4 + (8 + 48) + (8 + 96) + (8 + 8) + (8 + 24) + 32;
    ASSERT_EQ(v4[flag], 0);
    for (const auto& [offset, byte, what] : std::vector<std::tuple<std::size_t, char, const char*>>{
             {flag, 2, "optional flag 2"},
             {flag + 1, 2, "variant index 2"},
             {flag + 1, char(0xff), "variant index corrupt"},
             {flag + 5 + 7, 0x10, "blendshape count huge"},
             {flag + 13 + 7, 0x10, "name length huge"}}) {
        std::string b = v4;
        b[offset] = byte;
        write_file(path, b);
        expect_file_error([&] { read_morphable_model(path); }, path, what);
    }
    for (std::size_t cut = 0; cut < v4.size(); ++cut) {
        write_file(path, v4.substr(0, cut));
        expect_file_error([&] { read_morphable_model(path); }, path,
                          "v4 cut at " + std::to_string(cut));
    }
    const std::string pca = tiny.model(2, 0);
    for (std::size_t cut = 0; cut < pca.size(); cut += 3) {
        write_file(path, pca.substr(0, cut));
        expect_file_error([&] { read_morphable_model(path); }, path,
                          "PCA cut at " + std::to_string(cut));
    }
}

TEST(ModelFiles, TruncatedOrCorruptBlendshapesAreErrors)
{
    FR_REQUIRE_SHARED(src, "models/sfm/expression_blendshapes_3448.bin");
    const std::string bytes = read_file(src);
    ASSERT_EQ(bytes.size(), 248400u);
    const std::string path = test::scratch_dir() + "/expression_blendshapes_3448.bin";
    const Blendshapes b = read_blendshapes(src);
    EXPECT_EQ(b.names.size(), 6u);
    for (std::size_t cut : {0ul, 7ul, 8ul, 15ul, 16ul, 20ul, 21ul, 28ul, 29ul, 100ul, 41400ul,
                            41405ul, 124000ul, 248399ul}) {
        write_file(path, bytes.substr(0, cut));
        expect_file_error([&] { read_blendshapes(path); }, path, "cut " + std::to_string(cut));
    }
    auto patched = [&](std::size_t offset, char byte) {
        std::string p = bytes;
        p[offset] = byte;
        return p;
    };
    for (const auto& [offset, byte] : std::vector<std::pair<std::size_t, char>>{
             {7, 0x7f}, {3, 0x01}, {0, 7}, {15, 0x40}, {8, 6}, {21, 0x7f}, {24, 2}, {13 + 8, 0}}) {
        write_file(path, patched(offset, byte));
        expect_file_error([&] { read_blendshapes(path); }, path, "byte " + std::to_string(offset));
    }
}

TEST(ModelFiles, BadJsonFilesAreErrors)
{
    const std::string dir = test::scratch_dir();
    const std::string path = dir + "/x_edge_topology.json";
    const std::vector<std::string> bad_edges = {
        "",
        "{",
        "[]",
        "{\"edge_topology\": 3}",
        "{\"edge_topology\": {\"adjacent_faces\": [], \"adjacent_vertices\": [{}]}}",
        "{\"edge_topology\": {\"adjacent_faces\": [{\"value0\": 1}], "
        "\"adjacent_vertices\": [{\"value0\": 1, \"value1\": 2}]}}",
        "{\"edge_topology\": {\"adjacent_faces\": [{\"value0\": 1, \"value1\": 0}], "
        "\"adjacent_vertices\": [{\"value0\": 1, \"value1\": 2}]}}",
        "{\"edge_topology\": {\"adjacent_faces\": [{\"value0\": -1, \"value1\": 2}], "
        "\"adjacent_vertices\": [{\"value0\": 1, \"value1\": 2}]}}",
        "{\"edge_topology\": {\"adjacent_faces\": [{\"value0\": 1, \"value1\": 2}], "
        "\"adjacent_vertices\": [{\"value0\": 1.5, \"value1\": 2}]}}",
        "{\"edge_topology\": {\"adjacent_faces\": [{\"value0\": 1, \"value1\": 2}], "
        "\"adjacent_vertices\": [{\"value0\": 3, \"value1\": 3}]}}",
        "{\"edge_topology\": {\"adjacent_faces\": [{\"value0\": 1, \"value1\": 99999999999}], "
        "\"adjacent_vertices\": [{\"value0\": 1, \"value1\": 2}]}}",
    };
    for (const auto& text : bad_edges) {
        write_file(path, text);
        expect_file_error([&] { read_edge_topology(path); }, path, text);
    }
    const std::string cpath = dir + "/x_model_contours.json";
    for (const std::string text :
         {"{}", "{\"a\": {}, \"b\": {}}", "{\"model_contour\": {\"right_contour\": [1]}}",
          "{\"model_contour\": {\"right_contour\": [1], \"left_contour\": [\"2\"]}}",
          "{\"model_contour\": {\"right_contour\": [-4], \"left_contour\": [2]}}",
          "{\"model_contour\": {\"right_contour\": [1], \"left_contour\": [2]"}) {
        write_file(cpath, text);
        expect_file_error([&] { read_model_contour(cpath); }, cpath, text);
    }
    write_file(cpath, "{\"m\": {\"right_contour\": [3, 1], \"left_contour\": []}}");
    EXPECT_EQ(read_model_contour(cpath).right, (std::vector<int>{3, 1}));
}

TEST(ModelFiles, FilesInconsistentWithTheModelAreErrors)
{
    FR_REQUIRE_SHARED(sfm, "models/sfm");
    const std::string dir = test::scratch_dir();
    FaceModelFiles f = find_face_model_files(sfm);
    // A mapping to a vertex the model does not have.
    FaceModelFiles g = f;
    g.mapping = dir + "/ibug_to_sfm.txt";
    write_file(g.mapping, "[landmark_mappings]\n9 = 3448\n");
    expect_file_error([&] { load_face_model(g); }, g.mapping, "vertex 3448");
    write_file(g.mapping, "[landmark_mappings]\n9 = \"chin\"\n");
    expect_file_error([&] { load_face_model(g); }, g.mapping, "undefined name");
    // Blendshapes of another resolution.
    g = f;
    g.blendshapes = dir + "/expression_blendshapes_4.bin";
    Writer b;
    b.u64(1);
    b.str("x");
    b.matrix(Eigen::VectorXf::Zero(12));
    write_file(g.blendshapes, b.bytes);
    expect_file_error([&] { load_face_model(g); }, g.blendshapes, "wrong resolution");
    // An edge whose vertices are not on its triangle.
    g = f;
    g.edge_topology = dir + "/sfm_3448_edge_topology.json";
    std::string edges = read_file(f.edge_topology);
    const std::size_t at = edges.find("\"value1\": 894");
    ASSERT_NE(at, std::string::npos);
    edges.replace(at, 13, "\"value1\": 895");
    write_file(g.edge_topology, edges);
    expect_file_error([&] { load_face_model(g); }, g.edge_topology, "edge not on its face");
    // Contour vertex out of range.
    g = f;
    g.contours = dir + "/sfm_model_contours.json";
    write_file(g.contours, "{\"c\": {\"right_contour\": [3448], \"left_contour\": []}}");
    expect_file_error([&] { load_face_model(g); }, g.contours, "contour 3448");
    // A folder without a model, and one with two.
    expect_file_error([&] { find_face_model_files(dir + "/none"); }, dir + "/none", "no folder");
    const std::string two = dir + "/two";
    fs::create_directories(two);
    write_file(two + "/a_shape_1.bin", "");
    expect_file_error([&] { find_face_model_files(two); }, two, "no mapping");
    write_file(two + "/b_shape_2.bin", "");
    expect_file_error([&] { find_face_model_files(two); }, two, "two models");
}
