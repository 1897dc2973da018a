// The standard real spherical harmonics Y_lm of bands 0..2 (orthonormal on the unit sphere, no
// Condon–Shortley phase), in the thesis order of DESIGN §4: (0,0), (1,0), (1,−1), (1,1), (2,0),
// (2,−1), (2,1), (2,−2), (2,2). Our basis is B_0 = Y_00, B_k = A_l·Y_lm for l ≥ 1.
#pragma once

#include <cmath>

namespace facerelight::sh_detail {

inline constexpr double kPi = 3.14159265358979323846;

/// Y_lm at the unit direction (x, y, z), thesis order.
inline void real_sh9(double x, double y, double z, double out[9])
{
    const double c0 = 0.5 * std::sqrt(1.0 / kPi);
    const double c1 = std::sqrt(3.0 / (4.0 * kPi));
    const double c2 = 0.5 * std::sqrt(15.0 / kPi);
    const double c20 = 0.25 * std::sqrt(5.0 / kPi);
    const double c22 = 0.25 * std::sqrt(15.0 / kPi);
    out[0] = c0;
    out[1] = c1 * z;
    out[2] = c1 * y;
    out[3] = c1 * x;
    out[4] = c20 * (3.0 * z * z - 1.0);
    out[5] = c2 * y * z;
    out[6] = c2 * x * z;
    out[7] = c2 * x * y;
    out[8] = c22 * (x * x - y * y);
}

}  // namespace facerelight::sh_detail
