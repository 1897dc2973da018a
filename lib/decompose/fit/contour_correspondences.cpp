// Front-facing and occluding jaw-contour correspondences (eos get_contour_correspondences and
// find_occluding_edge_correspondences; docs/fitting_notes.md §5), with the occluding vertices'
// visibility from a depth buffer instead of eos's ray casts.
#include "fit/contour_correspondences.h"

#include <limits>

namespace facerelight {

namespace {

Eigen::Vector3f vertex(const float* shape, int v)
{
    return Eigen::Vector3f(shape[3 * v], shape[3 * v + 1], shape[3 * v + 2]);
}

int sign(float x)
{
    return (x > 0.0f) - (x < 0.0f);
}

}  // namespace

void front_contour_correspondences(const FaceModel& model, const float* shape, const Camera& camera,
                                   float yaw_degrees, float threshold_degrees,
                                   const Eigen::Matrix2Xf& landmarks,
                                   const std::vector<char>& valid, std::vector<Correspondence>& out)
{
    const bool right = yaw_degrees >= -threshold_degrees;
    const bool left = yaw_degrees <= threshold_degrees;
    // Selected landmarks and candidates; both sides concatenated when both apply (as eos).
    // FaceFitter limits a side to 32 landmarks and 64 vertices; the bounds only guard memory.
    int lms[64], nl = 0;
    int verts[128], nv = 0;
    Eigen::Vector2f proj[128];
    auto add_side = [&](const std::vector<int>& l, const std::vector<int>& v) {
        for (int k : l)
            if (nl < 64) lms[nl++] = k - 1;
        for (int k : v)
            if (nv < 128) verts[nv++] = k;
    };
    if (right) add_side(model.contour_landmarks_right, model.model_contour.right);
    if (left) add_side(model.contour_landmarks_left, model.model_contour.left);
    if (nv == 0) return;
    for (int i = 0; i < nv; ++i) proj[i] = camera.project(vertex(shape, verts[i]));
    for (int i = 0; i < nl; ++i) {
        const int l = lms[i];
        if (l < 0 || l >= int(valid.size()) || !valid[std::size_t(l)]) continue;
        const Eigen::Vector2f x = landmarks.col(l);
        int best = 0;
        float best_d = std::numeric_limits<float>::infinity();
        for (int k = 0; k < nv; ++k) {
            const float d = (proj[k] - x).squaredNorm();
            if (d < best_d) {
                best_d = d;
                best = k;
            }
        }
        out.push_back({l, verts[best], x, CorrespondenceKind::FrontContour});
    }
}

const std::vector<int>& OccludingContour::boundary_vertices(const FaceModel& model,
                                                            const float* shape,
                                                            const Eigen::Matrix3f& rotation)
{
    const int n = model.num_vertices();
    m_rotated.noalias() = rotation * Eigen::Map<const Eigen::Matrix3Xf>(shape, 3, n);
    // z of each rotated triangle's normal (v1 − v0) × (v2 − v0); only its sign matters.
    m_nz.resize(model.triangles.size());
    for (std::size_t t = 0; t < model.triangles.size(); ++t) {
        const auto& tri = model.triangles[t];
        const float ax = m_rotated(0, tri[0]), ay = m_rotated(1, tri[0]);
        m_nz[t] = (m_rotated(0, tri[1]) - ax) * (m_rotated(1, tri[2]) - ay) -
                  (m_rotated(1, tri[1]) - ay) * (m_rotated(0, tri[2]) - ax);
    }
    m_mark.assign(std::size_t(n), 0);
    for (std::size_t e = 0; e < model.edges.adjacent_faces.size(); ++e) {
        const auto& f = model.edges.adjacent_faces[e];
        if (f[0] < 0) continue;  // boundary edge
        if (sign(m_nz[std::size_t(f[0])]) != sign(m_nz[std::size_t(f[1])])) {
            m_mark[std::size_t(model.edges.adjacent_vertices[e][0])] = 1;
            m_mark[std::size_t(model.edges.adjacent_vertices[e][1])] = 1;
        }
    }
    m_vertices.clear();
    for (int v = 0; v < n; ++v)
        if (m_mark[std::size_t(v)]) m_vertices.push_back(v);
    return m_vertices;
}

void OccludingContour::correspondences(const FaceModel& model, const float* shape,
                                       const Camera& camera, float yaw_degrees,
                                       const Eigen::Matrix2Xf& landmarks,
                                       const std::vector<char>& valid, float threshold,
                                       int resolution, std::vector<Correspondence>& out)
{
    m_away.clear();
    for (int k : yaw_degrees >= 0.0f ? model.contour_landmarks_left : model.contour_landmarks_right)
        if (k >= 1 && k <= int(valid.size()) && valid[std::size_t(k - 1)]) m_away.push_back(k - 1);
    if (m_away.empty() || model.edges.adjacent_faces.empty()) return;
    const std::vector<int>& candidates = boundary_vertices(model, shape, camera.rotation);
    if (candidates.empty()) return;
    m_depth.rasterise(m_rotated, model.triangles, resolution, &candidates);
    const float max_d2 = threshold * camera.scale;
    const float s = camera.scale;
    for (int v : candidates) {
        const Eigen::Vector3f p = m_rotated.col(v);
        if (!m_depth.visible(v, m_rotated, model.triangles)) continue;
        const Eigen::Vector2f x(s * p.x() + camera.translation.x(),
                                camera.translation.y() - s * p.y());
        int best = -1;
        float best_d = std::numeric_limits<float>::infinity();
        for (int l : m_away) {
            const float d = (landmarks.col(l) - x).squaredNorm();
            if (d < best_d) {
                best_d = d;
                best = l;
            }
        }
        if (best >= 0 && best_d <= max_d2)
            out.push_back({best, v, landmarks.col(best), CorrespondenceKind::OccludingContour});
    }
}

}  // namespace facerelight
