// Landmark-based fit of a morphable face model: camera (pose), identity shape, expression and
// jaw contour from 68 iBUG landmarks.
//
// The method is eos's fit_shape_and_pose (Huber et al., "A Multiresolution 3D Morphable Face
// Model and Fitting Framework", VISAPP 2016; docs/fitting_notes.md), re-implemented:
//   1. a scaled-orthographic camera from the 2D–3D correspondences, linear least squares then
//      orthonormalised (Hartley & Zisserman's affine "Gold Standard" without normalisation,
//      as eos does);
//   2. the identity shape α by regularised linear least squares (Aldrian & Smith, "Inverse
//      Rendering of Faces with a 3D Morphable Model", PAMI 2013);
//   3. the expression blendshape weights ψ ≥ 0 by non-negative least squares (Lawson & Hanson,
//      "Solving Least Squares Problems", 1974, ch. 23);
//   4. jaw-contour correspondences: the front-facing contour landmarks to their nearest model
//      contour vertex, the far-side contour landmarks to the vertices of the mesh's occluding
//      boundary that are visible (tested with a depth buffer of the mesh);
// iterated a fixed number of times.
//
// Frames (DESIGN §4): landmarks are image pixels, x right, y down, the centre of the top-left
// pixel at (0, 0). The camera maps model millimetres to those pixels (facerelight::Camera,
// facerelight:camera). Pose angles follow eos: R = Ry(yaw)·Rx(pitch)·Rz(roll) with R the
// model→camera rotation; positive yaw = the face turns toward the image right (the subject looks
// to their left), positive pitch = looks down, positive roll = the head tilts toward the
// subject's right shoulder.
#pragma once

#include <facerelight/export.h>
#include <facerelight/face_model.h>
#include <facerelight/mesh.h>

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace facerelight {

struct FitOptions {
    int iterations = 5;               ///< contour/pose/shape/expression rounds (eos: 5)
    int num_shape_coefficients = -1;  ///< first K' shape components to fit; -1 = all
    /// A known identity: when not empty, α is fixed to these K' = size() coefficients (the
    /// first K' components, in standard deviations) and not solved — only the camera,
    /// expression and contours are fitted (e.g. a shot's identity shared by all its frames,
    /// decompose :identity=). num_shape_coefficients is then ignored.
    Eigen::VectorXf fixed_shape;

    /// Identity prior strength. By default the landmark residuals are measured in model
    /// millimetres (pixels divided by the camera scale s), so the prior does not depend on the
    /// face's size in the image: α minimises Σ‖r_px / s‖² + lambda·‖α‖², i.e. lambda is the
    /// variance (mm²) of a landmark coordinate's error in model units. eos's pixel-form λ
    /// corresponds to lambda = 3·λ / s² (19 mm² for eos's λ = 30 at s = 2.18 px/mm, 250 mm² at
    /// s = 0.6). The default, 8 mm² (σ ≈ 2.8 mm), gives on the five shared .pts images RMS
    /// 3.39, 5.46, 6.52, 3.34, 11.38 px against eos's 3.69, 5.74, 7.03, 3.54, 12.04, with
    /// ‖α‖ = 4 to 8 (a typical face of the prior has ‖α‖ ≈ √63 ≈ 8), where eos's pixel-form
    /// prior pulls small faces toward the mean (‖α‖ ≈ 1 at s = 0.6 px/mm).
    float lambda = 8.0f;
    /// true: eos's pixel form instead, (AᵀA + 3·lambda·I)α = −Aᵀr with residuals in pixels and
    /// eos's Ω = 1/3 px⁻²; lambda = 30 then reproduces fit-model.cpp. For comparisons only: its
    /// strength grows as the face gets smaller in the image.
    bool lambda_in_eos_pixels = false;
    /// Prior strength of a PCA expression model (same units as lambda); unused for blendshapes.
    float lambda_expression = 8.0f;

    bool fit_expressions = true;    ///< fit ψ (NNLS for blendshapes)
    bool front_contour = true;      ///< correspondences of the front-facing jaw contour
    bool occluding_contour = true;  ///< correspondences of the far-side (occluding) contour
    /// Front contour: the subject's right side is used if yaw ≥ −threshold, the left if
    /// yaw ≤ +threshold, both within ±threshold (degrees; eos: 7.5).
    float front_contour_yaw_threshold = 7.5f;
    /// Occluding contour: a visible boundary vertex projected at distance d (px) from its
    /// nearest far-side contour landmark is kept if d² ≤ threshold · s (s = px/mm; eos: 180).
    float occluding_distance_threshold = 180.0f;
    /// Depth-buffer resolution for the visibility of occluding-boundary vertices: cells along
    /// the longer side of the rotated mesh's bounding box (~3 mm cells for the SFM). The test
    /// is exact (eos's ray cast) at any resolution; this only trades binning against per-cell
    /// list length, i.e. speed.
    int visibility_resolution = 64;
    int nnls_max_iterations = 100;  ///< Lawson–Hanson iteration limit (eos: 100)
};

/// How a correspondence of the fit came about.
enum class CorrespondenceKind {
    Landmark,         ///< a landmark with a fixed vertex (landmark mapping)
    FrontContour,     ///< a front-facing contour landmark and its nearest contour vertex
    OccludingContour  ///< a visible occluding-boundary vertex and its nearest far-side landmark
};

struct Correspondence {
    int landmark = 0;       ///< index into the landmarks, 0-based (iBUG number − 1)
    int vertex = 0;         ///< model vertex, 0-based
    Eigen::Vector2f point;  ///< the landmark's image position (px)
    CorrespondenceKind kind = CorrespondenceKind::Landmark;
};

/// Wall-clock time of each stage in milliseconds, summed over the iterations.
struct FitTimings {
    double camera = 0;      ///< camera estimates
    double shape = 0;       ///< identity solves
    double expression = 0;  ///< expression solves
    double contour = 0;     ///< front-contour correspondences
    double occluding = 0;   ///< occluding boundary, visibility and its correspondences
    double mesh = 0;        ///< evaluating the full mesh
    double total = 0;
};

struct FitResult {
    Camera camera;               ///< model mm → image px (DESIGN §5, facerelight:camera)
    Eigen::Vector3f pose;        ///< yaw, pitch, roll in degrees (DESIGN §4, facerelight:pose)
    Eigen::VectorXf shape;       ///< K' identity coefficients α (standard deviations)
    Eigen::VectorXf expression;  ///< E expression coefficients ψ (≥ 0 for blendshapes)
    Eigen::Matrix3Xf vertices;   ///< 3 × N fitted mesh, model space (mm)
    float rms_px = 0;            ///< RMS reprojection error over the valid mapped landmarks
    int landmarks_used = 0;      ///< valid mapped landmarks (≤ 50 for the SFM)
    int iterations = 0;
    FitTimings timings_ms;
    std::vector<Correspondence> correspondences;  ///< those of the last camera/shape solve
};

/// Fits one model to many landmark sets. Construction checks the model's indices (a hand-made
/// model cannot make the fit read out of bounds; Error otherwise) and precomputes what does not
/// change between fits: per-vertex contiguous rows of the shape and expression bases (≈1 ms,
/// 2.8 MB for the SFM). The model must outlive the fitter. fit() is const and may be called
/// from several threads at once.
class FACERELIGHT_API FaceFitter {
public:
    explicit FaceFitter(const FaceModel& model);
    ~FaceFitter();
    FaceFitter(FaceFitter&&) noexcept;
    FaceFitter& operator=(FaceFitter&&) noexcept;

    /// Fits to `landmarks` (2 × 68, iBUG order, image pixels of DESIGN §4) in an image of
    /// width × height pixels (checked, but the scaled-orthographic fit does not depend on them;
    /// landmarks outside the image are used as they are). Landmarks with a non-finite
    /// coordinate or one beyond ±1e9 px are treated as missing. Single-threaded and
    /// deterministic: the same input gives bit-identical output.
    ///
    /// Throws Error if the image size is not positive, if fewer than 4 mapped landmarks are
    /// valid, or if their layout determines no camera (collinear, or all at one point): there
    /// is no safe fallback for the first camera. Later in the loop a degenerate camera estimate
    /// keeps the previous camera. The result is checked to be finite.
    FitResult fit(const Eigen::Matrix2Xf& landmarks, int width, int height,
                  const FitOptions& options = {}) const;

    const FaceModel& model() const;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

/// One-shot fit: FaceFitter(model).fit(...). Prefer a FaceFitter for several fits.
FACERELIGHT_API FitResult fit_face_model(const FaceModel& model, const Eigen::Matrix2Xf& landmarks,
                                         int width, int height, const FitOptions& options = {});

/// The scaled-orthographic camera that best maps `model_points` (3 × n, mm) to `image_points`
/// (2 × n, px) in the least-squares sense: the affine 2 × 4 camera by linear least squares,
/// then s = the mean norm of its two rotation rows and R the nearest rotation (SVD) to the
/// normalised rows and their cross product. Exact for exact projections of non-coplanar
/// points. Throws Error for n < 4, coplanar model points or a degenerate (collinear) image
/// layout.
FACERELIGHT_API Camera estimate_camera(const Eigen::Matrix2Xf& image_points,
                                       const Eigen::Matrix3Xf& model_points);

/// (yaw, pitch, roll) in degrees of a rotation, R = Ry(yaw)·Rx(pitch)·Rz(roll), pitch in
/// [−90°, 90°] (eos's tait_bryan_angles(R, 1, 0, 2)).
FACERELIGHT_API Eigen::Vector3f pose_angles(const Eigen::Matrix3f& rotation);
/// The rotation of pose angles in degrees (the inverse of pose_angles).
FACERELIGHT_API Eigen::Matrix3f rotation_from_pose(float yaw, float pitch, float roll);

/// The facerelight:fit JSON (DESIGN §5): rms_px, iterations, lambda (+ lambda_units), shape,
/// expression (+ expression_names), pose, scale, landmarks_used, correspondences and
/// timings_ms per stage.
FACERELIGHT_API std::string fit_json(const FitResult& result, const FitOptions& options,
                                     const FaceModel& model);

}  // namespace facerelight
