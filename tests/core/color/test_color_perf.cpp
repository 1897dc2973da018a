// Timing of the colour conversions on a 9-megapixel image, and their determinism across thread
// counts. The timing test is disabled by default; run it with
//   OPENIMAGEIO_DEBUG=0 ./build/bin/test_core --gtest_also_run_disabled_tests \
//       --gtest_filter='ColorPerf.*'
#include <facerelight/color.h>
#include <facerelight/parallel.h>

#include "color_test_util.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <ctime>
#include <functional>
#include <iostream>

using namespace facerelight;

namespace {

Image noise_image(int w, int h)
{
    Image img(w, h);
    std::uint32_t state = 12345u;
    for (const char* c : {"R", "G", "B"}) {
        float* p = img.add_channel(c, PixelType::Half);
        for (std::size_t i = 0; i < img.pixel_count(); ++i) {
            state = state * 1664525u + 1013904223u;
            p[i] = float(state >> 8) / float(1u << 24);
        }
    }
    return img;
}

struct Timing {
    double wall_ms, cpu_ms;  // CPU time of the whole process (all threads)
};

Timing measure(const std::function<void()>& fn)
{
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    fn();
    const std::clock_t c1 = std::clock();
    const auto t1 = std::chrono::steady_clock::now();
    return {std::chrono::duration<double, std::milli>(t1 - t0).count(),
            1000.0 * double(c1 - c0) / CLOCKS_PER_SEC};
}

}  // namespace

TEST(ColorPerf, ResultsDoNotDependOnThreadCount)
{
    const ColorConfig c = test::shipped_config();
    const int saved = thread_count();
    Image one = noise_image(613, 401), four = one;
    set_thread_count(1);
    convert(one, c, "sRGB - Texture", "ACEScg");
    apply_display_view(one, c, "ACEScg", "sRGB - Display", "ACES 1.0 - SDR Video");
    set_thread_count(4);
    convert(four, c, "sRGB - Texture", "ACEScg");
    apply_display_view(four, c, "ACEScg", "sRGB - Display", "ACES 1.0 - SDR Video");
    set_thread_count(saved);
    for (const char* ch : {"R", "G", "B"})
        EXPECT_EQ(std::memcmp(one.find(ch)->data(), four.find(ch)->data(),
                              one.pixel_count() * sizeof(float)),
                  0)
            << ch;
}

TEST(ColorPerf, DISABLED_NineMegapixels)
{
    const ColorConfig c = test::shipped_config();
    Image img = noise_image(3000, 3000);
    const struct {
        const char* what;
        std::function<void()> fn;
    } steps[] = {
        {"sRGB - Texture -> Linear Rec.709", [&] { convert(img, c, "sRGB", "Linear"); }},
        {"Linear Rec.709 -> ACEScg (matrix)", [&] { convert(img, c, "Linear", "ACEScg"); }},
        {"ACEScg -> Linear Rec.709 (matrix)", [&] { convert(img, c, "ACEScg", "Linear"); }},
        {"to_srgb8", [&] { (void)to_srgb8(img, c, "Linear"); }},
        {"display Un-tone-mapped",
         [&] {
             Image copy = img;
             apply_display_view(copy, c, "Linear", "sRGB - Display", "Un-tone-mapped");
         }},
        {"display ACES 1.0 - SDR Video",
         [&] {
             Image copy = img;
             apply_display_view(copy, c, "Linear", "sRGB - Display", "ACES 1.0 - SDR Video");
         }},
    };
    for (const auto& s : steps) {
        const Timing t = measure(s.fn);
        std::cout << "9 MP, " << thread_count() << " threads: " << s.what << ": " << t.wall_ms
                  << " ms wall, " << t.cpu_ms << " ms CPU\n";
        EXPECT_LT(t.wall_ms, 20000.0) << s.what;
    }
}
