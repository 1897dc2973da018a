// Camera-side effects of a synthetic photo (photo_effects.h).
#include "photo_effects.h"

#include <facerelight/error.h>

#include <OpenImageIO/imageio.h>

#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

namespace facerelight::accuracy {
namespace {

const char* kRGB[3] = {"R", "G", "B"};

// Encodes to an 8-bit sRGB JPEG in a temporary file and decodes it again (OIIO's JPEG codec,
// libjpeg's default 4:2:0 chroma subsampling at quality < 90).
void jpeg_round_trip(float* rgb[3], int width, int height, int quality)
{
    static std::atomic<int> counter{0};
    const std::filesystem::path tmp =
        std::filesystem::temp_directory_path() / ("facerelight_jpeg_" + std::to_string(::getpid()) +
                                                  "_" + std::to_string(counter++) + ".jpg");
    const std::size_t n = std::size_t(width) * std::size_t(height);
    std::vector<unsigned char> px(3 * n);
    for (std::size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c)
            px[3 * i + std::size_t(c)] = (unsigned char)(std::lround(
                255.0f * srgb_encode(std::clamp(rgb[c][i], 0.0f, 1.0f))));
    {
        auto out = OIIO::ImageOutput::create(tmp.string());
        if (!out) throw Error("jpeg effect: no JPEG writer");
        OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
        spec.attribute("Compression", "jpeg:" + std::to_string(quality));
        if (!out->open(tmp.string(), spec) || !out->write_image(OIIO::TypeDesc::UINT8, px.data()) ||
            !out->close())
            throw Error("jpeg effect: cannot write " + tmp.string());
    }
    {
        auto in = OIIO::ImageInput::open(tmp.string());
        if (!in || !in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data()))
            throw Error("jpeg effect: cannot read " + tmp.string() + " back");
        in->close();
    }
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    for (std::size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c)
            rgb[c][i] = srgb_decode(float(px[3 * i + std::size_t(c)]) / 255.0f);
}

}  // namespace

float srgb_encode(float v)
{
    return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

float srgb_decode(float v)
{
    return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

void apply_photo_effects(Image& photo, const EffectOptions& o)
{
    float* rgb[3];
    for (int c = 0; c < 3; ++c) {
        Channel* ch = photo.find("", kRGB[c]);
        if (!ch) throw Error("photo effects: the image has no R, G, B");
        rgb[c] = ch->mutable_data();
    }
    const std::size_t n = photo.pixel_count();
    if (o.saturation > 0.0f)
        for (auto* p : rgb)
            for (std::size_t i = 0; i < n; ++i) p[i] = std::min(1.0f, p[i] * o.saturation);
    if (o.noise > 0.0f) {
        std::mt19937 rng(o.seed);
        std::normal_distribution<float> g(0.0f, 1.0f);
        for (std::size_t i = 0; i < n; ++i)
            for (auto* p : rgb) {
                const float sigma = o.noise * std::sqrt(0.25f + 1.5f * std::max(0.0f, p[i]));
                p[i] = std::max(0.0f, p[i] + sigma * g(rng));
            }
    }
    if (o.jpeg > 0) jpeg_round_trip(rgb, photo.width(), photo.height(), o.jpeg);
}

}  // namespace facerelight::accuracy
