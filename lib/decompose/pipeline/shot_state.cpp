// Temporal smoothing of a shot (shot.h): causal local regressions over the raw per-frame fits
// and lights of the frames t−N … t.
#include <facerelight/error.h>
#include <facerelight/shot.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>

namespace facerelight {
namespace {

// The least-squares line through (tau_i, y_i), evaluated at tau = 0 (the current frame; every
// tau_i ≤ 0). One sample, or samples all at one time: their mean.
Eigen::VectorXd line_at_zero(const std::vector<double>& tau, const std::vector<Eigen::VectorXd>& y)
{
    const std::size_t n = tau.size();
    double tm = 0.0;
    for (double t : tau) tm += t;
    tm /= double(n);
    Eigen::VectorXd ym = Eigen::VectorXd::Zero(y.front().size());
    for (const auto& v : y) ym += v;
    ym /= double(n);
    double stt = 0.0;
    Eigen::VectorXd sty = Eigen::VectorXd::Zero(ym.size());
    for (std::size_t i = 0; i < n; ++i) {
        stt += (tau[i] - tm) * (tau[i] - tm);
        sty += (tau[i] - tm) * (y[i] - ym);
    }
    if (stt <= 0.0) return ym;
    return ym - (sty / stt) * tm;
}

Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& r)
{
    const Eigen::AngleAxisd aa(r);
    return aa.angle() * aa.axis();
}

Eigen::Matrix3d rotation_from_vector(const Eigen::Vector3d& w)
{
    const double angle = w.norm();
    if (angle < 1e-12) return Eigen::Matrix3d::Identity();
    return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

// Nearest rotation (the smoothed matrix is a rotation up to rounding; keep it exact).
Eigen::Matrix3f orthonormal(const Eigen::Matrix3d& m)
{
    const Eigen::Quaterniond q(m);
    return q.normalized().toRotationMatrix().cast<float>();
}

template <class Map>
void erase_before(Map& map, int face, int oldest)
{
    map.erase(map.lower_bound({face, std::numeric_limits<int>::min()}),
              map.lower_bound({face, oldest}));
}

}  // namespace

ShotState::ShotState(ShotOptions options) : m_options(std::move(options))
{
    if (m_options.smooth < 0) throw Error("shot: the smoothing window must be >= 0 frames");
}

ShotState::~ShotState() = default;

void ShotState::prune(int face, int frame)
{
    // Frames are given in increasing order: anything older than the window is no longer needed.
    const int oldest = frame - m_options.smooth;
    erase_before(m_fits, face, oldest);
    erase_before(m_lights, face, oldest);
}

ShotSmoothing ShotState::smooth_fit(int frame, int face, FitResult& fit, const FaceModel& model,
                                    bool identity_fixed)
{
    ShotSmoothing report;
    report.raw_rms_px = fit.rms_px;
    if (m_options.smooth == 0) return report;

    std::vector<double> tau;
    std::vector<Eigen::VectorXd> rot, cam, expr, shape;
    const Eigen::Matrix3d rt = fit.camera.rotation.cast<double>();
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        RawFit raw;
        raw.rotation = fit.camera.rotation;
        raw.log_scale = std::log(fit.camera.scale);
        raw.translation = fit.camera.translation;
        raw.expression = fit.expression;
        raw.shape = fit.shape;
        m_fits[{face, frame}] = std::move(raw);
        prune(face, frame);
        for (auto it = m_fits.lower_bound({face, frame - m_options.smooth});
             it != m_fits.end() && it->first.first == face && it->first.second <= frame; ++it) {
            const RawFit& r = it->second;
            if (r.expression.size() != fit.expression.size() || r.shape.size() != fit.shape.size())
                continue;  // another fit setup (cannot happen within one shot; be safe)
            tau.push_back(double(it->first.second - frame));
            rot.push_back(rotation_vector(r.rotation.cast<double>() * rt.transpose()));
            Eigen::VectorXd c(3);
            c << double(r.log_scale), double(r.translation.x()), double(r.translation.y());
            cam.push_back(c);
            expr.push_back(r.expression.cast<double>());
            shape.push_back(r.shape.cast<double>());
        }
    }
    report.pose_frames = int(tau.size());
    if (tau.size() < 2) return report;

    const Eigen::Vector3d w = line_at_zero(tau, rot);
    fit.camera.rotation = orthonormal(rotation_from_vector(w) * rt);
    const Eigen::VectorXd c = line_at_zero(tau, cam);
    fit.camera.scale = float(std::exp(c[0]));
    fit.camera.translation = Eigen::Vector2f(float(c[1]), float(c[2]));
    fit.pose = pose_angles(fit.camera.rotation);
    if (fit.expression.size() > 0) {
        Eigen::VectorXf e = line_at_zero(tau, expr).cast<float>();
        if (model.expression_kind == ExpressionKind::Blendshapes) e = e.cwiseMax(0.0f);
        fit.expression = e;
    }
    if (!identity_fixed && fit.shape.size() > 0) {
        Eigen::VectorXd mean = Eigen::VectorXd::Zero(fit.shape.size());
        for (const auto& s : shape) mean += s;
        fit.shape = (mean / double(shape.size())).cast<float>();
    }
    const Eigen::VectorXf s = model_shape(model, fit.shape, fit.expression);
    fit.vertices = Eigen::Map<const Eigen::Matrix3Xf>(s.data(), 3, s.size() / 3);

    double sum = 0.0;
    int count = 0;
    for (const Correspondence& k : fit.correspondences)
        if (k.kind == CorrespondenceKind::Landmark) {
            sum += (fit.camera.project(fit.vertices.col(k.vertex)) - k.point)
                       .cast<double>()
                       .squaredNorm();
            ++count;
        }
    if (count > 0) fit.rms_px = float(std::sqrt(sum / count));
    if (!fit.camera.rotation.allFinite() || !std::isfinite(fit.camera.scale) ||
        !fit.vertices.allFinite())
        throw Error("shot smoothing gave a non-finite fit for frame " + std::to_string(frame));
    return report;
}

ShLight ShotState::smooth_light(int frame, int face, const ShLight& raw, int* frames_used)
{
    if (frames_used) *frames_used = 1;
    if (m_options.smooth == 0) return raw;
    std::lock_guard<std::mutex> lock(m_mutex);
    m_lights[{face, frame}] = raw;
    prune(face, frame);
    std::array<double, 27> sum{};
    int n = 0;
    for (auto it = m_lights.lower_bound({face, frame - m_options.smooth});
         it != m_lights.end() && it->first.first == face && it->first.second <= frame; ++it) {
        for (std::size_t k = 0; k < 27; ++k) sum[k] += double(it->second.c[k]);
        ++n;
    }
    if (frames_used) *frames_used = n;
    ShLight out;
    for (std::size_t k = 0; k < 27; ++k) out.c[k] = float(sum[k] / double(n));
    return out;
}

}  // namespace facerelight
