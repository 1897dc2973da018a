// Foreign conventions, each checked against shading worked out by hand from the project's
// published basis definition (see sh_convert.h for the files followed), plus round trips.
#include <facerelight/sh.h>
#include <facerelight/sh_convert.h>

#include <gtest/gtest.h>

#include <cmath>

#include "sh_test_util.h"

using namespace facerelight;

namespace {

struct Probe {
    float x, y, z;   // our camera-frame normal
    float expected;  // shading worked out by hand
};

void expect_shading(const ShLight& light, int channel, const Probe& p, float tol = 5e-6f)
{
    EXPECT_NEAR(light.shade(channel, p.x, p.y, p.z), p.expected, tol)
        << "channel " << channel << " n = (" << p.x << ", " << p.y << ", " << p.z << ")";
}

const float kH = 0.70710678f;  // √½

}  // namespace

// ---- DPR (utils_SH.py SH_basis; frame X_dpr = x, Y_dpr = −z, Z_dpr = y) ----
//
// Constants with att = π·[1, 2/3, 1/4]:
//   d0 = 0.5/√π·π = √π/2 = 0.886227      (k = 0)
//   d1 = √3/(2√π)·2π/3 = √(π/3) = 1.023327 (k = 1, 2, 3: Y, Z, X)
//   d2 = √15/(2√π)·π/4 = 0.858086         (k = 4, 5, 7: YX, YZ, XZ)
//   d3 = √5/(4√π)·π/4 = 0.247708          (k = 6: 3Z² − 1)
//   d4 = √15/(4√π)·π/4 = 0.429043         (k = 8: X² − Y²)
// Light L = [0.9, 0.2, 0.5, −0.3, 0.1, −0.15, 0.25, 0.05, −0.2].
TEST(ShConvertDpr, HandWorkedShading)
{
    const std::array<float, 9> dpr = {0.9f, 0.2f, 0.5f, -0.3f, 0.1f, -0.15f, 0.25f, 0.05f, -0.2f};
    const ShLight light = sh_from_dpr_gray(dpr);
    const Probe probes[] = {
        // front n = (0,0,1): (X,Y,Z) = (0,−1,0):
        //   0.9·d0 + 0.2·d1·(−1) + 0.25·d3·(−1) + (−0.2)·d4·(0 − 1)
        //   = 0.797604 − 0.204665 − 0.061927 + 0.085809 = 0.616821
        {0, 0, 1, 0.616821f},
        // up n = (0,1,0): (X,Y,Z) = (0,0,1):  0.797604 + 0.5·d1 + 0.25·d3·2
        //   = 0.797604 + 0.511663 + 0.123854 = 1.433121
        {0, 1, 0, 1.433121f},
        // right n = (1,0,0): (X,Y,Z) = (1,0,0): 0.797604 − 0.3·d1 − 0.25·d3 − 0.2·d4
        //   = 0.797604 − 0.306998 − 0.061927 − 0.085809 = 0.342870
        {1, 0, 0, 0.342870f},
        // n = (√½,0,√½): (X,Y,Z) = (√½,−√½,0): 0.797604 + 0.2·d1·(−√½) − 0.3·d1·√½
        //   + 0.1·d2·(−½) + 0.25·d3·(−1) + (−0.2)·d4·(½ − ½)
        //   = 0.797604 − 0.144720 − 0.217080 − 0.042904 − 0.061927 = 0.330973
        {kH, 0, kH, 0.330973f},
        // n = (0,0.6,0.8): (X,Y,Z) = (0,−0.8,0.6): 0.797604 + 0.2·d1·(−0.8) + 0.5·d1·0.6
        //   + (−0.15)·d2·(−0.48) + 0.25·d3·(3·0.36 − 1) + (−0.2)·d4·(0 − 0.64)
        //   = 0.797604 − 0.163732 + 0.306998 + 0.061782 + 0.004954 + 0.054917 = 1.062523
        {0, 0.6f, 0.8f, 1.062523f},
    };
    for (const Probe& p : probes)
        for (int c = 0; c < 3; ++c) expect_shading(light, c, p);
    // DPR k = 0 of 1 is our k = 0 of π (their band 0 carries A_0 = π, ours does not).
    EXPECT_NEAR(sh_from_dpr_gray({1, 0, 0, 0, 0, 0, 0, 0, 0}).at(0, 0), 3.14159265f, 1e-6f);
    // DPR's Z is up: its k = 2 is our k = 2 (y); its Y points away from the viewer: its k = 1
    // is minus our k = 1 (z).
    const ShLight up = sh_from_dpr_gray({0, 0, 1, 0, 0, 0, 0, 0, 0});
    EXPECT_NEAR(up.at(0, 2), 1.0f, 1e-6f);
    const ShLight away = sh_from_dpr_gray({0, 1, 0, 0, 0, 0, 0, 0, 0});
    EXPECT_NEAR(away.at(0, 1), -1.0f, 1e-6f);
}

TEST(ShConvertDpr, RgbRowsAndRoundTrip)
{
    std::array<float, 27> rows{};
    rows[0] = 1.0f;   // R: constant √π/2 = 0.886227
    rows[9 + 3] = 1;  // G: X term only, d1·x: at (1,0,0) 1.023327
    const ShLight l = sh_from_dpr(rows);
    expect_shading(l, 0, {0.3f, -0.2f, 0.93f, 0.886227f});
    expect_shading(l, 1, {1, 0, 0, 1.023327f});
    expect_shading(l, 2, {1, 0, 0, 0.0f});
    ShLight any;
    for (std::size_t i = 0; i < 27; ++i) any.c[i] = 0.05f * float(int(i % 9) - 4);
    const std::array<float, 27> back = sh_to_dpr(any);
    const ShLight again = sh_from_dpr(back);
    for (std::size_t i = 0; i < 27; ++i) EXPECT_NEAR(again.c[i], any.c[i], 1e-6f);
}

// ---- SfSNet (normal_harmonics.m; frame X_sfs = −y (down), Y_sfs = x (right), Z_sfs = z) ----
//
// Constants with att = π·[1, 2/3, 1/4]:
//   s0 = π/√(4π) = 0.886227 (k = 0);  s1 = (2π/3)√(3/(4π)) = 1.023327 (k = 1, 2, 3: Z, X, Y)
//   s2 = (π/4)·½√(5/(4π)) = 0.247708 (k = 4: 2Z² − X² − Y²)
//   s3 = (π/4)·3√(5/(12π)) = 0.858086 (k = 5, 6, 8: XZ, YZ, XY)
//   s4 = (π/4)·3√(5/(48π)) = 0.429043 (k = 7: X² − Y²)
// Light L = [0.9, 0.2, 0.5, −0.3, 0.1, −0.15, 0.25, 0.05, −0.2] on all three rows.
TEST(ShConvertSfsnet, HandWorkedShading)
{
    const std::array<float, 9> row = {0.9f, 0.2f, 0.5f, -0.3f, 0.1f, -0.15f, 0.25f, 0.05f, -0.2f};
    std::array<float, 27> rows{};
    for (std::size_t c = 0; c < 3; ++c)
        for (std::size_t k = 0; k < 9; ++k) rows[c * 9 + k] = row[k];
    const ShLight light = sh_from_sfsnet(rows);
    const Probe probes[] = {
        // front n = (0,0,1): (X,Y,Z) = (0,0,1): 0.9·s0 + 0.2·s1 + 0.1·s2·2
        //   = 0.797604 + 0.204665 + 0.049542 = 1.051811
        {0, 0, 1, 1.051811f},
        // up n = (0,1,0): (X,Y,Z) = (−1,0,0): 0.797604 − 0.5·s1 − 0.1·s2 + 0.05·s4
        //   = 0.797604 − 0.511663 − 0.024771 + 0.021452 = 0.282622
        {0, 1, 0, 0.282622f},
        // right n = (1,0,0): (X,Y,Z) = (0,1,0): 0.797604 − 0.3·s1 − 0.1·s2 − 0.05·s4
        //   = 0.797604 − 0.306998 − 0.024771 − 0.021452 = 0.444383
        {1, 0, 0, 0.444383f},
        // n = (0.6,0,0.8): (X,Y,Z) = (0,0.6,0.8): 0.797604 + 0.2·s1·0.8 − 0.3·s1·0.6
        //   + 0.1·s2·0.92 + 0.25·s3·0.48 + 0.05·s4·(−0.36)
        //   = 0.797604 + 0.163732 − 0.184199 + 0.022789 + 0.102970 − 0.007723 = 0.895174
        {0.6f, 0, 0.8f, 0.895174f},
        // n = (0,0.6,0.8): (X,Y,Z) = (−0.6,0,0.8): 0.797604 + 0.163732 − 0.5·s1·0.6
        //   + 0.022789 − 0.15·s3·(−0.48) + 0.05·s4·0.36
        //   = 0.797604 + 0.163732 − 0.306998 + 0.022789 + 0.061782 + 0.007723 = 0.746633
        {0, 0.6f, 0.8f, 0.746633f},
        // n = (0.6,0.8,0): (X,Y,Z) = (−0.8,0.6,0): 0.797604 − 0.5·s1·0.8 − 0.3·s1·0.6
        //   + 0.1·s2·(−1) + 0.05·s4·0.28 − 0.2·s3·(−0.48)
        //   = 0.797604 − 0.409331 − 0.184199 − 0.024771 + 0.006007 + 0.082376 = 0.267687
        {0.6f, 0.8f, 0, 0.267687f},
    };
    for (const Probe& p : probes)
        for (int c = 0; c < 3; ++c) expect_shading(light, c, p);
    // SfSNet k = 0 of 1 is our k = 0 of π; its X points down, so its k = 2 is minus our y term.
    std::array<float, 27> dc{};
    dc[0] = 1;
    EXPECT_NEAR(sh_from_sfsnet(dc).at(0, 0), 3.14159265f, 1e-6f);
    std::array<float, 27> down{};
    down[2] = 1;
    EXPECT_NEAR(sh_from_sfsnet(down).at(0, 2), -1.0f, 1e-6f);
}

TEST(ShConvertSfsnet, RoundTrip)
{
    ShLight any;
    for (std::size_t i = 0; i < 27; ++i) any.c[i] = 0.05f * float(int(i % 9) - 4) + 0.01f * i;
    const ShLight again = sh_from_sfsnet(sh_to_sfsnet(any));
    for (std::size_t i = 0; i < 27; ++i) EXPECT_NEAR(again.c[i], any.c[i], 1e-6f);
}

// ---- Deep3DFaceRecon (models/bfm.py; frame = ours) ----
//
// a·c: e0 = π/√(4π) = √π/2 = 0.886227; e1 = (2π/√3)(√3/√(4π)) = √π = 1.772454;
//      e2 = (2π/√8)(3√5/√(12π)) = 2.427032; e2/(2√3) = 0.700624; e2/2 = 1.213516.
// Y = [e0, −e1·y, e1·z, −e1·x, e2·xy, −e2·yz, 0.700624·(3z²−1), −e2·xz, 1.213516·(x²−y²)].
// Network gamma, R row = [0.2, 0.1, −0.3, 0.25, 0, 0.1, 0.2, 0, −0.1]; + init_lit 0.8 on k = 0
// gives the effective row [1.0, 0.1, −0.3, 0.25, 0, 0.1, 0.2, 0, −0.1].
// G row = 0 (effective [0.8, 0...]): 0.8·e0 = 0.708982 everywhere.
// B row = [−0.8, 0, 0, 0.5, 0...] (effective [0, 0, 0, 0.5, ...]): −0.5·e1·x = −0.886227·x,
// i.e. light from the image LEFT (Condon–Shortley sign).
TEST(ShConvertDeep3d, HandWorkedShading)
{
    std::array<float, 27> gamma = {0.2f, 0.1f, -0.3f, 0.25f, 0, 0.1f, 0.2f, 0, -0.1f};
    gamma[18] = -0.8f;
    gamma[21] = 0.5f;
    const ShLight light = sh_from_deep3d(gamma, Deep3dGamma::NetworkOutput);
    const Probe red[] = {
        // (0,0,1): 1.0·e0 − 0.3·e1 + 0.2·0.700624·2 = 0.886227 − 0.531736 + 0.280250 = 0.634741
        {0, 0, 1, 0.634741f},
        // (0,1,0): e0 − 0.1·e1 + 0.2·0.700624·(−1) − 0.1·1.213516·(−1)
        //   = 0.886227 − 0.177245 − 0.140125 + 0.121352 = 0.690209
        {0, 1, 0, 0.690209f},
        // (1,0,0): e0 − 0.25·e1 − 0.140125 − 0.121352 = 0.886227 − 0.443113 − 0.261477 = 0.181637
        {1, 0, 0, 0.181637f},
        // (√½,0,√½): e0 − 0.3·e1·√½ − 0.25·e1·√½ + 0.2·0.700624·½ − 0.1·1.213516·½
        //   = 0.886227 − 0.375994 − 0.313329 + 0.070062 − 0.060676 = 0.206290
        {kH, 0, kH, 0.206290f},
        // (0,0.6,0.8): e0 − 0.1·e1·0.6 − 0.3·e1·0.8 + 0.1·(−e2·0.48) + 0.2·0.700624·0.92
        //   − 0.1·1.213516·(−0.36) = 0.886227 − 0.106347 − 0.425389 − 0.116498 + 0.128915
        //   + 0.043687 = 0.410595
        {0, 0.6f, 0.8f, 0.410595f},
    };
    for (const Probe& p : red) expect_shading(light, 0, p);
    expect_shading(light, 1, {0.2f, 0.3f, 0.9327379f, 0.708982f});
    expect_shading(light, 2, {1, 0, 0, -0.886227f});
    expect_shading(light, 2, {-kH, 0, kH, 0.626657f});  // 0.886227·√½
    // Effective coefficients are the network's plus 0.8 on k = 0.
    std::array<float, 27> effective = gamma;
    for (int c = 0; c < 3; ++c) effective[std::size_t(c * 9)] += 0.8f;
    const ShLight same = sh_from_deep3d(effective, Deep3dGamma::Effective);
    for (std::size_t i = 0; i < 27; ++i) EXPECT_NEAR(same.c[i], light.c[i], 1e-6f);
    // Deep3D's default light alone: 0.8·e0 / Y_00 = 0.8·π of our k = 0.
    EXPECT_NEAR(sh_from_deep3d({}, Deep3dGamma::NetworkOutput).at(0, 0), 2.5132741f, 1e-6f);
}

TEST(ShConvertDeep3d, RoundTrip)
{
    ShLight any;
    for (std::size_t i = 0; i < 27; ++i) any.c[i] = 0.07f * float(int(i % 7) - 3);
    for (Deep3dGamma kind : {Deep3dGamma::Effective, Deep3dGamma::NetworkOutput}) {
        const ShLight again = sh_from_deep3d(sh_to_deep3d(any, kind), kind);
        for (std::size_t i = 0; i < 27; ++i) EXPECT_NEAR(again.c[i], any.c[i], 1e-6f);
    }
    // Our constant shading 1 (k = 0 of 1/Y_00) is Deep3D's effective k = 0 of 1/e0 = 1.128379.
    ShLight one;
    for (int c = 0; c < 3; ++c) one.at(c, 0) = 1.0f / 0.282094792f;
    const std::array<float, 27> g = sh_to_deep3d(one, Deep3dGamma::Effective);
    EXPECT_NEAR(g[0], 1.128379f, 1e-6f);
    EXPECT_NEAR(sh_to_deep3d(one, Deep3dGamma::NetworkOutput)[9], 1.128379f - 0.8f, 1e-6f);
}

// ---- Order 1 ----
TEST(ShConvertOrder1, HandWorkedShadingAndTruncation)
{
    // R = [1, 0.5, 0, 0]: at (0,0,1) 0.282095 + 0.5·1.023327 = 0.793758.
    // G = [0, 0, 0, −1]: at (1,0,0) −1.023327.  B = [2, 0, 0.25, 0]: at (0,−1,0)
    // 2·0.282095 − 0.25·1.023327 = 0.308358.
    const std::array<float, 12> o1 = {1, 0.5f, 0, 0, 0, 0, 0, -1, 2, 0, 0.25f, 0};
    const ShLight l = sh_from_order1(o1);
    expect_shading(l, 0, {0, 0, 1, 0.793758f});
    expect_shading(l, 1, {1, 0, 0, -1.023327f});
    expect_shading(l, 2, {0, -1, 0, 0.308358f});
    for (int c = 0; c < 3; ++c)
        for (int k = 4; k < 9; ++k) EXPECT_EQ(l.at(c, k), 0.0f);
    EXPECT_EQ(sh_to_order1(l), o1);
    // To order 1 keeps k = 0..3 and agrees with sh_truncate_order1.
    const ShLight d = sh_directional(Eigen::Vector3f(0.2f, 0.5f, 0.8f));
    EXPECT_EQ(sh_from_order1(sh_to_order1(d)), sh_truncate_order1(d));
}
