// Radiance SH L_lm ↔ the Lambertian basis of DESIGN §4 — the one place this conversion lives.
//
// The irradiance of a radiance field L = Σ L_lm Y_lm is E(n) = Σ A_l L_lm Y_lm(n) (Ramamoorthi &
// Hanrahan 2001) with A_0 = π, A_1 = 2π/3, A_2 = π/4. Our shading is E/π; our B_0 = Y_00 and
// B_lm = A_l Y_lm for l ≥ 1, so E/π = L_00·B_0 + Σ_{l≥1} (L_lm/π)·B_lm.
#include "sh/sh_real.h"

#include <facerelight/sh.h>

namespace facerelight {

ShLight sh_from_radiance(const std::array<float, 27>& radiance)
{
    ShLight out;
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 9; ++k) {
            const double v = radiance[std::size_t(c * 9 + k)];
            out.at(c, k) = float(k == 0 ? v : v / sh_detail::kPi);
        }
    return out;
}

std::array<float, 27> sh_to_radiance(const ShLight& light)
{
    std::array<float, 27> out{};
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 9; ++k) {
            const double v = light.at(c, k);
            out[std::size_t(c * 9 + k)] = float(k == 0 ? v : v * sh_detail::kPi);
        }
    return out;
}

}  // namespace facerelight
