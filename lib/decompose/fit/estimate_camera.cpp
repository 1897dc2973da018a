// Scaled-orthographic camera from 2D–3D correspondences: linear affine estimate, then the
// nearest scaled rotation (Hartley & Zisserman, "Multiple View Geometry", 2nd ed., Alg. 7.2,
// the affine camera; orthonormalised as in eos's estimate_orthographic_projection_linear).
#include <facerelight/error.h>
#include <facerelight/fit.h>

#include "fit/camera_solve.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <cmath>

namespace facerelight {

CameraStatus solve_camera(const Eigen::Ref<const Eigen::Matrix2Xd>& x,
                          const Eigen::Ref<const Eigen::Matrix3Xd>& X, Camera& camera)
{
    const Eigen::Index n = X.cols();
    if (n < 4 || x.cols() != n) return CameraStatus::TooFewPoints;
    // With the model points centred (X' = X − c) the normal matrix of [X' 1] is
    // block-diagonal, diag(X'X'ᵀ, n): the translation part is the mean image point and the
    // linear part a 3 × 3 solve. The same least-squares solution as eos's 2n × 8 QR in exact
    // arithmetic, better conditioned, and free of heap allocation.
    const Eigen::Vector3d c = X.rowwise().mean();
    const Eigen::Vector2d m = x.rowwise().mean();
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    Eigen::Matrix<double, 3, 2> B = Eigen::Matrix<double, 3, 2>::Zero();
    for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Vector3d d = X.col(i) - c;
        C.noalias() += d * d.transpose();
        B.col(0) += d * (x(0, i) - m.x());
        B.col(1) -= d * (x(1, i) - m.y());  // the y row is solved for −y (y points down)
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
    const Eigen::Vector3d ev = eig.eigenvalues();  // increasing
    if (!(ev[2] > 0.0) || !std::isfinite(ev[2]) || ev[0] <= 1e-10 * ev[2])
        return CameraStatus::CoplanarModel;
    const Eigen::Matrix<double, 3, 2> K =
        eig.eigenvectors() *
        (ev.cwiseInverse().asDiagonal() * (eig.eigenvectors().transpose() * B));
    const Eigen::Vector3d R1 = K.col(0), R2 = K.col(1);
    // x = R1·(X − c) + m.x  ⇒  tx = m.x − R1·c;  −y = R2·(X − c) − m.y  ⇒  ty = m.y + R2·c.
    const double tx = m.x() - R1.dot(c);
    const double ty = m.y() + R2.dot(c);
    const double n1 = R1.norm(), n2 = R2.norm();
    if (!(n1 > 0.0 && n2 > 0.0) || !std::isfinite(n1 + n2 + tx + ty))
        return CameraStatus::DegenerateImage;
    const Eigen::Vector3d r1 = R1 / n1, r2 = R2 / n2;
    // Collinear image points make the two rows (nearly) parallel, or one of them vanish.
    if (std::min(n1, n2) < 0.1 * std::max(n1, n2) || r1.cross(r2).norm() < 0.1)
        return CameraStatus::DegenerateImage;
    Eigen::Matrix3d M;
    M.row(0) = r1;
    M.row(1) = r2;
    M.row(2) = r1.cross(r2);
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d U = svd.matrixU();
    Eigen::Matrix3d R = U * svd.matrixV().transpose();
    if (R.determinant() < 0.0) {
        U.col(2) = -U.col(2);
        R = U * svd.matrixV().transpose();
    }
    camera.rotation = R.cast<float>();
    camera.scale = float(0.5 * (n1 + n2));
    camera.translation = Eigen::Vector2f(float(tx), float(ty));
    return CameraStatus::Ok;
}

Camera estimate_camera(const Eigen::Matrix2Xf& image_points, const Eigen::Matrix3Xf& model_points)
{
    if (image_points.cols() != model_points.cols())
        throw Error("estimate_camera: " + std::to_string(image_points.cols()) +
                    " image points but " + std::to_string(model_points.cols()) + " model points");
    if (!image_points.allFinite() || !model_points.allFinite())
        throw Error("estimate_camera: non-finite points");
    Camera camera;
    switch (solve_camera(image_points.cast<double>(), model_points.cast<double>(), camera)) {
        case CameraStatus::Ok:
            return camera;
        case CameraStatus::TooFewPoints:
            throw Error("estimate_camera: " + std::to_string(model_points.cols()) +
                        " correspondences, at least 4 are needed");
        case CameraStatus::CoplanarModel:
            throw Error("estimate_camera: the model points are coplanar");
        case CameraStatus::DegenerateImage:
            break;
    }
    throw Error("estimate_camera: the image points are degenerate (collinear or coincident)");
}

}  // namespace facerelight
