// Lawson–Hanson active-set NNLS on a Gram matrix (see nnls.h).
#include "nnls.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <vector>

namespace facerelight::albedo_detail {
namespace {

// Unconstrained minimiser of the problem restricted to the passive set P.
Eigen::VectorXd solve_passive(const Eigen::MatrixXd& G, const Eigen::VectorXd& h,
                              const std::vector<int>& passive)
{
    const int p = int(passive.size());
    Eigen::MatrixXd Gp(p, p);
    Eigen::VectorXd hp(p);
    for (int i = 0; i < p; ++i) {
        hp(i) = h(passive[std::size_t(i)]);
        for (int j = 0; j < p; ++j) Gp(i, j) = G(passive[std::size_t(i)], passive[std::size_t(j)]);
    }
    return Gp.ldlt().solve(hp);
}

}  // namespace

Eigen::VectorXd nnls_gram(const Eigen::MatrixXd& G_in, const Eigen::VectorXd& h, int max_iterations)
{
    const int n = int(h.size());
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    if (n == 0) return x;
    Eigen::MatrixXd G = G_in;
    const double trace = std::max(G.trace(), 0.0);
    G.diagonal().array() += 1e-12 * trace / n + 1e-300;
    if (max_iterations <= 0) max_iterations = 3 * n;

    const double tol = 1e-12 * std::max(h.cwiseAbs().maxCoeff(), trace);
    std::vector<char> in_passive(std::size_t(n), 0);
    std::vector<int> passive;
    Eigen::VectorXd grad = h - G * x;  // negative gradient
    for (int outer = 0; outer < max_iterations; ++outer) {
        int best = -1;
        double best_value = tol;
        for (int j = 0; j < n; ++j)
            if (!in_passive[std::size_t(j)] && grad(j) > best_value) {
                best_value = grad(j);
                best = j;
            }
        if (best < 0) break;
        in_passive[std::size_t(best)] = 1;
        passive.push_back(best);
        std::sort(passive.begin(), passive.end());

        for (int inner = 0; inner < 4 * n; ++inner) {
            const Eigen::VectorXd z = solve_passive(G, h, passive);
            bool feasible = true;
            for (Eigen::Index i = 0; i < z.size(); ++i)
                if (!(z(i) > 0.0)) feasible = false;
            if (feasible) {
                for (std::size_t i = 0; i < passive.size(); ++i) x(passive[i]) = z(Eigen::Index(i));
                break;
            }
            // Step from x towards z until the first passive variable hits zero.
            double alpha = 1.0;
            for (std::size_t i = 0; i < passive.size(); ++i) {
                const double xi = x(passive[i]), zi = z(Eigen::Index(i));
                if (!(zi > 0.0)) {
                    const double denom = xi - zi;
                    const double a = denom > 0.0 ? xi / denom : 0.0;
                    alpha = std::min(alpha, a);
                }
            }
            std::vector<int> kept;
            for (std::size_t i = 0; i < passive.size(); ++i) {
                const int j = passive[i];
                x(j) += alpha * (z(Eigen::Index(i)) - x(j));
                if (x(j) <= 1e-15 * (1.0 + std::abs(z(Eigen::Index(i))))) {
                    x(j) = 0.0;
                    in_passive[std::size_t(j)] = 0;
                } else {
                    kept.push_back(j);
                }
            }
            passive.swap(kept);
            if (passive.empty()) break;
        }
        grad = h - G * x;
    }
    for (int j = 0; j < n; ++j)
        if (!(x(j) > 0.0) || !std::isfinite(x(j))) x(j) = 0.0;
    return x;
}

}  // namespace facerelight::albedo_detail
