// Separable triangle-filter resampling of 8-bit images (scaled copies for face detection).
#include "resample8.h"

#include <facerelight/error.h>
#include <facerelight/parallel.h>

#include <algorithm>
#include <cmath>

namespace facerelight {

namespace {

/// For each destination index, the source taps [first, first + count) and their weights.
struct Taps {
    std::vector<int> first, count;
    std::vector<float> weights;  // count[d] weights per destination index, consecutive
    std::vector<int> offset;     // start of each destination index's weights
};

/// Taps of a triangle filter for the scale s = dst_n / full_n of the original axis, reading a
/// source that is that axis box-reduced by k (src_n = floor(full_n / k) pixels, pixel j
/// centred on original position j·k + (k − 1)/2).
Taps make_taps(int full_n, int src_n, int k, int dst_n)
{
    const double s = double(dst_n) / double(full_n);
    const double r = std::max(1.0, 1.0 / (s * k));
    Taps t;
    t.first.resize(std::size_t(dst_n));
    t.count.resize(std::size_t(dst_n));
    t.offset.resize(std::size_t(dst_n));
    std::vector<double> w;
    for (int d = 0; d < dst_n; ++d) {
        const double c = ((d + 0.5) / s - 0.5 - 0.5 * (k - 1)) / k;
        const int lo = int(std::floor(c - r)) + 1;
        const int hi = int(std::ceil(c + r)) - 1;
        // Weights on clamped indices, accumulated: taps beyond an edge repeat the edge pixel.
        const int a = std::clamp(lo, 0, src_n - 1);
        const int b = std::clamp(hi, 0, src_n - 1);
        w.assign(std::size_t(b - a + 1), 0.0);
        double total = 0.0;
        for (int i = lo; i <= hi; ++i) {
            const double wi = std::max(0.0, 1.0 - std::abs(i - c) / r);
            w[std::size_t(std::clamp(i, 0, src_n - 1) - a)] += wi;
            total += wi;
        }
        t.first[std::size_t(d)] = a;
        t.count[std::size_t(d)] = b - a + 1;
        t.offset[std::size_t(d)] = int(t.weights.size());
        for (double wi : w) t.weights.push_back(float(wi / total));
    }
    return t;
}

/// The integer box pre-reduction for a ratio src/dst: a cheap k×k average that leaves the
/// triangle filter a ratio in [1, 2) (a 9 MP photo reduced to 1 MP costs a single read).
int box_factor(int src_n, int dst_n)
{
    return std::max(1, src_n / std::max(1, dst_n));
}

/// dst = the kx × ky block averages of src (partial blocks at the right/bottom are dropped).
void box_reduce(Image8& dst, const ImageView8& src, int kx, int ky)
{
    const int ch = src.channels;
    dst.width = src.width / kx;
    dst.height = src.height / ky;
    dst.channels = ch;
    dst.pixels.resize(std::size_t(dst.width) * std::size_t(dst.height) * std::size_t(ch));
    const std::uint32_t n = std::uint32_t(kx * ky);
    parallel_for(0, dst.height, 16, [&](std::int64_t y0, std::int64_t y1) {
        std::vector<std::uint32_t> sum(std::size_t(dst.width) * std::size_t(ch));
        for (std::int64_t y = y0; y < y1; ++y) {
            std::fill(sum.begin(), sum.end(), 0u);
            for (int j = 0; j < ky; ++j) {
                const std::uint8_t* in = src.data + (y * ky + j) * src.stride();
                for (int x = 0; x < dst.width; ++x) {
                    const std::uint8_t* p = in + std::ptrdiff_t(x) * kx * ch;
                    std::uint32_t* q = sum.data() + std::size_t(x) * std::size_t(ch);
                    for (int i = 0; i < kx; ++i)
                        for (int c = 0; c < ch; ++c) q[c] += p[i * ch + c];
                }
            }
            std::uint8_t* out =
                dst.pixels.data() + std::size_t(y) * std::size_t(dst.width) * std::size_t(ch);
            for (std::size_t i = 0; i < sum.size(); ++i)
                out[i] = std::uint8_t((sum[i] + n / 2) / n);
        }
    });
}

void check_view(const ImageView8& v, const char* what)
{
    if (!v.data || v.width <= 0 || v.height <= 0 || (v.channels != 1 && v.channels != 3))
        throw Error(std::string(what) + ": invalid 8-bit image (" + std::to_string(v.width) + "x" +
                    std::to_string(v.height) + ", " + std::to_string(v.channels) +
                    " channels; expected 1 or 3)");
}

}  // namespace

void resample_image8(Image8& dst, const ImageView8& src, int width, int height)
{
    check_view(src, "resample");
    if (width <= 0 || height <= 0)
        throw Error("resample: invalid size " + std::to_string(width) + "x" +
                    std::to_string(height));
    const int ch = src.channels;
    const int kx = box_factor(src.width, width), ky = box_factor(src.height, height);
    Image8 reduced;
    ImageView8 in = src;
    if (kx > 1 || ky > 1) {
        box_reduce(reduced, src, kx, ky);
        in = reduced.view();
    }
    const Taps tx = make_taps(src.width, in.width, kx, width);
    const Taps ty = make_taps(src.height, in.height, ky, height);
    const std::size_t row = std::size_t(width) * std::size_t(ch);

    // Horizontal pass on every row of the (reduced) source.
    std::vector<float> tmp(row * std::size_t(in.height));
    parallel_for(0, in.height, 32, [&](std::int64_t y0, std::int64_t y1) {
        for (std::int64_t y = y0; y < y1; ++y) {
            const std::uint8_t* line = in.data + y * in.stride();
            float* out = tmp.data() + std::size_t(y) * row;
            for (int x = 0; x < width; ++x) {
                const float* w = tx.weights.data() + tx.offset[std::size_t(x)];
                const std::uint8_t* p = line + std::ptrdiff_t(tx.first[std::size_t(x)]) * ch;
                const int n = tx.count[std::size_t(x)];
                if (ch == 3) {
                    float a0 = 0.0f, a1 = 0.0f, a2 = 0.0f;
                    for (int k = 0; k < n; ++k, p += 3) {
                        a0 += w[k] * float(p[0]);
                        a1 += w[k] * float(p[1]);
                        a2 += w[k] * float(p[2]);
                    }
                    out[3 * x] = a0;
                    out[3 * x + 1] = a1;
                    out[3 * x + 2] = a2;
                } else {
                    float a0 = 0.0f;
                    for (int k = 0; k < n; ++k) a0 += w[k] * float(p[k]);
                    out[x] = a0;
                }
            }
        }
    });

    dst.width = width;
    dst.height = height;
    dst.channels = ch;
    dst.pixels.assign(row * std::size_t(height), 0);
    parallel_for(0, height, 32, [&](std::int64_t y0, std::int64_t y1) {
        std::vector<float> acc(row);
        for (std::int64_t y = y0; y < y1; ++y) {
            const float* w = ty.weights.data() + ty.offset[std::size_t(y)];
            const int first = ty.first[std::size_t(y)];
            const int n = ty.count[std::size_t(y)];
            std::fill(acc.begin(), acc.end(), 0.0f);
            for (int k = 0; k < n; ++k) {
                const float* line = tmp.data() + std::size_t(first + k) * row;
                const float wk = w[k];
                for (std::size_t i = 0; i < row; ++i) acc[i] += wk * line[i];
            }
            std::uint8_t* out = dst.pixels.data() + std::size_t(y) * row;
            for (std::size_t i = 0; i < row; ++i)
                out[i] = std::uint8_t(std::clamp(acc[i], 0.0f, 255.0f) + 0.5f);
        }
    });
}

void copy_to_rgb8(Image8& dst, const ImageView8& src)
{
    check_view(src, "copy_to_rgb8");
    dst.width = src.width;
    dst.height = src.height;
    dst.channels = 3;
    dst.pixels.resize(std::size_t(src.width) * std::size_t(src.height) * 3);
    parallel_for(0, src.height, 64, [&](std::int64_t y0, std::int64_t y1) {
        for (std::int64_t y = y0; y < y1; ++y) {
            const std::uint8_t* in = src.data + y * src.stride();
            std::uint8_t* out = dst.pixels.data() + std::size_t(y) * std::size_t(src.width) * 3;
            if (src.channels == 3) {
                std::copy(in, in + std::size_t(src.width) * 3, out);
            } else {
                for (int x = 0; x < src.width; ++x)
                    out[3 * x] = out[3 * x + 1] = out[3 * x + 2] = in[x];
            }
        }
    });
}

}  // namespace facerelight
