// Lawson–Hanson NNLS against brute force over all active sets.
#include "fit/nnls.h"

#include <gtest/gtest.h>

#include <Eigen/QR>

#include <limits>
#include <random>

using namespace facerelight;

namespace {

// The minimum of ‖Ax − b‖² over x ≥ 0: the optimum is the unconstrained least-squares
// solution on some support set, so try every support and keep the best feasible one.
double brute_force(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, Eigen::VectorXd& best)
{
    const int n = int(A.cols());
    double best_f = (b).squaredNorm();
    best = Eigen::VectorXd::Zero(n);
    for (int mask = 1; mask < (1 << n); ++mask) {
        std::vector<int> cols;
        for (int j = 0; j < n; ++j)
            if (mask & (1 << j)) cols.push_back(j);
        Eigen::MatrixXd As(A.rows(), Eigen::Index(cols.size()));
        for (std::size_t k = 0; k < cols.size(); ++k) As.col(Eigen::Index(k)) = A.col(cols[k]);
        const Eigen::VectorXd xs = As.colPivHouseholderQr().solve(b);
        if ((xs.array() < 0.0).any()) continue;
        Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
        for (std::size_t k = 0; k < cols.size(); ++k) x[cols[k]] = xs[Eigen::Index(k)];
        const double f = (A * x - b).squaredNorm();
        if (f < best_f) {
            best_f = f;
            best = x;
        }
    }
    return best_f;
}

}  // namespace

TEST(Nnls, MatchesBruteForceOnRandomSmallProblems)
{
    std::mt19937 rng(42);
    std::normal_distribution<double> g(0.0, 1.0);
    int with_active = 0;
    for (int trial = 0; trial < 400; ++trial) {
        const int n = 1 + trial % 6;
        const int m = n + int(trial / 6) % 8;
        Eigen::MatrixXd A(m, n);
        Eigen::VectorXd b(m);
        for (int i = 0; i < m; ++i) {
            b[i] = g(rng);
            for (int j = 0; j < n; ++j) A(i, j) = g(rng);
        }
        Eigen::VectorXd x, ref;
        const int iterations = nnls(A, b, x, 100);
        ASSERT_GE(iterations, 0) << "trial " << trial;
        const double f_ref = brute_force(A, b, ref);
        const double f = (A * x - b).squaredNorm();
        EXPECT_GE(x.minCoeff(), 0.0);
        EXPECT_NEAR(f, f_ref, 1e-9 * (1.0 + f_ref)) << "trial " << trial;
        EXPECT_LT((x - ref).cwiseAbs().maxCoeff(), 1e-6) << "trial " << trial;
        with_active += (ref.array() == 0.0).any() && (ref.array() > 0.0).any();
    }
    EXPECT_GT(with_active, 100);  // the tests exercise mixed active sets
}

TEST(Nnls, KnownSolutions)
{
    // Unconstrained optimum already non-negative.
    Eigen::MatrixXd A = Eigen::MatrixXd::Identity(3, 3);
    Eigen::VectorXd x;
    nnls(A, Eigen::Vector3d(1, 2, 3), x);
    EXPECT_LT((x - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
    // Negative components clamp to 0 for orthogonal columns.
    nnls(A, Eigen::Vector3d(-1, 2, -3), x);
    EXPECT_LT((x - Eigen::Vector3d(0, 2, 0)).norm(), 1e-12);
    // All-negative target: x = 0.
    nnls(A, Eigen::Vector3d(-1, -2, -3), x);
    EXPECT_EQ(x, Eigen::Vector3d::Zero());
    // A zero column and a duplicated column: the objective is still optimal.
    Eigen::MatrixXd B(4, 3);
    B << 1, 0, 1, 2, 0, 2, 0, 0, 0, 1, 0, 1;
    Eigen::VectorXd ref;
    const Eigen::Vector4d b(1, 1, 5, 2);
    nnls(B, b, x);
    EXPECT_NEAR((B * x - b).squaredNorm(), brute_force(B, b, ref), 1e-10);
    EXPECT_TRUE(x.allFinite());
    // Empty problem.
    nnls(Eigen::MatrixXd(3, 0), Eigen::Vector3d(1, 1, 1), x);
    EXPECT_EQ(x.size(), 0);
}
