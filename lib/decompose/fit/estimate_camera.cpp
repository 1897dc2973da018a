// Scaled-orthographic camera from 2D–3D correspondences: linear affine estimate, then the
// nearest scaled rotation (Hartley & Zisserman, "Multiple View Geometry", 2nd ed., Alg. 7.2,
// the affine camera; orthonormalised as in eos's estimate_orthographic_projection_linear).
#include <facerelight/error.h>
#include <facerelight/fit.h>

#include "fit/camera_solve.h"

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <Eigen/SVD>

#include <cmath>

namespace facerelight {

CameraStatus solve_camera(const Eigen::Ref<const Eigen::Matrix2Xd>& x,
                          const Eigen::Ref<const Eigen::Matrix3Xd>& X, Camera& camera)
{
    const Eigen::Index n = X.cols();
    if (n < 4 || x.cols() != n) return CameraStatus::TooFewPoints;
    // Centre and scale the model points: the solve is the same in exact arithmetic, and the
    // columns [X 1] become comparable in size.
    const Eigen::Vector3d c = X.rowwise().mean();
    const double spread = std::sqrt((X.colwise() - c).squaredNorm() / double(n));
    if (!(spread > 0.0) || !std::isfinite(spread)) return CameraStatus::CoplanarModel;
    Eigen::Matrix<double, Eigen::Dynamic, 4> A(n, 4);
    A.leftCols<3>() = ((X.colwise() - c) / spread).transpose();
    A.col(3).setOnes();
    Eigen::ColPivHouseholderQR<Eigen::Matrix<double, Eigen::Dynamic, 4>> qr(A);
    qr.setThreshold(1e-9);
    if (qr.rank() < 4) return CameraStatus::CoplanarModel;
    Eigen::Matrix<double, Eigen::Dynamic, 2> b(n, 2);
    b.col(0) = x.row(0).transpose();
    b.col(1) = -x.row(1).transpose();
    const Eigen::Matrix<double, 4, 2> k = qr.solve(b);

    // Undo the normalisation: x = a·(X − c)/σ + d  ⇒  R1 = a/σ, t = d − R1·c.
    const Eigen::Vector3d R1 = k.col(0).head<3>() / spread;
    const Eigen::Vector3d R2 = k.col(1).head<3>() / spread;
    const double tx = k(3, 0) - R1.dot(c);
    const double ty = -(k(3, 1) - R2.dot(c));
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
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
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
