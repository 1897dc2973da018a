// An 8-bit sRGB-encoded interleaved copy of R,G,B for the landmark detector (DESIGN §3).
//
// The conversion goes through the config's sRGB texture space when it has one; a config without
// one (a studio config with other names) gets the working space encoded with the analytic sRGB
// curve (IEC 61966-2-1), which is what a detector trained on web photographs expects.
#include "color/color_impl.h"

#include <facerelight/error.h>
#include <facerelight/parallel.h>

#include <algorithm>
#include <cmath>

namespace facerelight {
namespace {

float srgb_encode(float v)
{
    return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

std::uint8_t quantise(float v)
{
    v = std::min(1.0f, std::max(0.0f, v));  // NaN becomes 0
    // lround(x) for x in [0, 255] without the library call: x − trunc(x) is exact there.
    const float x = v * 255.0f;
    const int r = int(x);
    return std::uint8_t(r + (x - float(r) >= 0.5f ? 1 : 0));
}

}  // namespace

std::vector<std::uint8_t> to_srgb8(const Image& image, const ColorConfig& config,
                                   const std::string& from)
{
    const std::string f = config.canonical_name(from);
    std::string target;
    bool analytic = false;
    try {
        target = config.srgb_texture_space();
    } catch (const Error&) {
        target = config.working_space();
        analytic = true;
    }
    if (config.is_data(f)) analytic = false;
    // Data (Raw) is shown as it is; OCIO's processor for it is the identity anyway.
    const auto prepared =
        color_detail::prepare(config.impl().config->getProcessor(f.c_str(), target.c_str()));

    // Read-only source planes; the conversion runs on band-sized copies.
    const Channel* rc = nullptr;
    const Channel* gc = nullptr;
    const Channel* bc = nullptr;
    for (const char* n : {"R", "r", "red"})
        if (!rc) rc = image.find(n);
    for (const char* n : {"G", "g", "green"})
        if (!gc) gc = image.find(n);
    for (const char* n : {"B", "b", "blue"})
        if (!bc) bc = image.find(n);
    if (!(rc && gc && bc)) {
        const Channel* y = image.find("Y");
        if (!y)
            throw Error((image.source_path().empty() ? std::string("image") : image.source_path()) +
                        ": no R,G,B channels for the 8-bit copy");
        rc = gc = bc = y;
    }
    const Channel* ac = image.find("A");

    const std::int64_t w = image.width(), h = image.height();
    std::vector<std::uint8_t> out(std::size_t(w * h * 3));
    parallel_for(0, h, color_detail::band_rows(image.width()),
                 [&](std::int64_t y0, std::int64_t y1) {
                     const std::int64_t offset = y0 * w, n = (y1 - y0) * w;
                     std::vector<float> band(std::size_t(n) * 3);
                     float* r = band.data();
                     float* g = r + n;
                     float* b = g + n;
                     std::copy(rc->data() + offset, rc->data() + offset + n, r);
                     std::copy(gc->data() + offset, gc->data() + offset + n, g);
                     std::copy(bc->data() + offset, bc->data() + offset + n, b);
                     color_detail::RgbPlanes planes;
                     planes.r = r;
                     planes.g = g;
                     planes.b = b;
                     planes.a = ac ? ac->data() + offset : nullptr;
                     color_detail::apply_band(prepared, planes, image.width(), int(y1 - y0));
                     std::uint8_t* dst = out.data() + offset * 3;
                     for (std::int64_t i = 0; i < n; ++i) {
                         float c[3] = {r[i], g[i], b[i]};
                         for (int k = 0; k < 3; ++k) {
                             if (analytic) c[k] = srgb_encode(c[k]);
                             dst[i * 3 + k] = quantise(c[k]);
                         }
                     }
                 });
    return out;
}

}  // namespace facerelight
