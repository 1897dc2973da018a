// Shot-level stability of a decomposed sequence (facerelight::decompose; DESIGN §6 --frames;
// docs/sequences.md). A per-frame decomposition re-estimates everything from that frame alone:
// its landmarks jitter by a pixel or two from frame to frame (detectors do), and the identity
// shape, expression, pose and so the normals and the SH lighting jitter with them. Two remedies,
// usable together:
//
// 1. One identity for the shot (decompose :identity-out=FILE then :identity=FILE). The shot
//    identity is the α that explains the landmarks of many frames JOINTLY: each frame's final
//    fit gives the linear identity system of fit.h step 2 at that frame's camera, expression and
//    contour correspondences (residuals in model millimetres), A_t·α ≈ −r_t; the systems are
//    summed and solved once with the prior of every frame,
//        (Σ_t A_tᵀA_t + T·λ·I) α = −Σ_t A_tᵀ r_t      (T frames),
//    i.e. the frames' average evidence under one frame's prior: the shape step of a multi-image
//    fit (eos's fit_shape_and_pose for several images; Huber et al., VISAPP 2016) with the
//    per-frame cameras held fixed. The prior is counted per frame, not once for the shot,
//    because the frames of a shot are not independent evidence (the landmark-to-vertex
//    mismatch of the model is the same in all of them) and because a prior counted once lets the
//    components the landmarks hardly constrain pick up the jitter: on bench_shots' moving head
//    that raised the normal error from 5.3° to 9.0° (docs/sequences.md). Frames then fit only the
//    camera and expression against the fixed α (FitOptions::fixed_shape).
//
// 2. Temporal smoothing over a window of N frames (decompose :smooth=N). The estimate for frame
//    t is a CAUSAL local regression over the raw (unsmoothed) per-frame estimates of the frames
//    t−N … t (frame numbers) that this ShotState has seen — only past frames, because a frame's
//    output is written before the next frame is read:
//      - pose: the rotation (as rotation vectors of R_i·R_tᵀ), log scale and translation of the
//        scaled-orthographic camera (mesh.h), each fitted by a least-squares line in time and
//        evaluated at t: a causal Savitzky–Golay filter of degree 1, which follows a head turning
//        at constant speed without lag;
//      - expression: the same line, clamped at 0 for blendshapes;
//      - identity (unless fixed): the mean — an identity does not move;
//      - lighting: the mean of the 27 SH coefficients (a constant light stays constant). The
//        frame's shading is re-evaluated with the smoothed light on the frame's normals and the
//        albedo rescaled by shading_raw / shading_smoothed, so albedo · shading is still the photo.
//    The mesh is re-evaluated from the smoothed identity and expression, and the camera replaced
//    by the smoothed one, before rasterisation: normals, P, Z and the matte come from the
//    smoothed geometry.
//
// Determinism: a frame's result depends on the raw estimates of frames t−N … t only, and a raw
// pose estimate depends only on its own frame, so a run that has evaluated those frames (a
// resumed run or a farm task with --preroll 2N: the raw light of frame t−N depends on the pose
// history of frames t−2N …) gives the same output as one run over the whole shot. Frames must be
// given in increasing order; the state is thread-safe, but frames decomposed concurrently see
// whichever neighbours are done, so the host refuses :smooth with --parallel-frames.
#pragma once

#include <facerelight/export.h>
#include <facerelight/face_model.h>
#include <facerelight/fit.h>
#include <facerelight/sh.h>

#include <Eigen/Core>

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace facerelight {

/// A shot identity (the :identity= file, JSON): α and where it came from.
struct ShotIdentity {
    Eigen::VectorXf shape;    ///< K' identity coefficients α (standard deviations)
    std::vector<int> frames;  ///< frames it was fitted from
    float lambda = 0.0f;      ///< the prior strength used (mm², FitOptions::lambda)
    int model_vertices = 0;   ///< vertex count of the model it belongs to
};

/// Reads a shot identity file; throws Error naming the file and what is wrong.
FACERELIGHT_API ShotIdentity read_shot_identity(const std::string& path);
/// Writes it atomically (a temporary name in the same folder, then renamed).
FACERELIGHT_API void write_shot_identity(const std::string& path, const ShotIdentity& identity);

/// The identity normal equations of one frame at its final fit: G = AᵀA (K' × K') and
/// h = −Aᵀr (K'), with A and r of fit.h step 2 over fit.correspondences at fit.camera and
/// fit.expression (residuals in model mm), K' = fit.shape.size(). (G + λI)⁻¹h is the α that
/// frame's last identity solve would give.
FACERELIGHT_API void identity_normal_equations(const FaceModel& model, const FitResult& fit,
                                               Eigen::MatrixXd& G, Eigen::VectorXd& h);

struct ShotOptions {
    int smooth = 0;             ///< temporal window N in frames (t−N … t); 0: no smoothing
    std::string identity_out;   ///< "" or the file the shot identity is written to
    float identity_lambda = 8;  ///< per-frame prior of the joint identity (mm², FitOptions::lambda)
};

/// What smoothing did to one frame (for facerelight:fit's "shot" entry).
struct ShotSmoothing {
    int pose_frames = 1;   ///< frames in the pose/expression window (1: the raw fit)
    float raw_rms_px = 0;  ///< landmark RMS of the raw fit (the smoothed one is in FitResult)
};

/// The per-shot state of a sequence decomposition (see the top of this file). Keep one per
/// shot (the decompose plugin keeps it in the Session) and give it the frames in order.
class FACERELIGHT_API ShotState {
public:
    explicit ShotState(ShotOptions options);
    ~ShotState();
    ShotState(const ShotState&) = delete;
    ShotState& operator=(const ShotState&) = delete;

    const ShotOptions& options() const { return m_options; }

    /// Records `fit` as the raw fit of `face` in `frame` and replaces it by the smoothed fit:
    /// camera, pose, expression, identity (not when `identity_fixed`), vertices, rms_px (over
    /// the mapped landmarks, at the smoothed geometry). A no-op when smooth is 0.
    ShotSmoothing smooth_fit(int frame, int face, FitResult& fit, const FaceModel& model,
                             bool identity_fixed);

    /// Records `raw` as the light of `face` in `frame`; returns the mean over the window and the
    /// number of frames in it (`raw` itself when smooth is 0).
    ShLight smooth_light(int frame, int face, const ShLight& raw, int* frames_used = nullptr);

    /// Adds the frame's fit to the joint identity and rewrites options().identity_out with the
    /// joint solution over every frame added so far (summed in (face, frame) order, so the file
    /// is the same whatever order frames arrive in). A no-op when identity_out is "".
    void add_identity(int frame, int face, const FitResult& fit, const FaceModel& model);

private:
    struct RawFit {
        Eigen::Matrix3f rotation;
        float log_scale = 0;
        Eigen::Vector2f translation;
        Eigen::VectorXf expression, shape;
    };
    struct Normal {
        Eigen::MatrixXd G;
        Eigen::VectorXd h;
    };
    using Key = std::pair<int, int>;  // (face, frame)
    void prune(int face, int frame);

    ShotOptions m_options;
    std::mutex m_mutex;
    std::map<Key, RawFit> m_fits;
    std::map<Key, ShLight> m_lights;
    std::map<Key, Normal> m_identity;
    Eigen::MatrixXd m_G;  // running sums in key order
    Eigen::VectorXd m_h;
};

}  // namespace facerelight
