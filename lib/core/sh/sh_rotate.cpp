// Rotation of SH lighting, exact for bands 1 and 2.
//
// Rotating the light field by R turns the shading s(n) into s'(n) = s(Rᵀn). Band 0 is invariant.
// Band 1 is K1·(v·n) with v = (c3, c2, c1) (the x, y, z terms), so v' = R·v. Band 2 spans the
// quadratic harmonics, which rotations map into themselves; its 5×5 matrix M follows from
// c'·P(n) = c·P(Rᵀn) at five sample directions n_i (P = the five band-2 basis functions):
// A·c' = A_R·c with rows A_i = P(n_i), (A_R)_i = P(Rᵀn_i), hence M = A⁻¹·A_R.
#include <facerelight/error.h>
#include <facerelight/sh.h>

#include <Eigen/Dense>

#include <cmath>
#include <string>

namespace facerelight {

namespace {

using Matrix5d = Eigen::Matrix<double, 5, 5>;

void band2(const Eigen::Vector3d& n, double out[5])
{
    double b[9];
    sh_basis(n.x(), n.y(), n.z(), b);
    for (int k = 0; k < 5; ++k) out[k] = b[4 + k];
}

// Five directions whose band-2 values are linearly independent: each isolates one term.
const Eigen::Matrix<double, 5, 3>& sample_directions()
{
    static const Eigen::Matrix<double, 5, 3> d = [] {
        const double h = std::sqrt(0.5);
        Eigen::Matrix<double, 5, 3> m;
        m << 1, 0, 0, 0, 0, 1, h, h, 0, h, 0, h, 0, h, h;
        return m;
    }();
    return d;
}

const Matrix5d& sample_matrix_inverse()
{
    static const Matrix5d inv = [] {
        Matrix5d a;
        for (int i = 0; i < 5; ++i) {
            double p[5];
            band2(sample_directions().row(i).transpose(), p);
            for (int k = 0; k < 5; ++k) a(i, k) = p[k];
        }
        return Matrix5d(a.fullPivLu().inverse());
    }();
    return inv;
}

// Rotates by an exactly orthonormal double matrix.
ShLight rotate_orthonormal(const ShLight& light, const Eigen::Matrix3d& r)
{
    Matrix5d a_r;
    for (int i = 0; i < 5; ++i) {
        double p[5];
        band2(r.transpose() * sample_directions().row(i).transpose(), p);
        for (int k = 0; k < 5; ++k) a_r(i, k) = p[k];
    }
    const Matrix5d m2 = sample_matrix_inverse() * a_r;

    ShLight out;
    for (int c = 0; c < 3; ++c) {
        out.at(c, 0) = light.at(c, 0);
        const Eigen::Vector3d v(light.at(c, 3), light.at(c, 2), light.at(c, 1));
        const Eigen::Vector3d v2 = r * v;
        out.at(c, 3) = float(v2.x());
        out.at(c, 2) = float(v2.y());
        out.at(c, 1) = float(v2.z());
        Eigen::Matrix<double, 5, 1> q;
        for (int k = 0; k < 5; ++k) q[k] = light.at(c, 4 + k);
        const Eigen::Matrix<double, 5, 1> q2 = m2 * q;
        for (int k = 0; k < 5; ++k) out.at(c, 4 + k) = float(q2[k]);
    }
    return out;
}

double radians(float degrees, const char* what)
{
    if (!std::isfinite(degrees))
        throw Error(std::string(what) + ": rotation is not a finite number of degrees");
    return double(degrees) * M_PI / 180.0;
}

}  // namespace

ShLight sh_rotate(const ShLight& light, const Eigen::Matrix3f& rotation)
{
    const Eigen::Matrix3d r0 = rotation.cast<double>();
    if (!r0.allFinite()) throw Error("sh_rotate: rotation matrix has non-finite entries");
    if ((r0.transpose() * r0 - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-4)
        throw Error("sh_rotate: matrix is not orthonormal (not a rotation)");
    // Snap the float matrix to the nearest orthonormal one so that rotated samples stay unit.
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r0, Eigen::ComputeFullU | Eigen::ComputeFullV);
    return rotate_orthonormal(light, svd.matrixU() * svd.matrixV().transpose());
}

ShLight sh_rotate_view_axis(const ShLight& light, float degrees)
{
    const double a = radians(degrees, "sh_rotate_view_axis");
    Eigen::Matrix3d r;
    r << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
    return rotate_orthonormal(light, r);
}

ShLight sh_rotate_up_axis(const ShLight& light, float degrees)
{
    const double a = radians(degrees, "sh_rotate_up_axis");
    Eigen::Matrix3d r;
    r << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
    return rotate_orthonormal(light, r);
}

}  // namespace facerelight
