// The Gauss–Newton depth update of the geometry refinement (depth_system.h).
#include "refine/depth_system.h"

#include <facerelight/parallel.h>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace facerelight::refine_detail {
namespace {

using SpMat = Eigen::SparseMatrix<double>;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0)
{
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double smoothstep(double e0, double e1, double x)
{
    if (e1 <= e0) return x < e0 ? 0.0 : 1.0;
    const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

/// Shading s = B(n)·L and its gradient ∇_n s (the basis polynomials differentiated in x, y, z).
void shade_and_gradient(const float* L, const double n[3], double& s, double g[3])
{
    const double x = n[0], y = n[1], z = n[2];
    s = kShK0 * L[0] + kShK1 * (z * L[1] + y * L[2] + x * L[3]) + kShK2 * (3 * z * z - 1) * L[4] +
        kShK3 * (y * z * L[5] + x * z * L[6] + x * y * L[7]) + kShK4 * (x * x - y * y) * L[8];
    g[0] = kShK1 * L[3] + kShK3 * (z * L[6] + y * L[7]) + 2 * kShK4 * x * L[8];
    g[1] = kShK1 * L[2] + kShK3 * (z * L[5] + x * L[7]) - 2 * kShK4 * y * L[8];
    g[2] = kShK1 * L[1] + 6 * kShK2 * z * L[4] + kShK3 * (y * L[5] + x * L[6]);
}

// Corners of cell (gx, gy) in the order TL, TR, BL, BR, and the centred slope stencils.
constexpr double kDp[4] = {-0.5, 0.5, -0.5, 0.5};  // ∂h/∂x
constexpr double kDq[4] = {-0.5, -0.5, 0.5, 0.5};  // ∂h/∂y (image y down)

/// One cell's normal for the slope change (dp, dq) of its corners: m = n_ref + n_z·(−dp, dq, 0).
struct CellNormal {
    double n[3];
    double inv_len;
};
CellNormal cell_normal(const Grid& g, std::size_t ci, double dp, double dq)
{
    const double nz = g.normal[2][ci];
    const double m[3] = {g.normal[0][ci] - nz * dp, g.normal[1][ci] + nz * dq, nz};
    const double len = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    CellNormal c;
    c.inv_len = len > 0 ? 1.0 / len : 0.0;
    for (int k = 0; k < 3; ++k) c.n[k] = m[k] * c.inv_len;
    return c;
}

}  // namespace

struct DepthSystem::Impl {
    const Grid& grid;
    std::vector<int> index;  // per corner: unknown index or −1
    std::vector<int> corner_of;
    std::vector<double> change;
    std::vector<std::size_t> data_cells;  // face cells with at least one free corner
    SpMat A;
    std::vector<double> base_values;         // A's values with the data term zero
    std::vector<int> diagonal;               // value position of (j, j)
    std::vector<std::array<int, 16>> slots;  // per data cell: value positions of its 4×4 block
    Eigen::SimplicialLDLT<SpMat, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt;
    bool use_cg = false;
    std::string solver = "SimplicialLDLT";

    explicit Impl(const Grid& g) : grid(g) {}

    std::array<std::size_t, 4> cell_corners(std::size_t ci) const
    {
        const int gx = int(ci % std::size_t(grid.width)), gy = int(ci / std::size_t(grid.width));
        return {grid.corner(gx, gy), grid.corner(gx + 1, gy), grid.corner(gx, gy + 1),
                grid.corner(gx + 1, gy + 1)};
    }

    void slopes(std::size_t ci, double& dp, double& dq) const
    {
        const auto c = cell_corners(ci);
        dp = dq = 0;
        for (int k = 0; k < 4; ++k) {
            dp += kDp[k] * change[c[std::size_t(k)]];
            dq += kDq[k] * change[c[std::size_t(k)]];
        }
    }

    int position(int row, int col) const
    {
        const int* inner = A.innerIndexPtr();
        const int* begin = inner + A.outerIndexPtr()[col];
        const int* end = inner + A.outerIndexPtr()[col + 1];
        const int* it = std::lower_bound(begin, end, row);
        return (it != end && *it == row) ? int(it - inner) : -1;
    }
};

DepthSystem::DepthSystem(const Grid& g, const RefineOptions& options, float band_px)
    : m_impl(std::make_unique<Impl>(g))
{
    Impl& s = *m_impl;
    const int cw = g.corner_width(), chh = g.height + 1;
    s.index.assign(g.corners(), -1);
    s.change.assign(g.corners(), 0.0);
    std::vector<float> corner_dist(g.corners(), 0.0f);
    auto is_face = [&](int gx, int gy) {
        return gx >= 0 && gy >= 0 && gx < g.width && gy < g.height && g.face[g.cell(gx, gy)];
    };
    for (int cy = 0; cy < chh; ++cy)
        for (int cx = 0; cx < cw; ++cx) {
            bool all = true;
            float dist = 1e30f;
            for (int dy = -1; dy <= 0; ++dy)
                for (int dx = -1; dx <= 0; ++dx) {
                    all = all && is_face(cx + dx, cy + dy);
                    if (is_face(cx + dx, cy + dy))
                        dist = std::min(dist, g.dist_px[g.cell(cx + dx, cy + dy)]);
                }
            if (!all) continue;
            const std::size_t j = g.corner(cx, cy);
            s.index[j] = int(s.corner_of.size());
            s.corner_of.push_back(int(j));
            corner_dist[j] = dist;
        }
    const int n = int(s.corner_of.size());

    // Regulariser: λ_s F² LᵀL + λ_0 / F² diag(μ).
    const double F = std::max(1.0, double(g.face_size));
    std::vector<Eigen::Triplet<double>> lt;
    int rows = 0;
    for (int cy = 0; cy < chh; ++cy)
        for (int cx = 0; cx < cw; ++cx) {
            const int centre = s.index[g.corner(cx, cy)];
            const int nb[4][2] = {{cx - 1, cy}, {cx + 1, cy}, {cx, cy - 1}, {cx, cy + 1}};
            bool touches = centre >= 0;
            for (const auto& q : nb)
                if (q[0] >= 0 && q[1] >= 0 && q[0] < cw && q[1] < chh)
                    touches = touches || s.index[g.corner(q[0], q[1])] >= 0;
            if (!touches) continue;
            if (centre >= 0) lt.emplace_back(rows, centre, -4.0);
            for (const auto& q : nb) {
                if (q[0] < 0 || q[1] < 0 || q[0] >= cw || q[1] >= chh) continue;
                const int j = s.index[g.corner(q[0], q[1])];
                if (j >= 0) lt.emplace_back(rows, j, 1.0);
            }
            ++rows;
        }
    SpMat L(rows, n);
    L.setFromTriplets(lt.begin(), lt.end());
    SpMat R = SpMat(L.transpose() * L) * (double(options.smoothness) * F * F);
    std::vector<Eigen::Triplet<double>> dt;
    for (int j = 0; j < n; ++j) {
        const double t = 1.0 - smoothstep(0.0, band_px, corner_dist[std::size_t(s.corner_of[j])]);
        dt.emplace_back(j, j, double(options.fidelity) / (F * F) * (1.0 + 1e4 * t * t));
    }
    // The data term's pattern: every pair of free corners of a face cell (values 0 for now).
    for (std::size_t ci = 0; ci < g.cells(); ++ci) {
        if (!g.face[ci]) continue;
        const auto c = s.cell_corners(ci);
        bool any = false;
        for (int a = 0; a < 4; ++a) {
            const int ia = s.index[c[std::size_t(a)]];
            if (ia < 0) continue;
            any = true;
            for (int b = 0; b < 4; ++b) {
                const int ib = s.index[c[std::size_t(b)]];
                if (ib >= 0) dt.emplace_back(ia, ib, 0.0);
            }
        }
        if (any) s.data_cells.push_back(ci);
    }
    SpMat D(n, n);
    D.setFromTriplets(dt.begin(), dt.end());
    s.A = R + D;
    s.A.makeCompressed();
    s.base_values.assign(s.A.valuePtr(), s.A.valuePtr() + s.A.nonZeros());
    s.diagonal.resize(std::size_t(n));
    for (int j = 0; j < n; ++j) s.diagonal[std::size_t(j)] = s.position(j, j);
    s.slots.resize(s.data_cells.size());
    for (std::size_t k = 0; k < s.data_cells.size(); ++k) {
        const auto c = s.cell_corners(s.data_cells[k]);
        for (int a = 0; a < 4; ++a)
            for (int b = 0; b < 4; ++b) {
                const int ia = s.index[c[std::size_t(a)]], ib = s.index[c[std::size_t(b)]];
                s.slots[k][std::size_t(a * 4 + b)] = ia >= 0 && ib >= 0 ? s.position(ia, ib) : -1;
            }
    }
    if (n > 0) s.ldlt.analyzePattern(s.A);
}

DepthSystem::~DepthSystem() = default;

int DepthSystem::unknowns() const
{
    return int(m_impl->corner_of.size());
}

const std::vector<double>& DepthSystem::change() const
{
    return m_impl->change;
}

const std::string& DepthSystem::solver() const
{
    return m_impl->solver;
}

void DepthSystem::cell_normals(std::array<std::vector<float>, 3>& normal) const
{
    const Impl& s = *m_impl;
    const Grid& g = s.grid;
    for (auto& c : normal) c.assign(g.cells(), 0.0f);
    parallel_for(0, std::int64_t(g.cells()), 4096, [&](std::int64_t b, std::int64_t e) {
        for (auto ci = std::size_t(b); ci < std::size_t(e); ++ci) {
            if (!g.face[ci]) continue;
            double dp, dq;
            s.slopes(ci, dp, dq);
            const CellNormal cn = cell_normal(g, ci, dp, dq);
            for (int k = 0; k < 3; ++k) normal[std::size_t(k)][ci] = float(cn.n[k]);
        }
    });
}

double DepthSystem::residual(const ShadingModel& model) const
{
    const Impl& s = *m_impl;
    const Grid& g = s.grid;
    struct Acc {
        double e = 0, w = 0;
    };
    const double inv = 1.0 / model.intensity_scale;
    const Acc acc = parallel_reduce(
        0, std::int64_t(g.cells()), 4096, Acc{},
        [&](std::int64_t b, std::int64_t e) {
            Acc a;
            for (auto ci = std::size_t(b); ci < std::size_t(e); ++ci) {
                const double w = model.weight[ci];
                if (!g.face[ci] || !(w > 0)) continue;
                double dp, dq;
                s.slopes(ci, dp, dq);
                const CellNormal cn = cell_normal(g, ci, dp, dq);
                for (int c = 0; c < 3; ++c) {
                    double sh, grad[3];
                    shade_and_gradient(model.light.row(c), cn.n, sh, grad);
                    const double r = (model.albedo[std::size_t(c)][ci] * sh - g.rgb[c][ci]) * inv;
                    a.e += w * r * r;
                }
                a.w += 3 * w;
            }
            return a;
        },
        [](Acc& x, const Acc& y) {
            x.e += y.e;
            x.w += y.w;
        });
    return acc.w > 0 ? std::sqrt(acc.e / acc.w) : 0.0;
}

void DepthSystem::step(const ShadingModel& model, double damping, RefineTimings& timings)
{
    Impl& s = *m_impl;
    const Grid& g = s.grid;
    const int n = unknowns();
    if (n == 0) return;
    auto t = Clock::now();

    // Per data cell: the 4×4 block Σ_c w ρ_c² j_c j_cᵀ / Ī² and the right-hand side
    // Σ_c w ρ_c j_c (ρ_c j_c·d − r_c) / Ī², j_c = a_c·Dp + b_c·Dq the linearised shading.
    struct Block {
        double H[16];
        double g[4];
    };
    std::vector<Block> blocks(s.data_cells.size());
    const double inv2 = 1.0 / (model.intensity_scale * model.intensity_scale);
    parallel_for(0, std::int64_t(blocks.size()), 1024, [&](std::int64_t b, std::int64_t e) {
        for (auto k = std::size_t(b); k < std::size_t(e); ++k) {
            Block& blk = blocks[k];
            std::fill(std::begin(blk.H), std::end(blk.H), 0.0);
            std::fill(std::begin(blk.g), std::end(blk.g), 0.0);
            const std::size_t ci = s.data_cells[k];
            const double w = model.weight[ci] * inv2;
            if (!(w > 0)) continue;
            const auto c = s.cell_corners(ci);
            double dp, dq;
            s.slopes(ci, dp, dq);
            const CellNormal cn = cell_normal(g, ci, dp, dq);
            const double nz = g.normal[2][ci];
            // ∂n/∂dp = (I − n nᵀ)(−n_z e_x) / |m|, ∂n/∂dq = (I − n nᵀ)(n_z e_y) / |m|.
            double jp[3], jq[3];
            for (int a = 0; a < 3; ++a) {
                jp[a] = (-(a == 0 ? 1.0 : 0.0) + cn.n[a] * cn.n[0]) * nz * cn.inv_len;
                jq[a] = ((a == 1 ? 1.0 : 0.0) - cn.n[a] * cn.n[1]) * nz * cn.inv_len;
            }
            double lin_d = 0;  // j·d for the current change (per unit of ρ a, b below)
            for (int ch = 0; ch < 3; ++ch) {
                double sh, grad[3];
                shade_and_gradient(model.light.row(ch), cn.n, sh, grad);
                const double rho = model.albedo[std::size_t(ch)][ci];
                const double a = rho * (grad[0] * jp[0] + grad[1] * jp[1] + grad[2] * jp[2]);
                const double bq = rho * (grad[0] * jq[0] + grad[1] * jq[1] + grad[2] * jq[2]);
                double j[4];
                lin_d = 0;
                for (int q = 0; q < 4; ++q) {
                    j[q] = a * kDp[q] + bq * kDq[q];
                    lin_d += j[q] * s.change[c[std::size_t(q)]];
                }
                const double r = rho * sh - g.rgb[ch][ci];
                for (int p = 0; p < 4; ++p) {
                    blk.g[p] += w * j[p] * (lin_d - r);
                    for (int q = 0; q < 4; ++q) blk.H[p * 4 + q] += w * j[p] * j[q];
                }
            }
        }
    });

    // Levenberg–Marquardt damping on the change of the cells' SLOPES (the nonlinearity is in
    // them): τ Σ_cells |S(d' − d)|², S the 2 × 4 slope stencil, τ = damping × the mean data
    // curvature per unit slope. Damping the heights themselves would freeze the smooth,
    // low-frequency part of the change, which the data constrains only through its slopes.
    double trace = 0;
    for (const Block& blk : blocks) trace += blk.H[0] + blk.H[5] + blk.H[10] + blk.H[15];
    const double tau = damping * (blocks.empty() ? 0.0 : trace / (2.0 * double(blocks.size())));
    double* values = s.A.valuePtr();
    std::copy(s.base_values.begin(), s.base_values.end(), values);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
    for (std::size_t k = 0; k < blocks.size(); ++k) {
        const auto c = s.cell_corners(s.data_cells[k]);
        double sd[4];
        for (int p = 0; p < 4; ++p) {
            sd[p] = 0;
            for (int q = 0; q < 4; ++q)
                sd[p] += (kDp[p] * kDp[q] + kDq[p] * kDq[q]) * s.change[c[std::size_t(q)]];
        }
        for (int p = 0; p < 4; ++p) {
            const int ip = s.index[c[std::size_t(p)]];
            if (ip < 0) continue;
            rhs[ip] += blocks[k].g[p] + tau * sd[p];
            for (int q = 0; q < 4; ++q) {
                const int slot = s.slots[k][std::size_t(p * 4 + q)];
                if (slot >= 0)
                    values[slot] +=
                        blocks[k].H[p * 4 + q] + tau * (kDp[p] * kDp[q] + kDq[p] * kDq[q]);
            }
        }
    }
    Eigen::VectorXd current(n);
    for (int j = 0; j < n; ++j) current[j] = s.change[std::size_t(s.corner_of[std::size_t(j)])];
    timings.system_ms += ms_since(t);

    t = Clock::now();
    Eigen::VectorXd next;
    if (!s.use_cg) {
        s.ldlt.factorize(s.A);
        if (s.ldlt.info() == Eigen::Success) {
            next = s.ldlt.solve(rhs);
            if (s.ldlt.info() != Eigen::Success || !next.allFinite()) s.use_cg = true;
        } else {
            s.use_cg = true;
        }
    }
    if (s.use_cg) {
        s.solver = "ConjugateGradient";
        Eigen::ConjugateGradient<SpMat, Eigen::Lower | Eigen::Upper,
                                 Eigen::IncompleteCholesky<double>>
            cg;
        cg.setMaxIterations(2000);
        cg.setTolerance(1e-8);
        cg.compute(s.A);
        next = cg.solveWithGuess(rhs, current);
        if (!next.allFinite()) next = current;
    }
    for (int j = 0; j < n; ++j) s.change[std::size_t(s.corner_of[std::size_t(j)])] = next[j];
    timings.solve_ms += ms_since(t);
}

}  // namespace facerelight::refine_detail
