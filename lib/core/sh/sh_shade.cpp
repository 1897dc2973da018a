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

/// Pixels [0, n) of one span. Branch-free (the outside test is a bit mask), so the compiler
/// vectorises it; every pixel sees the same operations in the same order as sh_basis followed
/// by the row dot products, so the results do not depend on how the pixels are blocked.
// An AVX2 clone where the CPU has it (Debian builds for plain x86-64); AVX2 has no FMA, so both
// clones compute the same roundings.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void shade_block(float* __restrict r, float* __restrict g, float* __restrict b,
                 const float* __restrict nx, const float* __restrict ny, const float* __restrict nz,
                 std::int64_t n, const float* __restrict L, bool accumulate)
{
    // (0, 0, 0) (either sign of zero) is outside: an integer mask rather than a float compare,
    // which the compiler may not turn into a select (it could trap). Outside, Overwrite writes
    // +0 and Accumulate keeps what is there. The two loops are separate so that each stays a
    // plain vectorisable loop.
    if (accumulate) {
        for (std::int64_t i = 0; i < n; ++i) {
            const float x = nx[i], y = ny[i], z = nz[i];
            float basis[9];
            sh_basis(x, y, z, basis);
            float s0 = 0.0f, s1 = 0.0f, s2 = 0.0f;
            for (int k = 0; k < 9; ++k) {
                s0 += basis[k] * L[k];
                s1 += basis[k] * L[9 + k];
                s2 += basis[k] * L[18 + k];
            }
            const std::uint32_t bits = (as_bits(x) | as_bits(y) | as_bits(z)) & 0x7fffffffu;
            const std::uint32_t keep = bits ? 0xffffffffu : 0u;
            const float r1 = r[i] + s0, g1 = g[i] + s1, b1 = b[i] + s2;
            r[i] = from_bits((as_bits(r1) & keep) | (as_bits(r[i]) & ~keep));
            g[i] = from_bits((as_bits(g1) & keep) | (as_bits(g[i]) & ~keep));
            b[i] = from_bits((as_bits(b1) & keep) | (as_bits(b[i]) & ~keep));
        }
        return;
    }
    for (std::int64_t i = 0; i < n; ++i) {
        const float x = nx[i], y = ny[i], z = nz[i];
        float basis[9];
        sh_basis(x, y, z, basis);
        float s0 = 0.0f, s1 = 0.0f, s2 = 0.0f;
        for (int k = 0; k < 9; ++k) {
            s0 += basis[k] * L[k];
            s1 += basis[k] * L[9 + k];
            s2 += basis[k] * L[18 + k];
        }
        const std::uint32_t bits = (as_bits(x) | as_bits(y) | as_bits(z)) & 0x7fffffffu;
        const std::uint32_t keep = bits ? 0xffffffffu : 0u;
        r[i] = from_bits(as_bits(s0) & keep);
        g[i] = from_bits(as_bits(s1) & keep);
        b[i] = from_bits(as_bits(s2) & keep);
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
