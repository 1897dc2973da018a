// Per-pixel SH shading of a planar normal map.
#include <facerelight/parallel.h>
#include <facerelight/sh.h>

namespace facerelight {

void sh_shade(float* dst_r, float* dst_g, float* dst_b, const float* nx, const float* ny,
              const float* nz, std::size_t count, const ShLight& light)
{
    const ShLight L = light;
    parallel_for(0, std::int64_t(count), 16384, [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t i = b; i < e; ++i) {
            const float x = nx[i], y = ny[i], z = nz[i];
            if (x == 0.0f && y == 0.0f && z == 0.0f) {
                dst_r[i] = dst_g[i] = dst_b[i] = 0.0f;
                continue;
            }
            float basis[9];
            sh_basis(x, y, z, basis);
            float s[3] = {0.0f, 0.0f, 0.0f};
            for (int c = 0; c < 3; ++c) {
                const float* row = L.row(c);
                for (int k = 0; k < 9; ++k) s[c] += basis[k] * row[k];
            }
            dst_r[i] = s[0];
            dst_g[i] = s[1];
            dst_b[i] = s[2];
        }
    });
}

}  // namespace facerelight
