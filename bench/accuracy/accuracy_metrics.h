// The accuracy metrics of the benchmark (DESIGN §9). All of them compare an estimate with a
// reference over a mask (pixels with mask > 0.5) and ignore pixels where either is not finite.
//
//  - normal_error: the angle in degrees between unit normals, mean and median.
//  - si_rmse: scale-invariant RMSE sqrt(mean((s·a − b)²)), s = Σab / Σaa (the Yale protocol of
//    docs/REFERENCE_FIGURES.md; not normalised further). The RGB form fits one s per channel: one
//    photo fixes albedo and light only up to a scale per channel (albedo.h), so a colour cast
//    that moved from the light into the albedo is not counted as an error.
//  - sh_error: scale-invariant SH error per channel, ‖s_c·e_c − t_c‖ / ‖t_c‖ with s_c the
//    least-squares scale, over the 9 coefficients, averaged over the channels (0 = the same light
//    up to a scale, 1 = orthogonal or zero).
//  - landmark NME: landmark_error() of landmarks.h (mean distance / outer-eye-corner distance).
#pragma once

#include <facerelight/sh.h>

#include <cstddef>
#include <vector>

namespace facerelight::accuracy {

struct AngleStats {
    double mean = 0, median = 0;
    std::size_t pixels = 0;
};

AngleStats normal_error(const float* const estimate[3], const float* const reference[3],
                        const float* mask, std::size_t count);

double si_rmse(const std::vector<double>& a, const std::vector<double>& b);

/// One scale per channel; `mask` > 0.5 selects the pixels.
double si_rmse_rgb(const float* const estimate[3], const float* const reference[3],
                   const float* mask, std::size_t count);

double sh_error(const ShLight& estimate, const ShLight& truth);

/// Median of a list (0 for an empty one).
double median(std::vector<double> v);

}  // namespace facerelight::accuracy
