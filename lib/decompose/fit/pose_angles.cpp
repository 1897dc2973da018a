// Tait–Bryan angles of eos's pose convention: R = Ry(yaw)·Rx(pitch)·Rz(roll).
//
// With c/s of the three angles, that product has R(1,2) = −sin(pitch),
// (R(0,2), R(2,2)) = cos(pitch)·(sin(yaw), cos(yaw)) and
// (R(1,0), R(1,1)) = cos(pitch)·(sin(roll), cos(roll)), which gives the angles directly with
// pitch in [−90°, 90°].
#include <facerelight/fit.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace facerelight {

Eigen::Vector3f pose_angles(const Eigen::Matrix3f& rotation)
{
    const Eigen::Matrix3d R = rotation.cast<double>();
    const double deg = 180.0 / M_PI;
    const double pitch = std::asin(std::clamp(-R(1, 2), -1.0, 1.0));
    double yaw, roll;
    if (std::hypot(R(0, 2), R(2, 2)) > 1e-9) {
        yaw = std::atan2(R(0, 2), R(2, 2));
        roll = std::atan2(R(1, 0), R(1, 1));
    } else {
        // Gimbal lock (pitch = ±90°): only yaw ∓ roll is defined; report roll = 0.
        yaw = std::atan2(-R(2, 0), R(0, 0));
        roll = 0.0;
    }
    return Eigen::Vector3f(float(yaw * deg), float(pitch * deg), float(roll * deg));
}

Eigen::Matrix3f rotation_from_pose(float yaw, float pitch, float roll)
{
    const double rad = M_PI / 180.0;
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(double(yaw) * rad, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(double(pitch) * rad, Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(double(roll) * rad, Eigen::Vector3d::UnitZ()))
                                  .toRotationMatrix();
    return R.cast<float>();
}

}  // namespace facerelight
