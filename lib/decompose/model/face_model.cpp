// Model instances: shape vectors and meshes.
#include <facerelight/error.h>
#include <facerelight/face_model.h>

namespace facerelight {

Eigen::VectorXf model_shape(const FaceModel& model, const Eigen::VectorXf& alpha,
                            const Eigen::VectorXf& psi)
{
    if (alpha.size() > model.num_components())
        throw Error("model_shape: " + std::to_string(alpha.size()) + " shape coefficients for " +
                    std::to_string(model.num_components()) + " components");
    if (psi.size() > model.num_expressions())
        throw Error("model_shape: " + std::to_string(psi.size()) + " expression coefficients for " +
                    std::to_string(model.num_expressions()) + " expressions");
    Eigen::VectorXf s = model.mean;
    if (model.expression_mean.size() == s.size()) s += model.expression_mean;
    if (alpha.size()) s.noalias() += model.rescaled_basis.leftCols(alpha.size()) * alpha;
    if (psi.size()) s.noalias() += model.expressions.leftCols(psi.size()) * psi;
    return s;
}

Mesh model_mesh(const FaceModel& model, const Eigen::VectorXf& shape)
{
    if (shape.size() != model.mean.size())
        throw Error("model_mesh: shape has " + std::to_string(shape.size()) +
                    " values, the model " + std::to_string(model.mean.size()));
    Mesh mesh;
    mesh.vertices = Eigen::Map<const Eigen::Matrix3Xf>(shape.data(), 3, shape.size() / 3);
    mesh.triangles = model.triangles;
    if (model.texture_triangles.empty() && model.texcoords.cols() == model.num_vertices())
        mesh.texcoords = model.texcoords;
    return mesh;
}

}  // namespace facerelight
