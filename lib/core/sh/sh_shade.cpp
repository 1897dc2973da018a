// Per-pixel SH shading of a planar normal map.
#include <facerelight/parallel.h>
#include <facerelight/sh.h>

#include <cstdint>
#include <cstring>

namespace facerelight {
namespace {

std::uint32_t as_bits(float v)
{
    std::uint32_t u;
    std::memcpy(&u, &v, sizeof u);
    return u;
}

float from_bits(std::uint32_t u)
{
    float v;
    std::memcpy(&v, &u, sizeof v);
    return v;
}

/// B(n)·L of one pixel per channel, and its inside mask: all ones unless n is (0, 0, 0) (either
/// sign of zero), an integer mask rather than a float compare, which the compiler may not turn
/// into a select (it could trap).
__attribute__((always_inline)) inline std::uint32_t shade_pixel(float x, float y, float z,
                                                                const float* __restrict L,
                                                                float s[3])
{
    float basis[9];
    sh_basis(x, y, z, basis);
    s[0] = s[1] = s[2] = 0.0f;
    for (int k = 0; k < 9; ++k) {
        s[0] += basis[k] * L[k];
        s[1] += basis[k] * L[9 + k];
        s[2] += basis[k] * L[18 + k];
    }
    return ((as_bits(x) | as_bits(y) | as_bits(z)) & 0x7fffffffu) ? 0xffffffffu : 0u;
}

/// Pixels [0, n) of one span. Branch-free, so the compiler vectorises it; every pixel sees the
/// same operations in the same order as sh_basis followed by the row dot products, so the
/// results do not depend on how the pixels are blocked. Outside the face, Overwrite writes +0
/// and Accumulate keeps what is there; the two loops are separate so that each stays a plain
/// vectorisable loop.
// An AVX2 clone where the CPU has it (Debian builds for plain x86-64); AVX2 has no FMA, so both
// clones compute the same roundings.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void shade_block(float* __restrict r, float* __restrict g, float* __restrict b,
                 const float* __restrict nx, const float* __restrict ny, const float* __restrict nz,
                 std::int64_t n, const float* __restrict L, bool accumulate)
{
    float* const dst[3] = {r, g, b};
    if (accumulate) {
        for (std::int64_t i = 0; i < n; ++i) {
            float s[3];
            const std::uint32_t keep = shade_pixel(nx[i], ny[i], nz[i], L, s);
            for (int c = 0; c < 3; ++c) {
                const float sum = dst[c][i] + s[c];
                dst[c][i] = from_bits((as_bits(sum) & keep) | (as_bits(dst[c][i]) & ~keep));
            }
        }
        return;
    }
    for (std::int64_t i = 0; i < n; ++i) {
        float s[3];
        const std::uint32_t keep = shade_pixel(nx[i], ny[i], nz[i], L, s);
        for (int c = 0; c < 3; ++c) dst[c][i] = from_bits(as_bits(s[c]) & keep);
    }
}

}  // namespace

void sh_shade_span(float* dst_r, float* dst_g, float* dst_b, const float* nx, const float* ny,
                   const float* nz, std::size_t count, const ShLight& light, ShadeMode mode)
{
    shade_block(dst_r, dst_g, dst_b, nx, ny, nz, std::int64_t(count), light.c.data(),
                mode == ShadeMode::Accumulate);
}

void sh_shade(float* dst_r, float* dst_g, float* dst_b, const float* nx, const float* ny,
              const float* nz, std::size_t count, const ShLight& light)
{
    const ShLight L = light;
    parallel_for(0, std::int64_t(count), 16384, [&](std::int64_t b, std::int64_t e) {
        shade_block(dst_r + b, dst_g + b, dst_b + b, nx + b, ny + b, nz + b, e - b, L.c.data(),
                    false);
    });
}

}  // namespace facerelight
