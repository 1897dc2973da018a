// Per-vertex normals of a triangle mesh (angle-, area- or un-weighted sums of face normals).
//
// Accumulated in double so that huge but finite coordinates neither overflow the cross products
// nor lose the direction; the loop runs in triangle order, so the sums are deterministic.
#include <facerelight/error.h>
#include <facerelight/rasterize.h>

#include <Eigen/Geometry>

#include <cmath>
#include <string>

namespace facerelight {
namespace {

// A triangle whose corner angle at A has a sine below this is treated as collinear: float
// rounding of collinear input leaves residual sines around 1e-7.
constexpr double kDegenerateSine = 1e-5;

double corner_angle(const Eigen::Vector3d& u, const Eigen::Vector3d& v)
{
    return std::atan2(u.cross(v).norm(), u.dot(v));
}

}  // namespace

Eigen::Matrix3Xf vertex_normals(const Mesh& mesh, NormalWeighting weighting)
{
    const Eigen::Index nv = mesh.vertices.cols();
    Eigen::Matrix3Xd sum = Eigen::Matrix3Xd::Zero(3, nv);
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const auto& tri = mesh.triangles[t];
        for (int k = 0; k < 3; ++k)
            if (tri[k] < 0 || tri[k] >= nv)
                throw Error("vertex_normals: triangle " + std::to_string(t) + " has vertex index " +
                            std::to_string(tri[k]) + " outside [0, " + std::to_string(nv) + ")");
        const Eigen::Vector3d a = mesh.vertices.col(tri[0]).cast<double>();
        const Eigen::Vector3d b = mesh.vertices.col(tri[1]).cast<double>();
        const Eigen::Vector3d c = mesh.vertices.col(tri[2]).cast<double>();
        if (!a.allFinite() || !b.allFinite() || !c.allFinite()) continue;
        const Eigen::Vector3d ab = b - a, ac = c - a;
        const Eigen::Vector3d cross = ab.cross(ac);
        const double len = cross.norm();
        if (!(len > kDegenerateSine * ab.norm() * ac.norm()) || !std::isfinite(len)) continue;
        const Eigen::Vector3d n = cross / len;
        double w[3] = {1.0, 1.0, 1.0};
        if (weighting == NormalWeighting::Area) {
            w[0] = w[1] = w[2] = 0.5 * len;
        } else if (weighting == NormalWeighting::Angle) {
            w[0] = corner_angle(ab, ac);
            w[1] = corner_angle(c - b, a - b);
            w[2] = corner_angle(a - c, b - c);
        }
        for (int k = 0; k < 3; ++k) sum.col(tri[k]) += w[k] * n;
    }
    Eigen::Matrix3Xf normals(3, nv);
    for (Eigen::Index v = 0; v < nv; ++v) {
        const double len = sum.col(v).norm();
        if (len > 0.0 && std::isfinite(len))
            normals.col(v) = (sum.col(v) / len).cast<float>();
        else
            normals.col(v).setZero();
    }
    return normals;
}

}  // namespace facerelight
