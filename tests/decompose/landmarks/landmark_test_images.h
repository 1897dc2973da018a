// Helpers shared by the landmark tests: 8-bit copies of the shared portraits, the model check.
#pragma once

#include <facerelight/image_io.h>
#include <facerelight/landmarks.h>
#include <facerelight/paths.h>

#include "landmarks/resample8.h"
#include "test_data.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace facerelight::test {

/// The file's 8-bit values (sRGB-encoded for these 8-bit files): R,G,B when present, else the
/// first channel as grey. read_image gives 0..1 floats for 8-bit files.
inline Image8 load_image8(const std::string& path)
{
    const Image img = read_image(path);
    const Channel* r = img.find("", "R");
    const Channel* g = img.find("", "G");
    const Channel* b = img.find("", "B");
    const bool rgb = r && g && b;
    const Channel* planes[3] = {rgb ? r : &img.channels()[0], g, b};
    Image8 out;
    out.width = img.width();
    out.height = img.height();
    out.channels = rgb ? 3 : 1;
    out.pixels.resize(img.pixel_count() * std::size_t(out.channels));
    for (std::size_t i = 0; i < img.pixel_count(); ++i)
        for (int c = 0; c < out.channels; ++c) {
            const float v = std::clamp(planes[c]->data()[i], 0.0f, 1.0f);
            out.pixels[i * std::size_t(out.channels) + std::size_t(c)] =
                std::uint8_t(std::lround(v * 255.0f));
        }
    return out;
}

}  // namespace facerelight::test

/// Skips the test when no 68-point model is installed (fails when CI requires the data).
#define FR_REQUIRE_LANDMARK_MODEL()                                                         \
    if (::facerelight::default_landmark_model().empty()) {                                  \
        if (::facerelight::test::shared_required())                                         \
            FAIL() << "the 68-point landmark model is required (libdlib-data)";             \
        GTEST_SKIP() << "skipped: no 68-point landmark model (install libdlib-data or set " \
                        "FACERELIGHT_LANDMARK_MODEL)";                                      \
    }
