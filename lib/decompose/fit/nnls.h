// Non-negative least squares, min ‖A·x − b‖² subject to x ≥ 0, by the active-set method of
// Lawson & Hanson ("Solving Least Squares Problems", 1974, ch. 23, algorithm NNLS).
#pragma once

#include <facerelight/export.h>

#include <Eigen/Core>

#include <vector>

namespace facerelight {

/// Lawson–Hanson on the normal equations, with its working memory kept between calls (no
/// heap allocation once the problem size has been seen).
class FACERELIGHT_API NnlsSolver {
public:
    /// Solves the problem given by G = AᵀA (n × n, symmetric positive semi-definite) and h = Aᵀb; x
    /// (n) receives the solution. Returns the number of outer iterations, or −1 if `max_iterations`
    /// was reached first (x is then the last feasible iterate).
    int solve(const Eigen::MatrixXd& G, const Eigen::VectorXd& h, Eigen::VectorXd& x,
              int max_iterations = 100);

private:
    bool solve_passive(const Eigen::MatrixXd& G, const Eigen::VectorXd& h);

    std::vector<char> m_passive;
    std::vector<int> m_index;
    Eigen::MatrixXd m_Gp;
    Eigen::VectorXd m_hp, m_z, m_w;
};

/// NnlsSolver().solve(G, h, …).
FACERELIGHT_API int nnls_normal(const Eigen::MatrixXd& G, const Eigen::VectorXd& h,
                                Eigen::VectorXd& x, int max_iterations = 100);

/// nnls_normal(AᵀA, Aᵀb, …).
FACERELIGHT_API int nnls(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                         int max_iterations = 100);

}  // namespace facerelight
