#include <facerelight/error.h>
#include <facerelight/sh.h>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <random>

#include "sh_test_util.h"

using namespace facerelight;

namespace {

std::vector<Eigen::Matrix3f> random_rotations(int count, unsigned seed)
{
    std::mt19937 rng(seed);
    std::normal_distribution<double> g(0.0, 1.0);
    std::vector<Eigen::Matrix3f> out;
    for (int i = 0; i < count; ++i) {
        Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
        q.normalize();
        out.push_back(q.toRotationMatrix().cast<float>());
    }
    return out;
}

ShLight random_light(unsigned seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    ShLight l;
    for (auto& v : l.c) v = u(rng);
    return l;
}

void expect_near(const ShLight& a, const ShLight& b, float tol)
{
    for (std::size_t i = 0; i < 27; ++i) EXPECT_NEAR(a.c[i], b.c[i], tol) << "coefficient " << i;
}

}  // namespace

TEST(ShRotate, RoundTripWithTranspose)
{
    unsigned seed = 1;
    for (const auto& r : random_rotations(20, 7)) {
        const ShLight l = random_light(seed++);
        expect_near(sh_rotate(sh_rotate(l, r), r.transpose()), l, 1e-5f);
    }
}

TEST(ShRotate, DirectionalLightFollowsItsDirection)
{
    const auto dirs = test::random_normals(20, 9, false);
    const Eigen::Vector3f rgb(0.9f, 0.6f, 0.3f);
    std::size_t i = 0;
    for (const auto& r : random_rotations(20, 8)) {
        const Eigen::Vector3f d = dirs[i++].cast<float>();
        expect_near(sh_rotate(sh_directional(d, rgb, 1.7f), r), sh_directional(r * d, rgb, 1.7f),
                    2e-6f);
    }
}

TEST(ShRotate, MirrorIsExactToo)
{
    // An improper orthonormal matrix (mirror x) maps a light at d to one at M·d.
    const Eigen::Matrix3f mirror = Eigen::Vector3f(-1, 1, 1).asDiagonal();
    for (const auto& d : test::random_normals(5, 14, false))
        expect_near(sh_rotate(sh_directional(d.cast<float>()), mirror),
                    sh_directional(mirror * d.cast<float>()), 2e-6f);
}

TEST(ShRotate, ShadingOfTheRotatedLightIsTheOriginalAtTheRotatedBackNormal)
{
    // s'(n) = s(Rᵀn) for an arbitrary light (every band-2 term, not only directional ones).
    const ShLight l = random_light(99);
    for (const auto& r : random_rotations(5, 10)) {
        const ShLight lr = sh_rotate(l, r);
        for (const auto& n : test::random_normals(100, 12, false)) {
            const Eigen::Vector3f nf = n.cast<float>(), back = r.transpose() * nf;
            for (int c = 0; c < 3; ++c)
                ASSERT_NEAR(lr.shade(c, nf.x(), nf.y(), nf.z()),
                            l.shade(c, back.x(), back.y(), back.z()), 1e-5f);
        }
    }
}

TEST(ShRotate, CompositionAndIdentity)
{
    const ShLight l = random_light(5);
    const auto rs = random_rotations(2, 13);
    expect_near(sh_rotate(sh_rotate(l, rs[0]), rs[1]), sh_rotate(l, rs[1] * rs[0]), 1e-5f);
    expect_near(sh_rotate(l, Eigen::Matrix3f::Identity()), l, 1e-7f);
}

TEST(ShRotate, ViewAxisIsCounterClockwiseAsSeen)
{
    const Eigen::Vector3f x(1, 0, 0), y(0, 1, 0);
    // A light at the image right moves to the top for +90°, to the left for 180°.
    expect_near(sh_rotate_view_axis(sh_directional(x), 90.0f), sh_directional(y), 1e-6f);
    expect_near(sh_rotate_view_axis(sh_directional(x), 180.0f), sh_directional(-x), 1e-6f);
    expect_near(sh_rotate_view_axis(sh_directional(x), -90.0f), sh_directional(-y), 1e-6f);
    // The camera axis is fixed.
    const Eigen::Vector3f z(0, 0, 1);
    expect_near(sh_rotate_view_axis(sh_directional(z), 37.0f), sh_directional(z), 1e-6f);
    // 30° turns azimuth 90 (right) to the direction (cos 30°, sin 30°, 0).
    expect_near(sh_rotate_view_axis(sh_directional(x), 30.0f),
                sh_directional(Eigen::Vector3f(0.8660254f, 0.5f, 0.0f)), 1e-6f);
}

TEST(ShRotate, UpAxisIsRightHanded)
{
    const Eigen::Vector3f x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
    expect_near(sh_rotate_up_axis(sh_directional(z), 90.0f), sh_directional(x), 1e-6f);
    expect_near(sh_rotate_up_axis(sh_directional(x), 90.0f), sh_directional(-z), 1e-6f);
    expect_near(sh_rotate_up_axis(sh_directional(y), 63.0f), sh_directional(y), 1e-6f);
}

TEST(ShRotate, RefusesNonRotations)
{
    Eigen::Matrix3f m = Eigen::Matrix3f::Identity();
    m(0, 0) = 1.1f;
    EXPECT_THROW(sh_rotate(ShLight{}, m), Error);
    m(0, 0) = std::nanf("");
    EXPECT_THROW(sh_rotate(ShLight{}, m), Error);
    EXPECT_THROW(sh_rotate_view_axis(ShLight{}, std::nanf("")), Error);
}
