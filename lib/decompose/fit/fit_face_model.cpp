// The landmark fit loop (eos fit_shape_and_pose; docs/fitting_notes.md §6):
//
//   camera from the mapped landmarks on the neutral face; ψ by NNLS; then, `iterations` times:
//   correspondences = mapped landmarks + front contour + occluding contour (from the previous
//   mesh and camera) → camera → identity α (base: neutral + expression) → expression ψ (base:
//   neutral + identity) → full mesh.
//
// Everything a solve needs per correspondence comes from per-vertex contiguous rows of the
// bases (precomputed by FaceFitter), so a solve costs O(correspondences × K) and only the mesh
// evaluation, needed by the occluding contour and the result, touches all vertices.
#include <facerelight/error.h>
#include <facerelight/fit.h>

#include "fit/camera_solve.h"
#include "fit/contour_correspondences.h"
#include "fit/nnls.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace facerelight {

namespace {

using Clock = std::chrono::steady_clock;
using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

double ms_since(Clock::time_point t0)
{
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Landmarks beyond this are garbage, not faces partly outside the frame.
constexpr float kMaxCoordinate = 1e9f;

// What FaceFitter precomputes per model.
struct FitterData {
    const FaceModel* model = nullptr;
    int n = 0, k = 0, e = 0;
    Eigen::VectorXf neutral;        // mean (+ PCA expression mean), 3N
    std::vector<float> basis_rows;  // [(3v + r)·K + k] = rescaled_basis(3v + r, k)
    std::vector<float> expr_rows;   // [(3v + r)·E + e] = expressions(3v + r, e)
};

}  // namespace

struct FaceFitter::Impl : FitterData {};

namespace {

// Working memory of one fit; sized once per fit, reused by every iteration.
struct Work {
    const FitterData* fitter = nullptr;
    const FitOptions* options = nullptr;
    int kp = 0;             // fitted shape coefficients
    Eigen::VectorXf shape;  // current full mesh S, 3N
    Eigen::VectorXd alpha, psi;
    std::vector<Correspondence> corr;
    Eigen::Matrix2Xd x;               // correspondence image points
    Eigen::Matrix3Xd X;               // their model points
    RowMatrixXd A;                    // 2m × (K' or E) design matrix
    Eigen::VectorXd r;                // 2m residuals
    Eigen::MatrixXd G_shape, G_expr;  // normal matrices (K' × K', E × E)
    Eigen::VectorXd h_shape, h_expr;
    Eigen::LDLT<Eigen::MatrixXd> ldlt_shape, ldlt_expr;
    NnlsSolver nnls;
    Eigen::VectorXf alpha_f, psi_f;  // float copies for the mesh evaluation
    OccludingContour occluding;
    FitTimings t;

    void reserve(std::size_t m)
    {
        if (std::size_t(x.cols()) >= m) return;
        const Eigen::Index cap = Eigen::Index(m + m / 2 + 16);
        x.resize(2, cap);
        X.resize(3, cap);
        A.resize(2 * cap, std::max(kp, fitter->e));
        r.resize(2 * cap);
    }

    // neutral_v + Ũ_v·α (with_alpha) + B_v·ψ (with_psi), one vertex.
    Eigen::Vector3d vertex(int v, bool with_alpha, bool with_psi) const
    {
        const auto& f = *fitter;
        Eigen::Vector3d p = f.neutral.segment<3>(3 * v).cast<double>();
        for (int c = 0; c < 3; ++c) {
            if (with_alpha && kp > 0)
                p[c] += Eigen::Map<const Eigen::VectorXf>(
                            f.basis_rows.data() + std::size_t(3 * v + c) * std::size_t(f.k), kp)
                            .cast<double>()
                            .dot(alpha);
            if (with_psi && psi.size() > 0)
                p[c] += Eigen::Map<const Eigen::VectorXf>(
                            f.expr_rows.data() + std::size_t(3 * v + c) * std::size_t(f.e), f.e)
                            .cast<double>()
                            .dot(psi);
        }
        return p;
    }

    // Rows of the linearised projection, in model millimetres: for a correspondence with
    // vertex v, the 2 × cols block [r1; −r2]·M_v (M = basis or blendshape rows) and the
    // residual (project(base_v) − x)/s. eos's pixel form multiplies both by s.
    void build(const Camera& cam, const std::vector<float>& rows, int stride, int cols,
               bool base_alpha, bool base_psi, bool pixels)
    {
        const std::size_t m = corr.size();
        const Eigen::Vector3d r1 = cam.rotation.row(0).cast<double>().transpose();
        const Eigen::Vector3d r2 = cam.rotation.row(1).cast<double>().transpose();
        const double s = cam.scale;
        const double f = pixels ? s : 1.0;
        for (std::size_t j = 0; j < m; ++j) {
            const int v = corr[j].vertex;
            const float* u = rows.data() + std::size_t(3 * v) * std::size_t(stride);
            using Row = Eigen::Map<const Eigen::RowVectorXf>;
            const Row u0(u, cols), u1(u + stride, cols), u2(u + 2 * stride, cols);
            A.row(Eigen::Index(2 * j)).head(cols) =
                f *
                (r1[0] * u0.cast<double>() + r1[1] * u1.cast<double>() + r1[2] * u2.cast<double>());
            A.row(Eigen::Index(2 * j + 1)).head(cols) =
                -f *
                (r2[0] * u0.cast<double>() + r2[1] * u1.cast<double>() + r2[2] * u2.cast<double>());
            const Eigen::Vector3d b = vertex(v, base_alpha, base_psi);
            const double px = s * r1.dot(b) + double(cam.translation.x());
            const double py = double(cam.translation.y()) - s * r2.dot(b);
            r[Eigen::Index(2 * j)] = (px - double(corr[j].point.x())) * f / s;
            r[Eigen::Index(2 * j + 1)] = (py - double(corr[j].point.y())) * f / s;
        }
    }

    // (AᵀA + reg·I)·z = −Aᵀr over the first `cols` columns: G (full, symmetric) and h.
    void normal_equations(int cols, double reg, Eigen::MatrixXd& G, Eigen::VectorXd& h)
    {
        const Eigen::Index rows = Eigen::Index(2 * corr.size());
        const auto Ab = A.topLeftCorner(rows, cols);
        G.setZero(cols, cols);
        G.selfadjointView<Eigen::Lower>().rankUpdate(Ab.transpose());
        for (int i = 0; i < cols; ++i)
            for (int j = i + 1; j < cols; ++j) G(i, j) = G(j, i);
        G.diagonal().array() += reg;
        h.resize(cols);
        h.noalias() = -(Ab.transpose() * r.head(rows));
    }

    double prior(float lambda) const
    {
        return options->lambda_in_eos_pixels ? 3.0 * double(lambda) : double(lambda);
    }

    void fit_identity(const Camera& cam)
    {
        if (kp == 0 || options->fixed_shape.size() > 0) return;
        const auto t0 = Clock::now();
        build(cam, fitter->basis_rows, fitter->k, kp, false, true, options->lambda_in_eos_pixels);
        normal_equations(kp, prior(options->lambda), G_shape, h_shape);
        ldlt_shape.compute(G_shape);
        alpha = ldlt_shape.solve(h_shape);
        t.shape += ms_since(t0);
    }

    void fit_expression(const Camera& cam)
    {
        const auto& f = *fitter;
        if (!options->fit_expressions || f.e == 0) return;
        const auto t0 = Clock::now();
        const bool pca = f.model->expression_kind == ExpressionKind::Pca;
        build(cam, f.expr_rows, f.e, f.e, true, false, options->lambda_in_eos_pixels);
        normal_equations(f.e, pca ? prior(options->lambda_expression) : 0.0, G_expr, h_expr);
        if (pca) {
            ldlt_expr.compute(G_expr);
            psi = ldlt_expr.solve(h_expr);
        } else {
            nnls.solve(G_expr, h_expr, psi, options->nnls_max_iterations);
        }
        t.expression += ms_since(t0);
    }

    void update_mesh()
    {
        const auto t0 = Clock::now();
        const FaceModel& m = *fitter->model;
        shape = fitter->neutral;
        alpha_f = alpha.cast<float>();
        psi_f = psi.cast<float>();
        if (kp > 0) shape.noalias() += m.rescaled_basis.leftCols(kp) * alpha_f;
        if (psi.size() > 0) shape.noalias() += m.expressions * psi_f;
        t.mesh += ms_since(t0);
    }

    // Camera from the current correspondences and mesh; keeps `cam` on a degenerate estimate.
    CameraStatus estimate(Camera& cam)
    {
        const auto t0 = Clock::now();
        const Eigen::Index m = Eigen::Index(corr.size());
        for (Eigen::Index j = 0; j < m; ++j) {
            const int v = corr[std::size_t(j)].vertex;
            x.col(j) = corr[std::size_t(j)].point.cast<double>();
            X.col(j) = shape.segment<3>(3 * v).cast<double>();
        }
        const CameraStatus status = solve_camera(x.leftCols(m), X.leftCols(m), cam);
        t.camera += ms_since(t0);
        return status;
    }
};

}  // namespace

FaceFitter::FaceFitter(const FaceModel& model) : m_impl(std::make_unique<Impl>())
{
    Impl& f = *m_impl;
    f.model = &model;
    f.n = model.num_vertices();
    f.k = model.num_components();
    f.e = model.num_expressions();
    if (f.n == 0 || model.triangles.empty()) throw Error("FaceFitter: the face model is empty");
    if (model.rescaled_basis.rows() != model.mean.size() ||
        model.expressions.rows() != model.mean.size())
        throw Error("FaceFitter: the model's bases do not match its mean");
    // A hand-made model must not make the fit read out of bounds.
    auto check = [&](bool ok, const std::string& what) {
        if (!ok) throw Error("FaceFitter: " + what);
    };
    for (const auto& t : model.triangles)
        for (int v : t) check(v >= 0 && v < f.n, "triangle vertex index out of range");
    for (const auto& lv : model.landmark_vertices)
        check(lv.landmark >= 1 && lv.landmark <= 68 && lv.vertex >= 0 && lv.vertex < f.n,
              "landmark mapping out of range");
    for (const auto* side : {&model.model_contour.right, &model.model_contour.left}) {
        check(side->size() <= 64, "more than 64 contour vertices per side");
        for (int v : *side) check(v >= 0 && v < f.n, "contour vertex out of range");
    }
    for (const auto* side : {&model.contour_landmarks_right, &model.contour_landmarks_left}) {
        check(side->size() <= 32, "more than 32 contour landmarks per side");
        for (int l : *side) check(l >= 1 && l <= 68, "contour landmark out of range");
    }
    check(model.edges.adjacent_faces.size() == model.edges.adjacent_vertices.size(),
          "inconsistent edge topology");
    const int nt = int(model.triangles.size());
    for (std::size_t i = 0; i < model.edges.adjacent_faces.size(); ++i) {
        const auto& fa = model.edges.adjacent_faces[i];
        const auto& ve = model.edges.adjacent_vertices[i];
        check(fa[0] >= -1 && fa[0] < nt && fa[1] >= 0 && fa[1] < nt && ve[0] >= 0 && ve[0] < f.n &&
                  ve[1] >= 0 && ve[1] < f.n,
              "edge topology out of range");
    }
    f.neutral = model.mean;
    if (model.expression_mean.size() == model.mean.size()) f.neutral += model.expression_mean;
    const std::size_t rows = std::size_t(model.mean.size());
    f.basis_rows.resize(rows * std::size_t(f.k));
    for (int c = 0; c < f.k; ++c)
        for (std::size_t i = 0; i < rows; ++i)
            f.basis_rows[i * std::size_t(f.k) + std::size_t(c)] =
                model.rescaled_basis(Eigen::Index(i), c);
    f.expr_rows.resize(rows * std::size_t(f.e));
    for (int c = 0; c < f.e; ++c)
        for (std::size_t i = 0; i < rows; ++i)
            f.expr_rows[i * std::size_t(f.e) + std::size_t(c)] =
                model.expressions(Eigen::Index(i), c);
}

FaceFitter::~FaceFitter() = default;
FaceFitter::FaceFitter(FaceFitter&&) noexcept = default;
FaceFitter& FaceFitter::operator=(FaceFitter&&) noexcept = default;

const FaceModel& FaceFitter::model() const
{
    return *m_impl->model;
}

FitResult FaceFitter::fit(const Eigen::Matrix2Xf& landmarks, int width, int height,
                          const FitOptions& options) const
{
    const auto start = Clock::now();
    const Impl& f = *m_impl;
    const FaceModel& model = *f.model;
    if (width <= 0 || height <= 0)
        throw Error("fit: invalid image size " + std::to_string(width) + "x" +
                    std::to_string(height));
    if (landmarks.cols() != 68)
        throw Error("fit: " + std::to_string(landmarks.cols()) + " landmarks, expected 68");
    if (options.iterations < 0)
        throw Error("fit: negative iteration count " + std::to_string(options.iterations));
    if (options.num_shape_coefficients > f.k || options.fixed_shape.size() > f.k)
        throw Error("fit: " +
                    std::to_string(std::max<Eigen::Index>(options.num_shape_coefficients,
                                                          options.fixed_shape.size())) +
                    " shape coefficients requested, the model has " + std::to_string(f.k));
    if (!options.fixed_shape.allFinite())
        throw Error("fit: the fixed identity coefficients are not finite");
    if (!(options.lambda >= 0.0f) || !(options.lambda_expression >= 0.0f))
        throw Error("fit: the prior strengths lambda must be >= 0");

    Work w;
    w.fitter = &f;
    w.options = &options;
    const bool fixed_identity = options.fixed_shape.size() > 0;
    w.kp = fixed_identity                       ? int(options.fixed_shape.size())
           : options.num_shape_coefficients < 0 ? f.k
                                                : options.num_shape_coefficients;
    w.alpha = fixed_identity ? Eigen::VectorXd(options.fixed_shape.cast<double>())
                             : Eigen::VectorXd::Zero(w.kp);
    w.psi = Eigen::VectorXd::Zero(f.e);
    w.shape = f.neutral;
    if (fixed_identity) w.update_mesh();  // the first camera sees the known identity

    std::vector<char> valid(68, 0);
    for (int l = 0; l < 68; ++l) {
        const float px = landmarks(0, l), py = landmarks(1, l);
        valid[std::size_t(l)] = std::isfinite(px) && std::isfinite(py) &&
                                std::abs(px) <= kMaxCoordinate && std::abs(py) <= kMaxCoordinate;
    }
    std::vector<Correspondence> fixed;
    for (const LandmarkVertex& lv : model.landmark_vertices) {
        const int l = lv.landmark - 1;
        if (l >= 0 && l < 68 && valid[std::size_t(l)])
            fixed.push_back({l, lv.vertex, landmarks.col(l), CorrespondenceKind::Landmark});
    }
    if (fixed.size() < 4)
        throw Error("fit: only " + std::to_string(fixed.size()) + " of the " +
                    std::to_string(model.landmark_vertices.size()) +
                    " mapped landmarks are valid; at least 4 are needed");

    w.corr.reserve(fixed.size() + 256);
    w.corr = fixed;
    w.reserve(fixed.size() + 256);
    Camera cam;
    switch (w.estimate(cam)) {
        case CameraStatus::Ok:
            break;
        case CameraStatus::TooFewPoints:
        case CameraStatus::CoplanarModel:
            throw Error("fit: the mapped landmarks' model vertices determine no camera");
        case CameraStatus::DegenerateImage:
            throw Error("fit: the landmarks are degenerate (collinear or coincident); no camera");
    }
    w.fit_expression(cam);
    w.update_mesh();

    const bool occluding = options.occluding_contour && !model.edges.adjacent_faces.empty();
    for (int it = 0; it < options.iterations; ++it) {
        w.corr = fixed;
        const float yaw = pose_angles(cam.rotation)[0];
        if (options.front_contour) {
            const auto t0 = Clock::now();
            front_contour_correspondences(model, w.shape.data(), cam, yaw,
                                          options.front_contour_yaw_threshold, landmarks, valid,
                                          w.corr);
            w.t.contour += ms_since(t0);
        }
        if (occluding) {
            const auto t0 = Clock::now();
            w.occluding.correspondences(model, w.shape.data(), cam, yaw, landmarks, valid,
                                        options.occluding_distance_threshold,
                                        options.visibility_resolution, w.corr);
            w.t.occluding += ms_since(t0);
        }
        w.reserve(w.corr.size());
        w.estimate(cam);  // a degenerate estimate keeps the previous camera
        w.fit_identity(cam);
        w.fit_expression(cam);
        w.update_mesh();
    }

    FitResult res;
    res.camera = cam;
    res.pose = pose_angles(cam.rotation);
    res.shape = w.alpha.cast<float>();
    res.expression = w.psi.cast<float>();
    res.vertices = Eigen::Map<const Eigen::Matrix3Xf>(w.shape.data(), 3, f.n);
    double sum = 0.0;
    for (const Correspondence& c : fixed)
        sum +=
            (cam.project(w.shape.segment<3>(3 * c.vertex)) - c.point).cast<double>().squaredNorm();
    res.rms_px = float(std::sqrt(sum / double(fixed.size())));
    res.landmarks_used = int(fixed.size());
    res.iterations = options.iterations;
    res.correspondences = std::move(w.corr);
    res.timings_ms = w.t;
    res.timings_ms.total = ms_since(start);
    if (!cam.rotation.allFinite() || !std::isfinite(cam.scale) || !cam.translation.allFinite() ||
        !res.shape.allFinite() || !res.expression.allFinite() || !res.vertices.allFinite() ||
        !std::isfinite(res.rms_px))
        throw Error("fit: the result is not finite (landmarks too far outside the image?)");
    return res;
}

FitResult fit_face_model(const FaceModel& model, const Eigen::Matrix2Xf& landmarks, int width,
                         int height, const FitOptions& options)
{
    return FaceFitter(model).fit(landmarks, width, height, options);
}

}  // namespace facerelight
