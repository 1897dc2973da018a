// Reader of eos MorphableModel .bin files, format versions 1–4 (docs/sfm_format.md §1).
#include <facerelight/error.h>
#include <facerelight/face_model.h>

#include "model/binary_reader.h"

#include <cmath>

namespace facerelight {

namespace {

// cereal's std::optional: one byte "nullopt", 1 = empty, 0 = a value follows.
bool read_has_value(BinaryReader& in, const char* what)
{
    const std::uint8_t nullopt = in.u8(what);
    if (nullopt > 1)
        in.fail(std::string("corrupt optional flag of ") + what + ": " +
                std::to_string(int(nullopt)) + " (expected 0 or 1)");
    return nullopt == 0;
}

void read_expression_model(BinaryReader& in, FaceModel& model)
{
    if (!read_has_value(in, "expression model")) return;
    const std::int32_t index = in.i32("expression model variant index");
    const long rows = long(model.mean.size());
    if (index == 0) {
        PcaData pca = read_pca(in, "expression PCA model", false);
        if (pca.mean.size() != rows)
            in.fail("expression PCA model has " + std::to_string(pca.mean.size()) +
                    " rows, the shape model " + std::to_string(rows));
        model.expression_kind = ExpressionKind::Pca;
        model.expression_mean = pca.mean;
        model.expressions = pca.basis * pca.eigenvalues.cwiseSqrt().asDiagonal();
    } else if (index == 1) {
        read_blendshape_list(in, model.expression_names, model.expressions, rows);
        model.expression_kind = ExpressionKind::Blendshapes;
    } else {
        in.fail("corrupt expression model variant index " + std::to_string(index) +
                " (expected 0 = PCA or 1 = blendshapes)");
    }
}

void read_landmark_definitions(BinaryReader& in, FaceModel& model)
{
    if (!read_has_value(in, "landmark definitions")) return;
    const std::size_t n = in.count("landmark definition count", 12);
    for (std::size_t i = 0; i < n; ++i) {
        std::string name = in.string("landmark definition name");
        const std::int32_t vertex = in.i32("landmark definition vertex");
        if (vertex < 0 || vertex >= model.num_vertices())
            in.fail("landmark definition '" + name + "' names vertex " + std::to_string(vertex) +
                    " outside [0, " + std::to_string(model.num_vertices()) + ")");
        model.landmark_definitions[std::move(name)] = vertex;
    }
}

}  // namespace

FaceModel read_morphable_model(const std::string& path)
{
    BinaryReader in(path);
    FaceModel model;
    const std::uint32_t version = in.u32("MorphableModel version");
    if (version < 1 || version > 4)
        in.fail("unsupported MorphableModel version " + std::to_string(version) +
                (version == 0 ? " (the old cv::Mat format)" : "") + "; versions 1 to 4 are read");
    model.format_version = int(version);

    PcaData shape = read_pca(in, "shape model", false);
    if (shape.triangles.empty()) in.fail("shape model has no triangles");
    model.mean = std::move(shape.mean);
    model.basis = std::move(shape.basis);
    model.eigenvalues = std::move(shape.eigenvalues);
    model.triangles = std::move(shape.triangles);
    model.rescaled_basis = model.basis * model.eigenvalues.cwiseSqrt().asDiagonal();

    const PcaData colour = read_pca(in, "colour model", true);
    if (colour.mean.size() != 0 && colour.mean.size() != model.mean.size())
        in.fail("colour model has " + std::to_string(colour.mean.size()) +
                " rows, the shape model " + std::to_string(model.mean.size()));

    model.expressions.resize(model.mean.size(), 0);
    if (version >= 2) read_expression_model(in, model);
    if (version >= 3) read_landmark_definitions(in, model);

    const std::size_t nuv = in.count("texture coordinate count", 16);
    std::vector<double> uv(2 * nuv);
    in.read_bytes(uv.data(), uv.size() * 8, "texture coordinates");
    model.texcoords.resize(2, long(nuv));
    for (std::size_t i = 0; i < 2 * nuv; ++i) {
        if (!std::isfinite(uv[i])) in.fail("non-finite texture coordinate");
        model.texcoords.data()[i] = float(uv[i]);
    }
    if (version >= 4) model.texture_triangles = in.triangles("texture triangle indices");
    in.expect_end("the MorphableModel");

    if (!model.texture_triangles.empty()) {
        if (model.texture_triangles.size() != model.triangles.size())
            in.fail(std::to_string(model.texture_triangles.size()) + " texture triangles for " +
                    std::to_string(model.triangles.size()) + " triangles");
        for (const auto& t : model.texture_triangles)
            for (int k : t)
                if (k < 0 || k >= long(nuv))
                    in.fail("texture triangle index " + std::to_string(k) + " outside [0, " +
                            std::to_string(nuv) + ")");
    } else if (nuv != 0 && long(nuv) != model.num_vertices()) {
        in.fail(std::to_string(nuv) + " texture coordinates for " +
                std::to_string(model.num_vertices()) + " vertices");
    }
    return model;
}

}  // namespace facerelight
