// Order-1 lighting (4 coefficients per channel) ↔ our 27 floats.
#include <facerelight/sh_convert.h>

namespace facerelight {

std::array<float, 12> sh_to_order1(const ShLight& light)
{
    std::array<float, 12> out{};
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 4; ++k) out[std::size_t(c * 4 + k)] = light.at(c, k);
    return out;
}

ShLight sh_from_order1(const std::array<float, 12>& order1)
{
    ShLight out;
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 4; ++k) out.at(c, k) = order1[std::size_t(c * 4 + k)];
    return out;
}

}  // namespace facerelight
