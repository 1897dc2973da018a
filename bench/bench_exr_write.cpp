// Cost of writing AOV EXRs (image_io.h write_image) at 1–9 MP, per compression setting.
//
// The image is what a decomposition of a portrait writes (DESIGN §5: 19 channels, 15 half and 4
// float): R,G,B a real photo (the shared fr_biden_official.jpg, enlarged bilinearly; a smooth
// ramp when ../shared is absent), the face layers of make_synthetic_aov's Face (a head of 40 % of
// the height, so ~85 % of the frame is constant outside it). "peer_rgb_half" writes only the
// photo's three half channels: what `oiiotool photo.jpg -d half -o photo.exr` writes.
//
//   ./bench_exr_write --benchmark_filter=9MP
#include <facerelight/image_io.h>
#include <facerelight/relight.h>

#include <benchmark/benchmark.h>

#include "bench_cpu.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>

namespace {

using namespace facerelight;
namespace fs = std::filesystem;

std::string shared_photo()
{
    const fs::path p = fs::path(FACERELIGHT_SOURCE_DIR) / ".." / "shared" / "data" / "faces" /
                       "fr_biden_official.jpg";
    std::error_code ec;
    return fs::exists(p, ec) ? p.string() : std::string();
}

/// R, G, B of the shared portrait resized bilinearly to size × size (0..1 floats).
void fill_photo(Image& img)
{
    const int w = img.width(), h = img.height();
    float* dst[3] = {img.find("R")->mutable_data(), img.find("G")->mutable_data(),
                     img.find("B")->mutable_data()};
    const std::string path = shared_photo();
    if (path.empty()) {
        for (int c = 0; c < 3; ++c)
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x)
                    dst[c][std::size_t(y) * w + x] =
                        0.1f + 0.8f * float(x + y * c) / float(w + h * c);
        return;
    }
    const Image src = read_image(path);
    const int sw = src.width(), sh = src.height();
    for (int c = 0; c < 3; ++c) {
        const float* s =
            src.channels()[std::size_t(std::min<int>(c, int(src.channels().size()) - 1))].data();
        for (int y = 0; y < h; ++y) {
            const float fy = std::clamp((y + 0.5f) * sh / h - 0.5f, 0.0f, sh - 1.0f);
            const int y0 = int(fy), y1 = std::min(y0 + 1, sh - 1);
            const float ty = fy - y0;
            for (int x = 0; x < w; ++x) {
                const float fx = std::clamp((x + 0.5f) * sw / w - 0.5f, 0.0f, sw - 1.0f);
                const int x0 = int(fx), x1 = std::min(x0 + 1, sw - 1);
                const float tx = fx - x0;
                const float a =
                    s[std::size_t(y0) * sw + x0] * (1 - tx) + s[std::size_t(y0) * sw + x1] * tx;
                const float b =
                    s[std::size_t(y1) * sw + x0] * (1 - tx) + s[std::size_t(y1) * sw + x1] * tx;
                dst[c][std::size_t(y) * w + x] = a * (1 - ty) + b * ty;
            }
        }
    }
}

const Image& aov(int size)
{
    static std::map<int, Image> cache;
    auto it = cache.find(size);
    if (it == cache.end()) {
        SyntheticAovOptions o;
        o.width = o.height = size;
        o.shape = SyntheticShape::Face;
        Image img = make_synthetic_aov(o);
        fill_photo(img);
        it = cache.emplace(size, std::move(img)).first;
    }
    return it->second;
}

const Image& rgb_only(int size)
{
    static std::map<int, Image> cache;
    auto it = cache.find(size);
    if (it == cache.end()) {
        const Image& a = aov(size);
        Image img(size, size);
        for (const char* c : {"R", "G", "B"}) img.add_channel(c, *a.find(c));
        it = cache.emplace(size, std::move(img)).first;
    }
    return it->second;
}

std::string out_path(const char* name)
{
    return (fs::temp_directory_path() /
            ("bench_exr_write_" + std::to_string(::getpid()) + "_" + name + ".exr"))
        .string();
}

void run(benchmark::State& state, const Image& img, const std::string& compression)
{
    WriteOptions wo;
    wo.compression = compression;
    const std::string path = out_path("out");
    double ms = 0.0;
    const double cpu0 = bench::process_cpu_ms();
    for (auto _ : state) {
        const auto t = std::chrono::steady_clock::now();
        write_image(path, img, wo);
        ms +=
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
    }
    const double n = double(state.iterations());
    state.counters["process_cpu_ms"] = (bench::process_cpu_ms() - cpu0) / n;
    std::error_code ec;
    state.counters["MB_file"] = double(fs::file_size(path, ec)) / 1e6;
    state.counters["channels"] = double(img.channels().size());
    state.counters["ms_per_MP"] = ms / n / (double(img.pixel_count()) / 1e6);
    fs::remove(path, ec);
}

void BM_WriteAov(benchmark::State& state, const char* compression)
{
    run(state, aov(int(state.range(0))), compression);
}

void BM_WritePeerRgbHalf(benchmark::State& state)
{
    run(state, rgb_only(int(state.range(0))), "");
}

}  // namespace

BENCHMARK_CAPTURE(BM_WriteAov, default, "")
    ->Arg(1000)
    ->Arg(3000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_WriteAov, zip1, "zip:1")
    ->Arg(3000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_WriteAov, zip4, "zip:4")
    ->Arg(3000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_WriteAov, none, "none")
    ->Arg(3000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_WritePeerRgbHalf)->Arg(3000)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
