// Shared checks of the hard-case suite (tests/hardcases): finiteness of every channel and
// attribute, bit-identity across runs and thread counts (DESIGN §5), and the real inputs the
// cases start from (the Surrey Face Model and an annotated photo of ../shared, loaded once).
#pragma once

#include <facerelight/albedo.h>
#include <facerelight/color.h>
#include <facerelight/decompose.h>
#include <facerelight/image.h>
#include <facerelight/landmarks.h>
#include <facerelight/parallel.h>
#include <facerelight/relight.h>

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

namespace facerelight::hardcase {

/// Every sample of every channel is finite and every float attribute holds finite values; the
/// failure names the first channel / attribute and pixel at fault.
::testing::AssertionResult all_finite(const Image& image);
/// Every sample of `channel` (exact name) lies in [lo, hi].
::testing::AssertionResult channel_within(const Image& image, const std::string& channel, float lo,
                                          float hi);
/// Same channels (names, pixel types), bit-identical pixels, same attributes byte for byte —
/// except the timing fields of facerelight:fit ("timings_ms", "fit_detail_ms") and OIIO's
/// "DateTime" (DESIGN §5: only timing fields and date attributes may differ).
::testing::AssertionResult bit_identical(const Image& a, const Image& b);
/// Bit-identical floats.
::testing::AssertionResult bit_identical(const float* a, const float* b, std::size_t n);

/// Runs fn() with `threads` worker threads, then restores the default (0 = all cores).
template <class F>
auto with_threads(int threads, F&& fn) -> decltype(fn())
{
    struct Restore {
        ~Restore() { set_thread_count(0); }
    } restore;
    set_thread_count(threads);
    return fn();
}

/// The process-wide colour configuration (the shipped config unless $OCIO says otherwise).
const ColorConfig& color_config();
/// The decomposer of ../shared/models/sfm (loaded once; no landmark model is needed with .pts).
const Decomposer& shared_decomposer();
/// An image file read and converted to the working space, as the host does.
Image load_photo(const std::string& path);

/// Decomposes `photo` with 1 and with 2 threads and once more with 1, expects the three results
/// bit-identical, all finite and their conditioning on record; returns the first.
Image decompose_twice(const Decomposer& d, const Image& photo, const DecomposeOptions& options);
/// The conditioning of face 1's lighting solve is on record (DESIGN §5): facerelight:fit's
/// "albedo" object holds finite condition numbers ≥ 1, face1.shCondition is finite and ≥ 1, and
/// where the worst condition exceeds `max_condition` a fallback was used and a warning written.
/// decompose_twice checks this on every result.
::testing::AssertionResult conditioning_recorded(const Image& aov, double max_condition);
/// relight() with 1 and with 2 threads, expects bit-identical, finite results; returns the first.
Image relight_twice(const Image& aov, const Scene& scene, const RelightOptions& options,
                    RelightResult* result = nullptr);

/// The "albedo" object of facerelight:fit (method, order_used, condition, fallback, warning…).
std::string fit_albedo_json(const Image& aov);
/// A field of the "albedo" object as text ("" if absent), e.g. "warning", "fallback".
std::string fit_albedo_field(const Image& aov, const std::string& key);

/// A photo of `width` × `height` whose R,G,B at (x, y) is fn(x, y), in the working space.
Image make_photo(int width, int height, const std::function<void(int, int, float*)>& fn);
/// The mean of a channel over the pixels where `where` (same size) is > 0.5.
double masked_mean(const Image& image, const std::string& channel, const float* where);

/// Planar albedo inputs and outputs owning their buffers, for estimate_albedo cases.
struct AlbedoCase {
    int width = 0, height = 0;
    std::vector<float> rgb[3], normal[3], mask;
    std::vector<float> albedo[3], shading[3], confidence;
    explicit AlbedoCase(int w, int h);
    std::size_t count() const { return std::size_t(width) * std::size_t(height); }
    AlbedoInputs inputs() const;
    AlbedoOutputs outputs();
    /// estimate_albedo with 1 and with 2 threads; expects bit-identical outputs and light.
    AlbedoResult solve_twice(const AlbedoOptions& options);
    /// All outputs and the light finite, albedo ≥ 0, confidence in [0, 1], condition ≥ 1.
    ::testing::AssertionResult outputs_valid(const AlbedoResult& r) const;
};

/// A frontal hemisphere of normals in a square of `size` px (N.Z ≥ min_nz), mask 1 on it, lit
/// Lambertian-wise by `light` + ambient with albedo `rho`.
AlbedoCase sphere_case(int size, float min_nz, const Eigen::Vector3f& light, float ambient,
                       float rho);

}  // namespace facerelight::hardcase
