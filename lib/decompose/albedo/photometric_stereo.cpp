// Per-pixel Lambertian photometric stereo (photometric_stereo.h).
#include <facerelight/photometric_stereo.h>

#include <facerelight/error.h>
#include <facerelight/parallel.h>

#include <Eigen/Dense>

#include <cmath>

namespace facerelight {

PhotometricStereoResult photometric_stereo(const PhotometricStereoOutputs& dst,
                                           const std::vector<const float*>& images,
                                           const std::vector<Eigen::Vector3f>& directions,
                                           std::size_t count,
                                           const PhotometricStereoOptions& options)
{
    if (images.size() != directions.size())
        throw Error("photometric_stereo: " + std::to_string(images.size()) + " images but " +
                    std::to_string(directions.size()) + " light directions");
    if (images.size() < 3)
        throw Error("photometric_stereo: needs at least 3 images, got " +
                    std::to_string(images.size()));
    for (const float* im : images)
        if (!im) throw Error("photometric_stereo: null image");
    std::vector<Eigen::Vector3d> dirs;
    for (const Eigen::Vector3f& d : directions) {
        const Eigen::Vector3d v = d.cast<double>();
        if (!(v.norm() > 0.0) || !v.allFinite())
            throw Error("photometric_stereo: light direction of zero length");
        dirs.push_back(v.normalized());
    }
    const int min_images = std::max(options.min_images, 3);

    const std::size_t valid = parallel_reduce(
        0, std::int64_t(count), 4096, std::size_t(0),
        [&](std::int64_t b, std::int64_t e) {
            std::size_t n_valid = 0;
            for (std::int64_t ii = b; ii < e; ++ii) {
                const auto i = std::size_t(ii);
                Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
                Eigen::Vector3d r = Eigen::Vector3d::Zero();
                int kept = 0;
                for (std::size_t k = 0; k < images.size(); ++k) {
                    const float v = images[k][i];
                    if (!(v >= options.low && v <= options.high)) continue;
                    A += dirs[k] * dirs[k].transpose();
                    r += double(v) * dirs[k];
                    ++kept;
                }
                Eigen::Vector3d g = Eigen::Vector3d::Zero();
                bool ok = kept >= min_images;
                if (ok) {
                    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(A);
                    const double lo = es.eigenvalues().minCoeff(), hi = es.eigenvalues().maxCoeff();
                    ok = lo > 1e-10 * hi;
                    if (ok) g = A.ldlt().solve(r);
                }
                const double rho = g.norm();
                ok = ok && std::isfinite(rho) && rho > 0.0;
                const Eigen::Vector3d n = ok ? Eigen::Vector3d(g / rho) : Eigen::Vector3d::Zero();
                for (int c = 0; c < 3; ++c)
                    if (dst.normal[c]) dst.normal[c][i] = float(n(c));
                if (dst.albedo) dst.albedo[i] = ok ? float(rho) : 0.0f;
                if (dst.valid) dst.valid[i] = ok ? 1.0f : 0.0f;
                n_valid += ok ? 1 : 0;
            }
            return n_valid;
        },
        [](std::size_t& acc, std::size_t part) { acc += part; });
    PhotometricStereoResult result;
    result.valid_pixels = valid;
    return result;
}

}  // namespace facerelight
