// Photometric stereo on a synthetic Lambertian sphere with known normals and albedo.
#include <facerelight/error.h>
#include <facerelight/photometric_stereo.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace facerelight;

namespace {

struct Sphere {
    int size = 80;
    std::vector<Eigen::Vector3f> normal;  // 0 outside
    std::vector<float> albedo;
};

Sphere make_sphere(int size)
{
    Sphere s;
    s.size = size;
    const float r = 0.5f * float(size) - 1.0f;
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const float u = (float(x) - 0.5f * float(size - 1)) / r;
            const float v = -(float(y) - 0.5f * float(size - 1)) / r;
            const float rr = u * u + v * v;
            if (rr < 1.0f) {
                s.normal.emplace_back(u, v, std::sqrt(1.0f - rr));
                s.albedo.push_back(0.35f + 0.3f * (0.5f + 0.5f * std::sin(5.0f * u + 3.0f * v)));
            } else {
                s.normal.emplace_back(0.0f, 0.0f, 0.0f);
                s.albedo.push_back(0.0f);
            }
        }
    return s;
}

std::vector<Eigen::Vector3f> lights()
{
    // Ten lights within ~35° of the camera axis (like Yale subsets 1–3).
    std::vector<Eigen::Vector3f> l;
    const float az[] = {0, 20, -20, 0, 0, 30, -30, 15, -15, 10};
    const float el[] = {0, 0, 0, 20, -20, 10, -10, 25, -25, -5};
    for (int k = 0; k < 10; ++k) {
        const float a = az[k] * float(M_PI) / 180.0f, e = el[k] * float(M_PI) / 180.0f;
        l.emplace_back(std::sin(a) * std::cos(e), std::sin(e), std::cos(a) * std::cos(e));
    }
    return l;
}

}  // namespace

TEST(PhotometricStereo, RecoversNormalsAndAlbedoOfALambertianSphere)
{
    const Sphere s = make_sphere(80);
    const auto L = lights();
    const std::size_t n = s.normal.size();
    std::vector<std::vector<float>> images(L.size(), std::vector<float>(n, 0.0f));
    for (std::size_t k = 0; k < L.size(); ++k)
        for (std::size_t i = 0; i < n; ++i)
            images[k][i] = s.albedo[i] * std::max(0.0f, s.normal[i].dot(L[k]));
    std::vector<const float*> ptrs;
    for (const auto& im : images) ptrs.push_back(im.data());
    std::vector<float> nx(n), ny(n), nz(n), albedo(n), valid(n);
    PhotometricStereoOutputs out;
    out.normal[0] = nx.data();
    out.normal[1] = ny.data();
    out.normal[2] = nz.data();
    out.albedo = albedo.data();
    out.valid = valid.data();
    const PhotometricStereoResult r = photometric_stereo(out, ptrs, L, n);

    std::size_t on_sphere = 0, checked = 0;
    double worst_deg = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (s.albedo[i] == 0.0f) {
            EXPECT_EQ(valid[i], 0.0f);
            EXPECT_EQ(nz[i], 0.0f);
            continue;
        }
        ++on_sphere;
        int lit = 0;
        for (std::size_t k = 0; k < L.size(); ++k)
            lit += (images[k][i] >= 0.03f && images[k][i] <= 0.98f) ? 1 : 0;
        EXPECT_EQ(valid[i] > 0.5f, lit >= 6) << i;
        if (valid[i] < 0.5f) continue;
        ++checked;
        const Eigen::Vector3f e(nx[i], ny[i], nz[i]);
        EXPECT_NEAR(e.norm(), 1.0f, 1e-5f);
        const double deg = std::acos(std::min(1.0f, e.dot(s.normal[i]))) * 180.0 / M_PI;
        worst_deg = std::max(worst_deg, deg);
        EXPECT_NEAR(albedo[i], s.albedo[i], 1e-4f) << i;
    }
    EXPECT_LT(worst_deg, 0.5);
    EXPECT_EQ(r.valid_pixels, checked);
    EXPECT_GT(double(checked), 0.8 * double(on_sphere));
}

TEST(PhotometricStereo, EightBitImagesStayWithinHalfADegreeOnAverage)
{
    const Sphere s = make_sphere(80);
    const auto L = lights();
    const std::size_t n = s.normal.size();
    std::vector<std::vector<float>> images(L.size(), std::vector<float>(n, 0.0f));
    for (std::size_t k = 0; k < L.size(); ++k)
        for (std::size_t i = 0; i < n; ++i)
            images[k][i] =
                std::round(255.0f * s.albedo[i] * std::max(0.0f, s.normal[i].dot(L[k]))) / 255.0f;
    std::vector<const float*> ptrs;
    for (const auto& im : images) ptrs.push_back(im.data());
    std::vector<float> nx(n), ny(n), nz(n);
    PhotometricStereoOutputs out;
    out.normal[0] = nx.data();
    out.normal[1] = ny.data();
    out.normal[2] = nz.data();
    photometric_stereo(out, ptrs, L, n);
    double sum = 0;
    std::size_t m = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (nz[i] == 0.0f) continue;
        sum += std::acos(std::min(1.0f, Eigen::Vector3f(nx[i], ny[i], nz[i]).dot(s.normal[i])));
        ++m;
    }
    EXPECT_LT(sum / double(m) * 180.0 / M_PI, 0.5);
}

TEST(PhotometricStereo, RejectsBadArguments)
{
    std::vector<float> im(4, 0.5f);
    PhotometricStereoOutputs out;
    std::vector<const float*> two = {im.data(), im.data()};
    std::vector<Eigen::Vector3f> d2 = {Eigen::Vector3f::UnitZ(), Eigen::Vector3f::UnitX()};
    EXPECT_THROW(photometric_stereo(out, two, d2, 4), Error);
    std::vector<const float*> three = {im.data(), im.data(), nullptr};
    std::vector<Eigen::Vector3f> d3 = {Eigen::Vector3f::UnitZ(), Eigen::Vector3f::UnitX(),
                                       Eigen::Vector3f::UnitY()};
    EXPECT_THROW(photometric_stereo(out, three, d3, 4), Error);
    three[2] = im.data();
    EXPECT_THROW(photometric_stereo(out, three, d2, 4), Error);
}
