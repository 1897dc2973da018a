// Helpers shared by the SH tests: sample normals and an independent standard real SH.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <random>
#include <vector>

namespace facerelight::test {

/// `count` uniformly random unit vectors (fixed seed); with `front_only`, n_z ≥ 0.
inline std::vector<Eigen::Vector3d> random_normals(int count, unsigned seed, bool front_only)
{
    std::mt19937 rng(seed);
    std::normal_distribution<double> g(0.0, 1.0);
    std::vector<Eigen::Vector3d> out;
    while (int(out.size()) < count) {
        Eigen::Vector3d v(g(rng), g(rng), g(rng));
        if (v.norm() < 1e-6) continue;
        v.normalize();
        if (front_only) v.z() = std::abs(v.z());
        out.push_back(v);
    }
    return out;
}

/// Standard orthonormal real SH (no Condon–Shortley phase), written out from the textbook
/// formulas, in the thesis order (0,0) (1,0) (1,-1) (1,1) (2,0) (2,-1) (2,1) (2,-2) (2,2).
inline void textbook_sh9(double x, double y, double z, double out[9])
{
    const double pi = 3.14159265358979323846;
    out[0] = 1.0 / (2.0 * std::sqrt(pi));
    out[1] = std::sqrt(3.0 / (4.0 * pi)) * z;
    out[2] = std::sqrt(3.0 / (4.0 * pi)) * y;
    out[3] = std::sqrt(3.0 / (4.0 * pi)) * x;
    out[4] = std::sqrt(5.0 / (16.0 * pi)) * (3.0 * z * z - 1.0);
    out[5] = std::sqrt(15.0 / (4.0 * pi)) * y * z;
    out[6] = std::sqrt(15.0 / (4.0 * pi)) * x * z;
    out[7] = std::sqrt(15.0 / (4.0 * pi)) * x * y;
    out[8] = std::sqrt(15.0 / (16.0 * pi)) * (x * x - y * y);
}

}  // namespace facerelight::test
