// Helpers shared by the colour tests: a scoped $OCIO and the shipped config.
#pragma once

#include <facerelight/color.h>
#include <facerelight/paths.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>

namespace facerelight::test {

/// Sets (or unsets, for nullopt) $OCIO for the lifetime of the object, then restores it.
class ScopedOcioEnv {
public:
    explicit ScopedOcioEnv(const std::optional<std::string>& value)
    {
        if (const char* old = std::getenv("OCIO")) m_old = old;
        if (value)
            ::setenv("OCIO", value->c_str(), 1);
        else
            ::unsetenv("OCIO");
    }
    ~ScopedOcioEnv()
    {
        if (m_old)
            ::setenv("OCIO", m_old->c_str(), 1);
        else
            ::unsetenv("OCIO");
    }
    ScopedOcioEnv(const ScopedOcioEnv&) = delete;
    ScopedOcioEnv& operator=(const ScopedOcioEnv&) = delete;

private:
    std::optional<std::string> m_old;
};

/// The shipped config, whatever $OCIO says.
inline ColorConfig shipped_config()
{
    return ColorConfig::from_file(shipped_ocio_config());
}

/// sRGB piecewise decoding and encoding (IEC 61966-2-1), in double.
inline double srgb_to_linear(double v)
{
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}
inline double linear_to_srgb(double v)
{
    return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

}  // namespace facerelight::test
