// Triangle meshes and the scaled-orthographic camera of the face fit.
//
// Frames (DESIGN §4): model space is the Surrey Face Model's, in millimetres (+x subject's left,
// +y up, +z towards the viewer). Camera space is +x image right, +y image up, +z towards the
// viewer. Image coordinates are pixels, x right, y down, the centre of the top-left pixel of the
// data window at (0, 0).
#pragma once

#include <facerelight/export.h>

#include <Eigen/Core>

#include <array>
#include <vector>

namespace facerelight {

/// A triangle mesh. Triangles are counter-clockwise when seen from their front (+z for a
/// frontal face).
struct Mesh {
    Eigen::Matrix3Xf vertices;                  // 3 × V, model space (mm)
    std::vector<std::array<int, 3>> triangles;  // 0-based vertex indices
    Eigen::Matrix2Xf texcoords;                 // 2 × V, (u, v) in [0,1], v down; may be empty
};

/// Scaled-orthographic ("SOP") camera: a model point X (mm) maps to image (x, y) and to the
/// height P.Z towards the viewer (pixels) by
///
///   x   = s · r1·X + tx
///   y   = ty − s · r2·X
///   P.Z = s · r3·X
///
/// where r1, r2, r3 are the rows of `rotation` (model → camera space), s = `scale` in px/mm and
/// (tx, ty) = `translation` in pixels. matrix() is the 3×4 M of facerelight:camera (DESIGN §5).
struct Camera {
    Eigen::Matrix3f rotation = Eigen::Matrix3f::Identity();
    float scale = 1.0f;
    Eigen::Vector2f translation = Eigen::Vector2f::Zero();

    /// The 3×4 row-major matrix with (x, y, P.Z)ᵀ = M·(X, Y, Z, 1)ᵀ.
    Eigen::Matrix<float, 3, 4> matrix() const
    {
        Eigen::Matrix<float, 3, 4> m;
        m.block<1, 3>(0, 0) = scale * rotation.row(0);
        m(0, 3) = translation.x();
        m.block<1, 3>(1, 0) = -scale * rotation.row(1);
        m(1, 3) = translation.y();
        m.block<1, 3>(2, 0) = scale * rotation.row(2);
        m(2, 3) = 0.0f;
        return m;
    }
    /// Image position (x, y) of a model point.
    Eigen::Vector2f project(const Eigen::Vector3f& X) const
    {
        return {scale * rotation.row(0).dot(X) + translation.x(),
                translation.y() - scale * rotation.row(1).dot(X)};
    }
};

}  // namespace facerelight
