// Lighting solve from 9×9 normal equations, with condition number and fallbacks.
#include "sh_normal_equations.h"

#include "nnls.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace facerelight::albedo_detail {
namespace {

constexpr double kSingular = 1e30;

int terms_of(int order)
{
    return order >= 2 ? 9 : (order == 1 ? 4 : 1);
}

// Pixels an order needs before its fit is trusted: min_pixels for order 2, a quarter for order 1.
std::int64_t pixels_needed(int order, int min_pixels)
{
    if (order >= 2) return std::max(9, min_pixels);
    if (order == 1) return std::max(4, min_pixels / 4);
    return 1;
}

std::string format_number(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
}

// Unconstrained or non-negative solve of (M + ridge) x = r for the first n terms.
Eigen::VectorXd solve_terms(const Eigen::MatrixXd& M, const Eigen::VectorXd& r, double ridge,
                            const Eigen::MatrixXd* atoms)
{
    const Eigen::Index n = M.rows();
    Eigen::MatrixXd Mr = M;
    Mr.diagonal().array() += ridge;
    if (!atoms) {
        Eigen::VectorXd x = Mr.ldlt().solve(r);
        for (Eigen::Index i = 0; i < n; ++i)
            if (!std::isfinite(x(i))) return Eigen::VectorXd::Zero(n);
        return x;
    }
    const Eigen::MatrixXd A = atoms->topRows(n);
    const Eigen::MatrixXd G = A.transpose() * Mr * A;
    const Eigen::VectorXd h = A.transpose() * r;
    return A * nnls_gram(G, h);
}

}  // namespace

Eigen::Matrix<double, 9, 9> NormalEquations::matrix() const
{
    Eigen::Matrix<double, 9, 9> out;
    int k = 0;
    for (int i = 0; i < 9; ++i)
        for (int j = i; j < 9; ++j) {
            out(i, j) = m[std::size_t(k)];
            out(j, i) = m[std::size_t(k)];
            ++k;
        }
    return out;
}

Eigen::Matrix<double, 9, 1> NormalEquations::rhs() const
{
    Eigen::Matrix<double, 9, 1> out;
    for (int i = 0; i < 9; ++i) out(i) = r[std::size_t(i)];
    return out;
}

double condition_number(const Eigen::MatrixXd& m)
{
    if (m.size() == 0 || !m.allFinite()) return kSingular;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m, Eigen::EigenvaluesOnly);
    if (es.info() != Eigen::Success) return kSingular;
    const double lo = es.eigenvalues().minCoeff(), hi = es.eigenvalues().maxCoeff();
    if (!(hi > 0.0) || !(lo > 0.0)) return kSingular;
    return std::min(hi / lo, kSingular);
}

Eigen::MatrixXd light_atoms(int directions, float min_z)
{
    directions = std::max(directions, 1);
    std::vector<Eigen::Vector3d> dirs;
    const double golden = M_PI * (1.0 + std::sqrt(5.0));
    for (int i = 0; i < directions; ++i) {
        const double z = 1.0 - 2.0 * (i + 0.5) / directions;
        if (z < double(min_z)) continue;
        const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
        const double phi = golden * (i + 0.5);
        dirs.emplace_back(rho * std::cos(phi), rho * std::sin(phi), z);
    }
    Eigen::MatrixXd A(9, Eigen::Index(dirs.size()) + 1);
    for (std::size_t j = 0; j < dirs.size(); ++j) {
        const ShLight l = sh_directional(dirs[j].cast<float>());
        for (int k = 0; k < 9; ++k) A(k, Eigen::Index(j)) = double(l.at(0, k));
    }
    A.col(A.cols() - 1).setZero();
    A(0, A.cols() - 1) = 1.0 / double(kShK0);  // shading 1 for every normal
    return A;
}

LightSolve solve_light(const NormalEquations& eq, const LightSolveOptions& opt)
{
    LightSolve out;
    const Eigen::Matrix<double, 9, 9> M9 = eq.matrix();
    const Eigen::Matrix<double, 9, 1> r9 = eq.rhs();
    const int requested = std::clamp(opt.order, 1, 2);
    const double kappa = std::max(opt.max_condition, 1.0 + 1e-9);

    auto cond_of = [&](int order) {
        const int n = terms_of(order);
        return condition_number(M9.topLeftCorner(n, n));
    };
    out.condition = cond_of(requested);

    int order = requested;
    double ridge_scale = opt.regularization;  // relative to trace / terms
    std::string why;
    const bool too_few = eq.pixels < pixels_needed(requested, opt.min_pixels);
    const bool ill = out.condition > kappa;
    if (too_few || ill) {
        why = too_few ? "only " + std::to_string(eq.pixels) + " usable pixels"
                      : "normal matrix ill-conditioned (condition " + format_number(out.condition) +
                            " > " + format_number(kappa) + ")";
        if (!too_few && opt.fallback == AlbedoOptions::Fallback::Tikhonov) {
            // Smallest ridge bringing (λmax + μ) / (λmin + μ) down to kappa.
            const int n = terms_of(order);
            Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(M9.topLeftCorner(n, n),
                                                              Eigen::EigenvaluesOnly);
            const double hi = std::max(es.eigenvalues().maxCoeff(), 0.0);
            const double lo = std::max(es.eigenvalues().minCoeff(), 0.0);
            const double mu = std::max((hi - kappa * lo) / (kappa - 1.0), 0.0);
            const double trace = M9.topLeftCorner(n, n).trace();
            if (hi > 0.0 && trace > 0.0) {
                ridge_scale = std::max(ridge_scale, mu * n / trace);
                out.fallback = true;
                out.warning =
                    why + ": Tikhonov-regularised order-" + std::to_string(order) + " lighting";
            }
        }
        if (!out.fallback) {
            // Lower orders until one is well-posed; order 0 needs one pixel with weight.
            while (order > 0 &&
                   (eq.pixels < pixels_needed(order, opt.min_pixels) || cond_of(order) > kappa))
                --order;
            out.fallback = true;
            out.warning = why + ": order-" + std::to_string(order) + " lighting";
        }
    }

    const int n = terms_of(order);
    if (order == 0 && !(M9(0, 0) > 0.0)) {
        out.order_used = 0;
        out.fallback = true;
        out.warning = (why.empty() ? std::string("no usable pixels") : why) + ": no lighting";
        return out;
    }
    const Eigen::MatrixXd M = M9.topLeftCorner(n, n);
    const Eigen::VectorXd r = r9.head(n);
    const double ridge = ridge_scale > 0.0 ? ridge_scale * M.trace() / n : 0.0;
    const Eigen::VectorXd x = solve_terms(M, r, ridge, opt.atoms);
    out.coefficients.head(n) = x;
    out.order_used = order;
    return out;
}

}  // namespace facerelight::albedo_detail
