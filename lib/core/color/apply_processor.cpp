// Running an OCIO CPU processor over planar float channels in place.
//
// The image is cut into bands of rows (band_rows) handed to parallel_for; each band is one
// OCIO PlanarImageDesc over the channels' own memory, so nothing is copied except for the grey
// case (two band-sized scratch planes). The CPU processor is finalised once, before the loop.
#include "color/color_impl.h"

#include <facerelight/error.h>
#include <facerelight/parallel.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

namespace facerelight {
namespace color_detail {
namespace {

constexpr std::int64_t kBandPixels = 1 << 16;

Channel* find_component(Image& image, const std::string& layer, const char* const* spellings)
{
    const std::string prefix = layer.empty() ? std::string() : layer + ".";
    for (const char* const* s = spellings; *s; ++s)
        if (Channel* c = image.find(prefix + *s)) return c;
    return nullptr;
}

const char* const kRed[] = {"R", "r", "red", "Red", "RED", nullptr};
const char* const kGreen[] = {"G", "g", "green", "Green", "GREEN", nullptr};
const char* const kBlue[] = {"B", "b", "blue", "Blue", "BLUE", nullptr};
const char* const kAlpha[] = {"A", "a", "alpha", "Alpha", "ALPHA", nullptr};

void unpremultiply(float* r, float* g, float* b, const float* a, std::int64_t n)
{
    for (std::int64_t i = 0; i < n; ++i)
        if (a[i] > 0.0f && a[i] != 1.0f) {
            const float inv = 1.0f / a[i];
            r[i] *= inv;
            g[i] *= inv;
            b[i] *= inv;
        }
}

void premultiply(float* r, float* g, float* b, const float* a, std::int64_t n)
{
    for (std::int64_t i = 0; i < n; ++i)
        if (a[i] > 0.0f && a[i] != 1.0f) {
            r[i] *= a[i];
            g[i] *= a[i];
            b[i] *= a[i];
        }
}

/// The distinct values of one plane: a direct-mapped table from a float's bits to its index in
/// `values` (a collision only adds a duplicate). NaN is never looked up: each one is its own entry.
struct DistinctValues {
    static constexpr int kBits = 12;
    static constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;  // a NaN pattern: never a key
    std::vector<std::uint32_t> key = std::vector<std::uint32_t>(std::size_t(1) << kBits, kEmpty);
    std::vector<std::uint32_t> ref = std::vector<std::uint32_t>(std::size_t(1) << kBits, 0);
    std::vector<float> values;
    std::vector<std::uint32_t> index;  // per sample: its entry in `values`

    void build(const float* p, std::int64_t n)
    {
        index.resize(std::size_t(n));
        for (std::int64_t i = 0; i < n; ++i) {
            std::uint32_t b;
            std::memcpy(&b, p + i, sizeof b);
            const std::uint32_t s = (b * 2654435761u) >> (32 - kBits);
            if (key[s] != b || std::isnan(p[i])) {
                key[s] = b;
                ref[s] = std::uint32_t(values.size());
                values.push_back(p[i]);
            }
            index[std::size_t(i)] = ref[s];
        }
    }
};

/// apply_band for a processor without channel crosstalk: the processor runs once on the
/// distinct values of each plane (packed into its own plane of one batch: with no crosstalk the
/// other planes do not matter) and every sample takes the result for its value. The output is
/// the processor's, sample for sample; a band of an 8-bit photo has at most 256 values a plane.
void apply_distinct(const PreparedProcessor& processor, float* const* planes, int nplanes,
                    std::int64_t n)
{
    DistinctValues d[3];
    std::size_t most = 0;
    for (int c = 0; c < nplanes; ++c) {
        d[c].build(planes[c], n);
        most = std::max(most, d[c].values.size());
    }
    std::vector<float> batch(most * 3, 0.0f);
    float* q[3] = {batch.data(), batch.data() + most, batch.data() + 2 * most};
    for (int c = 0; c < nplanes; ++c) std::copy(d[c].values.begin(), d[c].values.end(), q[c]);
    for (int c = nplanes; c < 3; ++c) std::copy(q[0], q[0] + most, q[c]);  // grey: as before
    OCIO::PlanarImageDesc desc(q[0], q[1], q[2], nullptr, long(most), 1);
    processor.cpu->apply(desc);
    for (int c = 0; c < nplanes; ++c) {
        float* p = planes[c];
        const std::uint32_t* idx = d[c].index.data();
        for (std::int64_t i = 0; i < n; ++i) p[i] = q[c][idx[i]];
    }
}

}  // namespace

std::int64_t band_rows(int width)
{
    return std::max<std::int64_t>(1, kBandPixels / std::max(1, width));
}

RgbPlanes top_level_planes(Image& image)
{
    Channel* r = find_component(image, "", kRed);
    Channel* g = find_component(image, "", kGreen);
    Channel* b = find_component(image, "", kBlue);
    RgbPlanes p;
    if (r && g && b) {
        p.r = r->mutable_data();
        p.g = g->mutable_data();
        p.b = b->mutable_data();
    } else if (!r && !g && !b && image.find("Y")) {
        p.r = p.g = p.b = image.find("Y")->mutable_data();
    } else {
        throw Error((image.source_path().empty() ? std::string("image") : image.source_path()) +
                    ": no R,G,B channels to colour convert");
    }
    if (const Channel* a = find_component(image, "", kAlpha)) p.a = a->data();
    return p;
}

RgbPlanes layer_planes(Image& image, const std::string& layer)
{
    Channel* r = find_component(image, layer, kRed);
    Channel* g = find_component(image, layer, kGreen);
    Channel* b = find_component(image, layer, kBlue);
    if (!r && !g && !b) return {};
    if (!r || !g || !b)
        throw Error((image.source_path().empty() ? std::string("image") : image.source_path()) +
                    ": layer " + layer + " lacks one of " + layer + ".R, .G, .B");
    RgbPlanes p;
    p.r = r->mutable_data();
    p.g = g->mutable_data();
    p.b = b->mutable_data();
    return p;
}

PreparedProcessor prepare(const OCIO::ConstProcessorRcPtr& processor)
{
    PreparedProcessor p;
    p.noop = processor->isNoOp();
    if (p.noop) return p;
    p.cpu = processor->getDefaultCPUProcessor();
    // Matrices commute with premultiplication; curves and display transforms do not.
    p.linear = is_matrix_only(processor);
    p.per_channel = !processor->hasChannelCrosstalk();
    return p;
}

void apply_band(const PreparedProcessor& processor, const RgbPlanes& planes, int width, int rows)
{
    if (processor.noop || width <= 0 || rows <= 0) return;
    const std::int64_t n = std::int64_t(width) * rows;
    float* r = planes.r;
    float* g = planes.g;
    float* b = planes.b;
    if (processor.per_channel) {
        const bool unpremult = planes.a && !processor.linear;
        if (unpremult) unpremultiply(r, g, b, planes.a, n);
        float* p[3] = {r, g, b};
        apply_distinct(processor, p, planes.grey() ? 1 : 3, n);
        if (unpremult) premultiply(r, g, b, planes.a, n);
        return;
    }
    std::vector<float> grey_g, grey_b;
    if (planes.grey()) {
        grey_g.assign(r, r + n);
        grey_b.assign(r, r + n);
        g = grey_g.data();
        b = grey_b.data();
    }
    const bool unpremult = planes.a && !processor.linear;
    if (unpremult) unpremultiply(r, g, b, planes.a, n);
    OCIO::PlanarImageDesc desc(r, g, b, nullptr, long(width), long(rows));
    processor.cpu->apply(desc);
    if (unpremult) premultiply(r, g, b, planes.a, n);
}

void apply_processor(const OCIO::ConstProcessorRcPtr& processor, const RgbPlanes& planes, int width,
                     int height)
{
    const PreparedProcessor prepared = prepare(processor);
    if (prepared.noop || width <= 0 || height <= 0) return;
    const std::int64_t w = width;
    parallel_for(0, height, band_rows(width), [&](std::int64_t y0, std::int64_t y1) {
        const std::int64_t offset = y0 * w;
        RgbPlanes band;
        band.r = planes.r + offset;
        band.g = planes.g + offset;
        band.b = planes.b + offset;
        band.a = planes.a ? planes.a + offset : nullptr;
        apply_band(prepared, band, width, int(y1 - y0));
    });
}

void set_color_space_label(Image& image, const std::string& space)
{
    image.set_color_space(space);
    if (image.metadata().contains("oiio:ColorSpace"))
        image.metadata().set_string("oiio:ColorSpace", space);
}

}  // namespace color_detail
}  // namespace facerelight
