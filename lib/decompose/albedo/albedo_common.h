// Shared internals of the albedo methods: the prepared per-pixel state, shading evaluation,
// robust statistics of log albedo, the confidence image, and a stage timer.
#pragma once

#include <facerelight/albedo.h>
#include <facerelight/export.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <vector>

namespace facerelight::albedo_detail {

enum PixelFlag : std::uint8_t {
    kOutput = 1,     // mask > 0 and a usable normal: outputs are written
    kFace = 2,       // also mask > threshold and finite R,G,B: used in solves
    kBadInput = 4,   // R, G or B not finite (albedo and confidence 0)
    kSaturated = 8,  // some channel ≥ saturation
    kGrazing = 16,   // N.Z < grazing_nz
    kBlackR = 32,    // channel < black_level (R, G, B: kBlackR << c)
};

/// Everything both methods need, computed once.
struct Prepared {
    std::size_t count = 0;
    int width = 0, height = 0;
    int x0 = 0, y0 = 0;  // image position of pixel 0 (AlbedoInputs)
    /// The first column and row (≥ 0) of the pixels whose image coordinates are multiples of
    /// `stride`: the solve grid.
    int grid_origin(int image_origin, int stride) const
    {
        const int r = image_origin % stride;
        return r <= 0 ? -r : stride - r;
    }
    const float* rgb[3] = {nullptr, nullptr, nullptr};
    const float* mask = nullptr;
    std::vector<float> normal;  // 3 per pixel, unit (0 where not kOutput)
    std::vector<std::uint8_t> flags;
    std::size_t face_pixels = 0;
    std::size_t bad_input_pixels = 0;

    float weight(std::size_t i) const;  // solve weight of a face pixel (1 or the mask value)
    bool mask_as_weight = false;
    void basis(std::size_t i, double b[9]) const;
};

/// Fills a Prepared from the inputs (validated by the caller). Parallel, deterministic.
Prepared prepare(const AlbedoInputs& src, const AlbedoOptions& options);

/// True when channel c of pixel i may enter the Robust lighting solve.
inline bool solve_eligible(const Prepared& p, std::size_t i, int c)
{
    const std::uint8_t f = p.flags[i];
    return (f & kFace) && !(f & (kSaturated | kGrazing | std::uint8_t(kBlackR << c)));
}

/// Median and robust scale σ = 1.4826·MAD of log(I_c / s_c) over solve-eligible face pixels with
/// s_c > eps[c] and I_c > 0 (σ floored at sigma_floor); {0, sigma_floor} when there are none.
/// Large faces are sampled: every m-th face pixel in index order, at most kStatsSamples.
struct LogStats {
    double median = 0.0;
    double sigma = 0.0;
};
inline constexpr std::size_t kStatsSamples = 65536;
std::array<LogStats, 3> log_albedo_stats(const Prepared& p, const ShLight& light,
                                         const std::array<double, 3>& eps, double sigma_floor);

/// Mean of s_c = B·L_c over face pixels, per channel (0 if none).
std::array<double, 3> mean_shading(const Prepared& p, const ShLight& light);

/// Median of a vector (average of the two middle values for even sizes); 0 when empty.
double median_of(std::vector<double> values);

/// Writes confidence.Y (see albedo.h) from the final light and albedo.
void write_confidence(float* confidence, const Prepared& p, const ShLight& light,
                      const std::array<const float*, 3>& albedo, const AlbedoOptions& options);

/// Writes shading B·L_c wherever kOutput (0 elsewhere).
void write_shading(const std::array<float*, 3>& shading, const Prepared& p, const ShLight& light);

class StageTimer {
public:
    StageTimer() : m_start(std::chrono::steady_clock::now()) {}
    /// Milliseconds since construction or the previous lap.
    double lap()
    {
        const auto now = std::chrono::steady_clock::now();
        const double ms = std::chrono::duration<double, std::milli>(now - m_start).count();
        m_start = now;
        return ms;
    }

private:
    std::chrono::steady_clock::time_point m_start;
};

/// Grain of the per-pixel loops and reductions (fixed: results do not depend on thread count).
inline constexpr std::int64_t kGrain = 8192;

}  // namespace facerelight::albedo_detail
