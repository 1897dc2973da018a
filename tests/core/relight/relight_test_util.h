// Helpers shared by the relight tests: small scenes and region statistics on synthetic AOVs.
#pragma once

#include <facerelight/lighting.h>
#include <facerelight/relight.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <string>

namespace facerelight::test {

inline Light directional(float az, float el, float intensity = 1.0f)
{
    Light l;
    l.type = LightType::Directional;
    l.direction = direction_from_azimuth_elevation(az, el);
    l.intensity = intensity;
    return l;
}

inline Light ambient(float level)
{
    Light l;
    l.type = LightType::Sh;
    for (int c = 0; c < 3; ++c) l.sh.at(c, 0) = level / kShK0;
    return l;
}

inline Scene scene_of(std::initializer_list<Light> lights, const std::string& name = "test")
{
    Scene s;
    s.name = name;
    s.lights = lights;
    return s;
}

inline const float* plane(const Image& image, const std::string& name)
{
    const Channel* c = image.find(name);
    EXPECT_NE(c, nullptr) << name;
    return c ? c->data() : nullptr;
}

/// Mean of channel `name` over fully covered face pixels (mask.A = 1) where keep(x, y).
inline double region_mean(const Image& image, const std::string& name,
                          const std::function<bool(int, int)>& keep)
{
    const float* v = plane(image, name);
    const float* m = plane(image, "mask.A");
    double sum = 0.0;
    long n = 0;
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            const std::size_t g = std::size_t(y) * std::size_t(image.width()) + std::size_t(x);
            if (m[g] < 1.0f || !keep(x, y)) continue;
            sum += v[g];
            ++n;
        }
    EXPECT_GT(n, 0) << "empty region";
    return n ? sum / double(n) : 0.0;
}

/// True when every channel of a and b holds the same bits.
inline bool same_pixels(const Image& a, const Image& b, std::string* first_difference = nullptr)
{
    if (a.channels().size() != b.channels().size()) return false;
    for (const Channel& ca : a.channels()) {
        const Channel* cb = b.find(ca.name());
        if (!cb || cb->size() != ca.size()) return false;
        for (std::size_t i = 0; i < ca.size(); ++i)
            if (std::memcmp(ca.data() + i, cb->data() + i, sizeof(float)) != 0) {
                if (first_difference) *first_difference = ca.name() + " at " + std::to_string(i);
                return false;
            }
    }
    return true;
}

}  // namespace facerelight::test
