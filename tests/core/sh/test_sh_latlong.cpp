// Lat-long projection: the constant environment, and bright spots placed with OpenEXR's own
// LatLongMap functions (so the orientation convention is checked against OpenEXR, not against
// this project's reading of it).
#include <facerelight/error.h>
#include <facerelight/parallel.h>
#include <facerelight/sh.h>

#include <ImfEnvmap.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <cmath>
#include <vector>

#include "sh_test_util.h"

using namespace facerelight;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Map {
    int w, h;
    std::vector<float> r, g, b;
    Map(int width, int height, float v = 0.0f)
        : w(width),
          h(height),
          r(std::size_t(w * h), v),
          g(std::size_t(w * h), v),
          b(std::size_t(w * h), v)
    {
    }
    ShLight project(float rotate_deg = 0.0f) const
    {
        return sh_project_latlong(r.data(), g.data(), b.data(), w, h, rotate_deg);
    }
};

Imath::Box2i window(const Map& m)
{
    return Imath::Box2i({0, 0}, {m.w - 1, m.h - 1});
}

struct Spot {
    Eigen::Vector3d direction;  // exact direction of the spot's centre pixel (OpenEXR)
    double power;  // Σ radiance · solid angle, solid angle ≈ cos(lat)·Δlat·Δlon
};

// Paints a 3×3 block of radiance `value`·rgb centred on the pixel OpenEXR maps `towards` to.
Spot paint_spot(Map& m, const Eigen::Vector3d& towards, float value, const Eigen::Vector3f& rgb)
{
    const Imath::Box2i dw = window(m);
    const Imath::V2f p = Imf::LatLongMap::pixelPosition(
        dw, Imath::V3f(float(towards.x()), float(towards.y()), float(towards.z())));
    const int pu = int(std::lround(p.x)), pv = int(std::lround(p.y));
    EXPECT_TRUE(pu >= 1 && pu <= m.w - 2 && pv >= 1 && pv <= m.h - 2);
    const Imath::V3f d = Imf::LatLongMap::direction(dw, Imath::V2f(float(pu), float(pv)));
    const double dlat = kPi / (m.h - 1), dlon = 2 * kPi / (m.w - 1);
    double power = 0;
    for (int v = pv - 1; v <= pv + 1; ++v)
        for (int u = pu - 1; u <= pu + 1; ++u) {
            const std::size_t i = std::size_t(v * m.w + u);
            m.r[i] = value * rgb[0];
            m.g[i] = value * rgb[1];
            m.b[i] = value * rgb[2];
            const float lat = Imf::LatLongMap::latLong(dw, Imath::V2f(float(u), float(v))).x;
            power += value * std::cos(double(lat)) * dlat * dlon;
        }
    return {Eigen::Vector3d(d.x, d.y, d.z).normalized(), power};
}

// Max over many normals and channels of |shading(a) − shading(b)|.
double max_shading_difference(const ShLight& a, const ShLight& b)
{
    double worst = 0;
    for (const auto& n : test::random_normals(2000, 11, false))
        for (int c = 0; c < 3; ++c)
            worst = std::max(
                worst, double(std::abs(a.shade(c, float(n.x()), float(n.y()), float(n.z())) -
                                       b.shade(c, float(n.x()), float(n.y()), float(n.z())))));
    return worst;
}

}  // namespace

TEST(ShLatLong, ConstantWhiteEnvironmentShadesOne)
{
    const Map m(512, 256, 1.0f);
    const ShLight light = m.project();
    const std::array<float, 27> radiance = sh_to_radiance(light);
    for (int c = 0; c < 3; ++c) {
        // ∫ 1·Y_00 dω = 4π · 1/(2√π) = 2√π.
        EXPECT_NEAR(radiance[std::size_t(c * 9)], 2.0 * std::sqrt(kPi), 1e-5);
        for (int k = 1; k < 9; ++k) EXPECT_NEAR(light.at(c, k), 0.0f, 2e-4f) << c << "," << k;
    }
    for (const auto& n : test::random_normals(1000, 5, false))
        for (int c = 0; c < 3; ++c)
            ASSERT_NEAR(light.shade(c, float(n.x()), float(n.y()), float(n.z())), 1.0f, 1e-3f);
}

TEST(ShLatLong, RadianceConversionOfConstantWhite)
{
    std::array<float, 27> radiance{};
    for (int c = 0; c < 3; ++c) radiance[std::size_t(c * 9)] = float(2.0 * std::sqrt(kPi));
    const ShLight light = sh_from_radiance(radiance);
    for (const auto& n : test::random_normals(500, 6, false))
        for (int c = 0; c < 3; ++c)
            ASSERT_NEAR(light.shade(c, float(n.x()), float(n.y()), float(n.z())), 1.0f, 1e-6f);
    // Bands 1 and 2 are divided by π, band 0 is not.
    radiance[1] = float(kPi);
    radiance[8] = float(2 * kPi);
    const ShLight l2 = sh_from_radiance(radiance);
    EXPECT_FLOAT_EQ(l2.at(0, 0), float(2.0 * std::sqrt(kPi)));
    EXPECT_FLOAT_EQ(l2.at(0, 1), 1.0f);
    EXPECT_FLOAT_EQ(l2.at(0, 8), 2.0f);
    EXPECT_EQ(sh_to_radiance(l2), radiance);
}

TEST(ShLatLong, SmallSpotEqualsDirectionalLight)
{
    const Eigen::Vector3f rgb(1.0f, 0.5f, 0.25f);
    // (azimuth, elevation) in degrees, DESIGN §4: right-up-front, back-left-down, +x, near +y.
    const float dirs[][2] = {{30, 20}, {-120, -40}, {90, 0}, {10, 80}, {0, 0}};
    for (const auto& ae : dirs) {
        Map m(1024, 512);
        const Eigen::Vector3d towards =
            direction_from_azimuth_elevation(ae[0], ae[1]).cast<double>();
        const Spot spot = paint_spot(m, towards, 1000.0f, rgb);
        // The spot is within a pixel of the asked direction.
        EXPECT_GT(spot.direction.dot(towards), std::cos(0.01));
        // A source of power P (radiance × solid angle) shades like a directional light of
        // intensity P/π (irradiance P·max(0, n·l), shading = irradiance / π).
        const ShLight expected =
            sh_directional(spot.direction.cast<float>(), rgb, float(spot.power / kPi));
        const double k = spot.power / kPi;
        EXPECT_LT(max_shading_difference(m.project(), expected), 2e-3 * k)
            << "azimuth " << ae[0] << " elevation " << ae[1];
    }
}

TEST(ShLatLong, RotationTurnsTheMapAboutUp)
{
    const Eigen::Vector3f white(1, 1, 1);
    const Eigen::Matrix3d ry90 =
        Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
    // A light in front (+z) moves to the image right (+x) for +90°.
    EXPECT_NEAR((ry90 * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-12);
    for (const auto& ae : {std::array<float, 2>{0, 0}, std::array<float, 2>{30, 20},
                           std::array<float, 2>{-70, -35}}) {
        Map m(1024, 512);
        const Spot spot = paint_spot(
            m, direction_from_azimuth_elevation(ae[0], ae[1]).cast<double>(), 500.0f, white);
        const double k = spot.power / kPi;
        const ShLight expected =
            sh_directional((ry90 * spot.direction).cast<float>(), white, float(k));
        const ShLight rotated = m.project(90.0f);
        EXPECT_LT(max_shading_difference(rotated, expected), 2e-3 * k);
        // The same as rotating the projected coefficients.
        EXPECT_LT(max_shading_difference(rotated, sh_rotate_up_axis(m.project(), 90.0f)), 1e-4 * k);
    }
}

TEST(ShLatLong, TopRowIsUpAndCentreColumnIsFront)
{
    // A bright top row is light from +y (k = 2 > 0); the centre column is light from +z.
    Map top(64, 32);
    for (int u = 0; u < top.w; ++u) top.r[std::size_t(u)] = 100.0f;
    const ShLight t = top.project();
    EXPECT_GT(t.at(0, 2), 0.0f);
    EXPECT_NEAR(t.at(0, 1), 0.0f, 1e-6f * t.at(0, 2) + 1e-7f);
    EXPECT_NEAR(t.at(0, 3), 0.0f, 1e-6f * t.at(0, 2) + 1e-7f);

    Map front(65, 33);
    for (int v = 0; v < front.h; ++v) front.g[std::size_t(v * front.w + 32)] = 100.0f;
    const ShLight f = front.project();
    EXPECT_GT(f.at(1, 1), 0.0f);
    EXPECT_NEAR(f.at(1, 3), 0.0f, 1e-5f * f.at(1, 1));
    // And the column at a quarter of the width is +x (image right).
    Map right(65, 33);
    for (int v = 0; v < right.h; ++v) right.b[std::size_t(v * right.w + 16)] = 100.0f;
    const ShLight x = right.project();
    EXPECT_GT(x.at(2, 3), 0.0f);
    EXPECT_NEAR(x.at(2, 1), 0.0f, 1e-5f * x.at(2, 3));
}

TEST(ShLatLong, IdenticalAcrossThreadCounts)
{
    Map m(256, 128);
    for (std::size_t i = 0; i < m.r.size(); ++i) {
        m.r[i] = float((i * 37) % 101) * 0.1f;
        m.g[i] = float((i * 53) % 89) * 0.2f;
        m.b[i] = float((i * 11) % 7);
    }
    set_thread_count(1);
    const ShLight one = m.project(33.0f);
    set_thread_count(2);
    const ShLight two = m.project(33.0f);
    set_thread_count(3);
    const ShLight three = m.project(33.0f);
    set_thread_count(0);
    EXPECT_EQ(one, two);
    EXPECT_EQ(one, three);
}

TEST(ShLatLong, RefusesBadInput)
{
    Map m(8, 4);
    EXPECT_THROW(sh_project_latlong(nullptr, m.g.data(), m.b.data(), 8, 4), Error);
    EXPECT_THROW(sh_project_latlong(m.r.data(), m.g.data(), m.b.data(), 1, 4), Error);
    m.g[5] = std::nanf("");
    EXPECT_THROW(m.project(), Error);
}
