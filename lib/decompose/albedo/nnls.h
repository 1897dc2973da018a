// Non-negative least squares in normal-equation (Gram) form, after Lawson & Hanson, "Solving
// Least Squares Problems" (1974), ch. 23, as restated for Gram matrices by Bro & De Jong (1997):
//   minimise ½·xᵀG·x − hᵀx  subject to x ≥ 0,  G symmetric positive semi-definite (J × J).
// Deterministic: the same G, h give the same x (no randomness, fixed tie-breaking by index).
#pragma once

#include <facerelight/export.h>

#include <Eigen/Core>

namespace facerelight::albedo_detail {

/// Solves the problem above. A tiny ridge (1e-12·trace/J) keeps rank-deficient G solvable; the
/// active-set loop stops after `max_iterations` outer steps (default 3·J).
FACERELIGHT_API Eigen::VectorXd nnls_gram(const Eigen::MatrixXd& G, const Eigen::VectorXd& h,
                                          int max_iterations = 0);

}  // namespace facerelight::albedo_detail
