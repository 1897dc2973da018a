// Non-negative least squares, min ‖A·x − b‖² subject to x ≥ 0, by the active-set method of
// Lawson & Hanson ("Solving Least Squares Problems", 1974, ch. 23, algorithm NNLS).
#pragma once

#include <facerelight/export.h>

#include <Eigen/Core>

namespace facerelight {

/// Solves the problem given by its normal equations G = AᵀA (n × n, symmetric positive
/// semi-definite) and h = Aᵀb; x (n) receives the solution. Returns the number of outer
/// iterations, or −1 if `max_iterations` was reached first (x is then the last feasible
/// iterate). For the small n of expression fitting this form allocates nothing per iteration
/// beyond n-sized vectors.
FACERELIGHT_API int nnls_normal(const Eigen::MatrixXd& G, const Eigen::VectorXd& h,
                                Eigen::VectorXd& x, int max_iterations = 100);

/// nnls_normal(AᵀA, Aᵀb, …).
FACERELIGHT_API int nnls(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                         int max_iterations = 100);

}  // namespace facerelight
