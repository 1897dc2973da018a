// Private: OpenCV erosion and Gaussian blur of float planes, run in horizontal strips through
// facerelight::parallel_for. Each strip is a region of interest of the whole plane, so OpenCV
// reads the real neighbours across strip edges (only the plane's outer border is extrapolated, by
// replication): the result equals one whole-plane call, whatever the thread count. OpenCV's own
// thread pool is switched off once (cv::setNumThreads(0)): facerelight's rule is one threading
// helper for all per-pixel work.
#pragma once

#include <facerelight/export.h>

namespace facerelight::relight_detail {

/// dst = minimum of src over the (2·radius + 1)² square around each pixel. dst != src.
FACERELIGHT_API void erode_plane(float* dst, const float* src, int width, int height, int radius);
/// dst = src convolved with a Gaussian of σ = sigma truncated to the (2·radius + 1)² square.
/// dst != src.
FACERELIGHT_API void gaussian_plane(float* dst, const float* src, int width, int height, int radius,
                                    double sigma);

}  // namespace facerelight::relight_detail
