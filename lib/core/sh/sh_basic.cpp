// The small SH operations: colour transform of the rows, order truncation, light directions.
#include <facerelight/sh.h>

#include <cmath>

namespace facerelight {

ShLight sh_color_transform(const ShLight& light, const Eigen::Matrix3f& matrix)
{
    ShLight out;
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 9; ++k)
            out.at(c, k) = matrix(c, 0) * light.at(0, k) + matrix(c, 1) * light.at(1, k) +
                           matrix(c, 2) * light.at(2, k);
    return out;
}

ShLight sh_truncate_order1(const ShLight& light)
{
    ShLight out = light;
    for (int c = 0; c < 3; ++c)
        for (int k = 4; k < 9; ++k) out.at(c, k) = 0.0f;
    return out;
}

Eigen::Vector3f direction_from_azimuth_elevation(float azimuth_deg, float elevation_deg)
{
    const double a = double(azimuth_deg) * M_PI / 180.0, e = double(elevation_deg) * M_PI / 180.0;
    return Eigen::Vector3f(float(std::sin(a) * std::cos(e)), float(std::sin(e)),
                           float(std::cos(a) * std::cos(e)));
}

}  // namespace facerelight
