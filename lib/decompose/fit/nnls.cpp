// Lawson–Hanson NNLS on the normal equations.
//
// Outer loop: with x feasible and the passive set P (where x may be > 0), the dual
// w = h − G·x is the negative gradient; if no w_j > tol for j outside P, x is optimal (KKT).
// Otherwise the j with the largest w_j joins P. Inner loop: z solves the unconstrained problem
// on P (G_PP z_P = h_P); if some z_j ≤ 0, step from x toward z as far as feasibility allows and
// move the variables that hit 0 out of P.
#include "fit/nnls.h"

#include <Eigen/Cholesky>

#include <cmath>
#include <limits>

namespace facerelight {

namespace {

// z_P = G_PP⁻¹ h_P, z = 0 outside P. Returns false if G_PP is not positive definite enough.
bool solve_passive(const Eigen::MatrixXd& G, const Eigen::VectorXd& h,
                   const std::vector<char>& passive, Eigen::VectorXd& z, Eigen::MatrixXd& Gp,
                   Eigen::VectorXd& hp, std::vector<int>& index)
{
    index.clear();
    for (int j = 0; j < int(passive.size()); ++j)
        if (passive[std::size_t(j)]) index.push_back(j);
    const int p = int(index.size());
    for (int a = 0; a < p; ++a) {
        hp[a] = h[index[std::size_t(a)]];
        for (int b = 0; b < p; ++b) Gp(a, b) = G(index[std::size_t(a)], index[std::size_t(b)]);
    }
    Eigen::LDLT<Eigen::MatrixXd> ldlt(Gp.topLeftCorner(p, p));
    if (ldlt.info() != Eigen::Success) return false;
    const Eigen::VectorXd zp = ldlt.solve(hp.head(p));
    if (!zp.allFinite()) return false;
    z.setZero();
    for (int a = 0; a < p; ++a) z[index[std::size_t(a)]] = zp[a];
    return true;
}

}  // namespace

int nnls_normal(const Eigen::MatrixXd& G, const Eigen::VectorXd& h, Eigen::VectorXd& x,
                int max_iterations)
{
    const int n = int(h.size());
    x = Eigen::VectorXd::Zero(n);
    if (n == 0) return 0;
    std::vector<char> passive(std::size_t(n), 0);
    std::vector<int> index;
    index.reserve(std::size_t(n));
    Eigen::MatrixXd Gp(n, n);
    Eigen::VectorXd hp(n), z(n), w(n);
    // Tolerance on the dual relative to the problem's scale.
    const double scale = std::max(G.diagonal().cwiseAbs().maxCoeff(), h.cwiseAbs().maxCoeff());
    const double tol = 10.0 * std::numeric_limits<double>::epsilon() * double(n) *
                       std::max(scale, std::numeric_limits<double>::min());
    int iteration = 0;
    while (true) {
        w.noalias() = h - G * x;
        int best = -1;
        double best_w = tol;
        for (int j = 0; j < n; ++j)
            if (!passive[std::size_t(j)] && w[j] > best_w) {
                best_w = w[j];
                best = j;
            }
        if (best < 0) return iteration;
        if (iteration >= max_iterations) return -1;
        ++iteration;
        passive[std::size_t(best)] = 1;
        for (bool first = true;; first = false) {
            if (!solve_passive(G, h, passive, z, Gp, hp, index)) {
                // G_PP singular: the new column is dependent on the passive ones; drop it.
                passive[std::size_t(best)] = 0;
                return iteration;
            }
            if (first && z[best] <= 0.0) {
                // Only rounding can make the entering variable non-positive: x is optimal to
                // working precision, and re-adding the variable would cycle.
                passive[std::size_t(best)] = 0;
                return iteration;
            }
            bool feasible = true;
            for (int j : index)
                if (z[j] <= 0.0) feasible = false;
            if (feasible) {
                x = z;
                break;
            }
            double step = 1.0;
            int limiting = -1;
            for (int j : index)
                if (z[j] <= 0.0) {
                    const double t = x[j] / (x[j] - z[j]);
                    if (t < step || limiting < 0) {
                        step = t;
                        limiting = j;
                    }
                }
            x += step * (z - x);
            x[limiting] = 0.0;  // the variable that limited the step, exactly 0
            for (int j : index)
                if (x[j] <= 0.0) {
                    passive[std::size_t(j)] = 0;
                    x[j] = 0.0;
                }
        }
    }
}

int nnls(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, Eigen::VectorXd& x, int max_iterations)
{
    const Eigen::MatrixXd G = A.transpose() * A;
    const Eigen::VectorXd h = A.transpose() * b;
    return nnls_normal(G, h, x, max_iterations);
}

}  // namespace facerelight
