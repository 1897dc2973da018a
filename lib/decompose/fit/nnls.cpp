// Lawson–Hanson NNLS on the normal equations.
//
// Outer loop: with x feasible and the passive set P (where x may be > 0), the dual
// w = h − G·x is the negative gradient; if no w_j > tol for j outside P, x is optimal (KKT).
// Otherwise the j with the largest w_j joins P. Inner loop: z solves the unconstrained problem
// on P (G_PP z_P = h_P); if some z_j ≤ 0, step from x toward z as far as feasibility allows and
// move the variables that hit 0 out of P.
#include "fit/nnls.h"

#include <cmath>
#include <limits>

namespace facerelight {

// z_P = G_PP⁻¹ h_P, z = 0 outside P, by a Cholesky factorisation in the preallocated n × n
// buffer. False if G_PP is not (numerically) positive definite.
bool NnlsSolver::solve_passive(const Eigen::MatrixXd& G, const Eigen::VectorXd& h)
{
    m_index.clear();
    for (int j = 0; j < int(m_passive.size()); ++j)
        if (m_passive[std::size_t(j)]) m_index.push_back(j);
    const int p = int(m_index.size());
    double largest = 0.0;
    for (int a = 0; a < p; ++a) {
        m_hp[a] = h[m_index[std::size_t(a)]];
        for (int b = 0; b <= a; ++b)
            m_Gp(a, b) = G(m_index[std::size_t(a)], m_index[std::size_t(b)]);
        largest = std::max(largest, std::abs(m_Gp(a, a)));
    }
    // L·Lᵀ in the lower triangle.
    for (int j = 0; j < p; ++j) {
        double d = m_Gp(j, j);
        for (int k = 0; k < j; ++k) d -= m_Gp(j, k) * m_Gp(j, k);
        if (!(d > 1e-13 * largest)) return false;
        d = std::sqrt(d);
        m_Gp(j, j) = d;
        for (int i = j + 1; i < p; ++i) {
            double v = m_Gp(i, j);
            for (int k = 0; k < j; ++k) v -= m_Gp(i, k) * m_Gp(j, k);
            m_Gp(i, j) = v / d;
        }
    }
    for (int i = 0; i < p; ++i) {  // L·y = h_P
        double v = m_hp[i];
        for (int k = 0; k < i; ++k) v -= m_Gp(i, k) * m_hp[k];
        m_hp[i] = v / m_Gp(i, i);
    }
    for (int i = p - 1; i >= 0; --i) {  // Lᵀ·z = y
        double v = m_hp[i];
        for (int k = i + 1; k < p; ++k) v -= m_Gp(k, i) * m_hp[k];
        m_hp[i] = v / m_Gp(i, i);
    }
    m_z.setZero();
    for (int a = 0; a < p; ++a) m_z[m_index[std::size_t(a)]] = m_hp[a];
    return m_z.allFinite();
}

int NnlsSolver::solve(const Eigen::MatrixXd& G, const Eigen::VectorXd& h, Eigen::VectorXd& x,
                      int max_iterations)
{
    const int n = int(h.size());
    x.setZero(n);
    if (n == 0) return 0;
    m_passive.assign(std::size_t(n), 0);
    m_index.reserve(std::size_t(n));
    m_z.resize(n);
    m_w.resize(n);
    m_hp.resize(n);
    m_Gp.resize(n, n);
    // Tolerance on the dual relative to the problem's scale.
    const double scale = std::max(G.diagonal().cwiseAbs().maxCoeff(), h.cwiseAbs().maxCoeff());
    const double tol = 10.0 * std::numeric_limits<double>::epsilon() * double(n) *
                       std::max(scale, std::numeric_limits<double>::min());
    int iteration = 0;
    while (true) {
        m_w.noalias() = h - G * x;
        int best = -1;
        double best_w = tol;
        for (int j = 0; j < n; ++j)
            if (!m_passive[std::size_t(j)] && m_w[j] > best_w) {
                best_w = m_w[j];
                best = j;
            }
        if (best < 0) return iteration;
        if (iteration >= max_iterations) return -1;
        ++iteration;
        m_passive[std::size_t(best)] = 1;
        for (bool first = true;; first = false) {
            if (!solve_passive(G, h)) {
                // G_PP singular: the new column depends on the passive ones; drop it.
                m_passive[std::size_t(best)] = 0;
                return iteration;
            }
            if (first && m_z[best] <= 0.0) {
                // Only rounding can make the entering variable non-positive: x is optimal to
                // working precision, and re-adding the variable would cycle.
                m_passive[std::size_t(best)] = 0;
                return iteration;
            }
            bool feasible = true;
            for (int j : m_index)
                if (m_z[j] <= 0.0) feasible = false;
            if (feasible) {
                x = m_z;
                break;
            }
            double step = 1.0;
            int limiting = -1;
            for (int j : m_index)
                if (m_z[j] <= 0.0) {
                    const double t = x[j] / (x[j] - m_z[j]);
                    if (t < step || limiting < 0) {
                        step = t;
                        limiting = j;
                    }
                }
            x += step * (m_z - x);
            x[limiting] = 0.0;  // the variable that limited the step, exactly 0
            for (int j : m_index)
                if (x[j] <= 0.0) {
                    m_passive[std::size_t(j)] = 0;
                    x[j] = 0.0;
                }
        }
    }
}

int nnls_normal(const Eigen::MatrixXd& G, const Eigen::VectorXd& h, Eigen::VectorXd& x,
                int max_iterations)
{
    NnlsSolver solver;
    return solver.solve(G, h, x, max_iterations);
}

int nnls(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, Eigen::VectorXd& x, int max_iterations)
{
    const Eigen::MatrixXd G = A.transpose() * A;
    const Eigen::VectorXd h = A.transpose() * b;
    return nnls_normal(G, h, x, max_iterations);
}

}  // namespace facerelight
