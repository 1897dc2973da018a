// Jaw-contour correspondences of the fit (docs/fitting_notes.md §5).
#pragma once

#include <facerelight/export.h>
#include <facerelight/face_model.h>
#include <facerelight/fit.h>

#include "fit/depth_buffer.h"

#include <Eigen/Core>

#include <vector>

namespace facerelight {

/// Front-facing contour (eos get_contour_correspondences): the right side (landmarks
/// contour_landmarks_right, vertices model_contour.right) if yaw ≥ −threshold, the left side if
/// yaw ≤ threshold, both lists concatenated when both apply; each valid selected landmark is
/// paired with the selected contour vertex whose projection (camera, shape S) is nearest (first
/// one on ties). Appends to `out`.
FACERELIGHT_API void front_contour_correspondences(const FaceModel& model, const float* shape,
                                                   const Camera& camera, float yaw_degrees,
                                                   float threshold_degrees,
                                                   const Eigen::Matrix2Xf& landmarks,
                                                   const std::vector<char>& valid,
                                                   std::vector<Correspondence>& out);

/// Occluding ("away-facing") contour, with the working memory kept between calls.
class FACERELIGHT_API OccludingContour {
public:
    /// Appends (landmark, vertex) pairs: the vertices of occluding edges of the mesh S under
    /// camera.rotation (edges whose two triangles face opposite ways, boundary edges skipped)
    /// that the depth buffer finds visible and whose projection is within d² ≤ threshold · s of
    /// their nearest far-side contour landmark (left side if yaw ≥ 0, else right).
    void correspondences(const FaceModel& model, const float* shape, const Camera& camera,
                         float yaw_degrees, const Eigen::Matrix2Xf& landmarks,
                         const std::vector<char>& valid, float threshold, int resolution,
                         std::vector<Correspondence>& out);

    /// The candidate vertices only (increasing order): endpoints of the occluding edges of S
    /// rotated by R. `rotated()` then holds R·S (3 × N).
    const std::vector<int>& boundary_vertices(const FaceModel& model, const float* shape,
                                              const Eigen::Matrix3f& rotation);
    const Eigen::Matrix3Xf& rotated() const { return m_rotated; }
    const DepthBuffer& depth() const { return m_depth; }

private:
    Eigen::Matrix3Xf m_rotated;
    std::vector<float> m_nz;
    std::vector<char> m_mark;
    std::vector<int> m_vertices;
    std::vector<int> m_away;
    DepthBuffer m_depth;
};

}  // namespace facerelight
