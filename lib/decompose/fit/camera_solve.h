// The scaled-orthographic camera estimate of the fit (docs/fitting_notes.md §2), as a
// non-throwing call for the fitting loop.
#pragma once

#include <facerelight/export.h>
#include <facerelight/mesh.h>

#include <Eigen/Core>

namespace facerelight {

enum class CameraStatus { Ok, TooFewPoints, CoplanarModel, DegenerateImage };

/// Least-squares SOP camera of n correspondences: image points x (2 × n, px) and model points
/// X (3 × n, mm). The affine rows k1 = (s·r1, tx), k2 = (s·r2, −ty) solve [X 1]·k1 = x and
/// [X 1]·k2 = −y in the least-squares sense (via centred model points; exact projections give
/// the camera back), then s = (‖s·r1‖ + ‖s·r2‖)/2 and R = U·Vᵀ of the SVD of
/// [r1; r2; r1 × r2] (det R = +1). Coplanar model points (X'X'ᵀ rank < 3) and image points
/// that leave the two rows nearly parallel or one of them ≤ 0.1 × the other (collinear,
/// coincident) are refused. On a status other than Ok, `camera` is left unchanged. Allocates
/// nothing.
FACERELIGHT_API CameraStatus solve_camera(const Eigen::Ref<const Eigen::Matrix2Xd>& x,
                                          const Eigen::Ref<const Eigen::Matrix3Xd>& X,
                                          Camera& camera);

}  // namespace facerelight
