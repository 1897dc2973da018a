// Writes the seed corpora of the fuzzers into a folder (run at build time; nothing is copied from
// ../shared): small, valid files of every kind each harness reads, so that fuzzing starts from
// inputs that reach deep into the readers.
//
//   make_seeds OUT_DIR     → OUT_DIR/{face_model,aov_exr,scene_json,pts}/…
#include <facerelight/image_io.h>

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace facerelight;

namespace {

// cereal BinaryArchive bytes, little-endian (docs/sfm_format.md).
struct Writer {
    std::string bytes;
    template <class T>
    void raw(T v)
    {
        bytes.append(reinterpret_cast<const char*>(&v), sizeof(T));
    }
    void str(const std::string& s)
    {
        raw(std::uint64_t(s.size()));
        bytes += s;
    }
    void matrix(const Eigen::MatrixXf& m)
    {
        raw(std::int32_t(m.rows()));
        raw(std::int32_t(m.cols()));
        bytes.append(reinterpret_cast<const char*>(m.data()), std::size_t(m.size()) * 4);
    }
    void tris(const std::vector<std::array<int, 3>>& t)
    {
        raw(std::uint64_t(t.size()));
        for (const auto& a : t)
            for (int k : a) raw(std::int32_t(k));
    }
    void pca(int rows, int cols, const std::vector<std::array<int, 3>>& t)
    {
        matrix(Eigen::VectorXf::LinSpaced(rows, -5.0f, 6.0f));
        matrix(Eigen::MatrixXf::Identity(rows, cols));
        matrix(Eigen::VectorXf::LinSpaced(cols, 4.0f, 1.0f));
        tris(t);
    }
};

// A 4-vertex MorphableModel of `version` (1…4) with blendshapes (expr 1), a PCA expression model
// (expr 0) or none (expr −1).
std::string model(std::uint32_t version, int expr)
{
    const std::vector<std::array<int, 3>> tris = {{0, 1, 2}, {0, 2, 3}};
    Writer w;
    w.raw(version);
    w.pca(12, 2, tris);
    w.matrix(Eigen::VectorXf(0));  // empty colour model
    w.matrix(Eigen::MatrixXf(0, 0));
    w.matrix(Eigen::VectorXf(0));
    w.tris({});
    if (version >= 2) {
        w.raw(std::uint8_t(expr < 0 ? 1 : 0));
        if (expr == 1) {
            w.raw(std::int32_t(1));
            w.raw(std::uint64_t(1));
            w.str("smile");
            w.matrix(Eigen::VectorXf::Constant(12, 0.25f));
        } else if (expr == 0) {
            w.raw(std::int32_t(0));
            w.pca(12, 2, tris);
        }
    }
    if (version >= 3) {
        w.raw(std::uint8_t(0));
        w.raw(std::uint64_t(1));
        w.str("nose_tip");
        w.raw(std::int32_t(3));
    }
    const int nuv = version >= 4 ? 6 : 4;
    w.raw(std::uint64_t(nuv));
    for (int i = 0; i < nuv; ++i) {
        w.raw(double(i) / 8.0);
        w.raw(1.0 - double(i) / 8.0);
    }
    if (version >= 4) w.tris({{0, 1, 2}, {3, 4, 5}});
    return w.bytes;
}

std::string blendshapes()
{
    Writer w;
    w.raw(std::uint64_t(2));
    w.str("smile");
    w.matrix(Eigen::VectorXf::Constant(12, 0.25f));
    w.str("frown");
    w.matrix(Eigen::VectorXf::Constant(12, -0.5f));
    return w.bytes;
}

void put(const fs::path& path, const std::string& bytes)
{
    fs::create_directories(path.parent_path());
    std::ofstream(path, std::ios::binary) << bytes;
}

std::string pts()
{
    std::string s = "version: 1\nn_points:  68\n{\n";
    for (int i = 0; i < 68; ++i) {
        char line[64];
        std::snprintf(line, sizeof line, "%.6f %.6f\n", 100.0 + 3.25 * i, 200.0 - 1.5 * i);
        s += line;
    }
    return s + "}\n";
}

// A w × w AOV image in the layout of DESIGN §5: a disc of face with normals of a hemisphere.
Image tiny_aov(int w)
{
    Image img(w, w);
    const char* const half[] = {"R",        "G",        "B",         "A",         "albedo.R",
                                "albedo.G", "albedo.B", "shading.R", "shading.G", "shading.B",
                                "N.X",      "N.Y",      "N.Z",       "mask.A",    "confidence.Y"};
    for (const char* c : half) img.add_channel(c, PixelType::Half);
    for (const char* c : {"P.X", "P.Y", "P.Z", "Z"}) img.add_channel(c, PixelType::Float);
    for (int y = 0; y < w; ++y)
        for (int x = 0; x < w; ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
            const float u = (x + 0.5f) / w * 2 - 1, v = 1 - (y + 0.5f) / w * 2;
            const float rr = u * u + v * v;
            const bool face = rr < 1.0f;
            const float z = face ? std::sqrt(1.0f - rr) : 0.0f;
            auto set = [&](const char* c, float value) { img.find(c)->mutable_data()[i] = value; };
            for (const char* c : {"R", "G", "B"}) set(c, face ? 0.5f * z : 0.18f);
            set("A", 1.0f);
            for (const char* c : {"albedo.R", "albedo.G", "albedo.B"}) set(c, face ? 0.5f : 0.0f);
            for (const char* c : {"shading.R", "shading.G", "shading.B"}) set(c, z);
            set("N.X", face ? u : 0.0f);
            set("N.Y", face ? v : 0.0f);
            set("N.Z", z);
            set("mask.A", face ? 1.0f : 0.0f);
            set("confidence.Y", face ? 0.9f : 0.0f);
            set("P.X", face ? float(x) : 0.0f);
            set("P.Y", face ? float(w - 1 - y) : 0.0f);
            set("P.Z", z * w / 2);
            set("Z", face ? w / 2.0f + 1 - z * w / 2 : 1e30f);
        }
    Metadata& md = img.metadata();
    md.set_int("facerelight:aovVersion", 1);
    std::vector<float> sh(27, 0.0f);
    sh[0] = sh[9] = sh[18] = 1.0f;
    md.set_floats("facerelight:sh", sh);
    md.set_string("facerelight:shBasis", "lambert9 thesis-order camera-xright-yup-zviewer");
    const float pose[3] = {10.0f, -5.0f, 2.0f};
    md.set_floats("facerelight:pose", pose, 3);
    md.set_floats("facerelight:camera", std::vector<float>(12, 0.5f));
    md.set_float("facerelight:shCondition", 120.0f);
    md.set_string("facerelight:fit", "{\"rms_px\": 1.5}");
    return img;
}

}  // namespace

int main(int argc, char** argv)
{
    if (argc != 2) {
        std::fprintf(stderr, "usage: make_seeds OUT_DIR\n");
        return 2;
    }
    const fs::path out = argv[1];
    const fs::path m = out / "face_model";
    int n = 0;
    for (std::uint32_t v = 1; v <= 4; ++v)
        for (int expr : {-1, 0, 1}) {
            if (v == 1 && expr >= 0) continue;
            put(m / ("model_v" + std::to_string(v) + "_" + std::to_string(expr + 1)),
                std::string(1, '\0') + model(v, expr));
            ++n;
        }
    put(m / "blendshapes", std::string(1, '\1') + blendshapes());
    put(m / "mapping",
        std::string(1, '\2') +
            "# iBUG -> model\n[landmark_mappings]\n31 = 3\n37 = \"nose_tip\"\n\"9\" = '1'\n"
            "[contour_landmarks]\nright = [ 1,\n  2 ]\nleft = [\"10\", 11]\n");
    put(m / "edges",
        std::string(1, '\3') +
            R"({"edge_topology": {"adjacent_faces": [{"value0": 0, "value1": 1}, )"
            R"({"value0": 1, "value1": 2}], "adjacent_vertices": [{"value0": 1, "value1": 2}, )"
            R"({"value0": 1, "value1": 3}]}})");
    put(m / "contour",
        std::string(1, '\4') +
            R"({"model_contour": {"right_contour": [3, 1, 2], "left_contour": [0]}})");

    put(out / "pts" / "face.pts", pts());
    put(
        out / "pts" / "crlf.pts", "version: 1\r\nn_points: 68\r\n{\r\n" + [] {
            std::string s;
            for (int i = 0; i < 68; ++i) s += "1e2 -3.5\r\n";
            return s;
        }() + "}\r\n");

    const fs::path j = out / "scene_json";
    put(j / "sh_style.json",
        R"({"name": "s", "description": "d", "source": "made", "sh": [1,0,0,0,0,0,0,0,0,)"
        R"(1,0,0,0,0,0,0,0,0,1,0,0,0,0,0,0,0,0], "mode": "ratio", "strength": 0.5})");
    put(j / "rig.json",
        R"({"_c": "rig", "name": "r", "description": "d", "source": "s", "key_side": "broad",)"
        R"( "lights": [{"type": "directional", "azimuth": 45, "elevation": 30, "intensity": 2,)"
        R"( "color": [1, 0.9, 0.8], "shadows": {"softness": 3}, "specular": {"intensity": 0.5,)"
        R"( "roughness": 0.3}, "wrap": 0.2}, {"type": "point", "position": [10, 20, 30],)"
        R"( "name": "p"}, {"type": "directional", "direction": [0, 0, 1]},)"
        R"( {"type": "env", "file": "map.exr", "rotate": 90, "intensity": 0.5}]})");

    const fs::path e = out / "aov_exr";
    fs::create_directories(e);
    const Image aov = tiny_aov(16);
    write_image((e / "face.exr").string(), aov);
    WriteOptions none;
    none.compression = "none";
    write_image((e / "face_uncompressed.exr").string(), aov, none);
    Image two = aov;
    for (const char* c : {"N.X", "N.Y", "N.Z", "mask.A"})
        two.add_channel(std::string("face2.") + c, *aov.find(c));
    two.metadata().set_floats("facerelight:face2:sh", std::vector<float>(27, 0.5f));
    write_image((e / "two_faces.exr").string(), two);
    std::printf("make_seeds: %d model seeds and the other corpora in %s\n", n + 4,
                out.string().c_str());
    return 0;
}
