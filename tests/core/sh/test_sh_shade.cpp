#include <facerelight/sh.h>

#include <gtest/gtest.h>

#include "sh_test_util.h"

using namespace facerelight;

TEST(ShShade, ZeroNormalGivesZeroAndOthersMatchShLightShade)
{
    ShLight light;
    for (int i = 0; i < 27; ++i) light.c[std::size_t(i)] = 0.1f * float((i * 7) % 11) - 0.4f;
    // More pixels than one parallel block, with every 97th pixel outside the face.
    const auto normals = test::random_normals(50000, 3, false);
    const std::size_t n = normals.size();
    std::vector<float> nx(n), ny(n), nz(n), r(n, -7.0f), g(n, -7.0f), b(n, -7.0f);
    for (std::size_t i = 0; i < n; ++i) {
        const bool outside = i % 97 == 0;
        nx[i] = outside ? 0.0f : float(normals[i].x());
        ny[i] = outside ? 0.0f : float(normals[i].y());
        nz[i] = outside ? 0.0f : float(normals[i].z());
    }
    sh_shade(r.data(), g.data(), b.data(), nx.data(), ny.data(), nz.data(), n, light);
    for (std::size_t i = 0; i < n; ++i) {
        if (i % 97 == 0) {
            ASSERT_EQ(r[i], 0.0f);
            ASSERT_EQ(g[i], 0.0f);
            ASSERT_EQ(b[i], 0.0f);
            continue;
        }
        ASSERT_NEAR(r[i], light.shade(0, nx[i], ny[i], nz[i]), 1e-5f);
        ASSERT_NEAR(g[i], light.shade(1, nx[i], ny[i], nz[i]), 1e-5f);
        ASSERT_NEAR(b[i], light.shade(2, nx[i], ny[i], nz[i]), 1e-5f);
    }
}

TEST(ShShade, BasisValuesOfDesignTable)
{
    // One coefficient at a time, at hand-picked normals: B_k(n) from the table of DESIGN §4.
    const float h = std::sqrt(0.5f);
    struct Case {
        int k;
        float x, y, z, expected;
    };
    const Case cases[] = {
        {0, 0, 0, 1, 0.282094792f},   {1, 0, 0, 1, 1.02332671f},  // z
        {2, 0, 1, 0, 1.02332671f},                                // y
        {3, -1, 0, 0, -1.02332671f},                              // x
        {4, 0, 0, 1, 0.495415912f},                               // 0.247707956·(3 − 1)
        {4, 1, 0, 0, -0.247707956f},                              // 0.247707956·(0 − 1)
        {5, 0, h, h, 0.429042765f},                               // 0.858085531·½
        {6, h, 0, -h, -0.429042765f},                             // 0.858085531·(−½)
        {7, h, h, 0, 0.429042765f},                               // 0.858085531·½
        {8, 0, 1, 0, -0.429042765f},                              // 0.429042765·(0 − 1)
    };
    for (const Case& c : cases) {
        ShLight light;
        light.at(1, c.k) = 1.0f;
        EXPECT_NEAR(light.shade(1, c.x, c.y, c.z), c.expected, 1e-6f) << "k=" << c.k;
        EXPECT_EQ(light.shade(0, c.x, c.y, c.z), 0.0f);
    }
}
