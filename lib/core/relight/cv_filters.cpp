#include "relight/cv_filters.h"

#include <facerelight/parallel.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <mutex>

namespace facerelight::relight_detail {
namespace {

constexpr int kStripRows = 32;

void serial_opencv()
{
    static std::once_flag once;
    std::call_once(once, [] { cv::setNumThreads(0); });
}

template <class Filter>
void by_strips(float* dst, const float* src, int width, int height, const Filter& filter)
{
    serial_opencv();
    // Header-only wraps: no copy of the planes.
    const cv::Mat in(height, width, CV_32F, const_cast<float*>(src));
    cv::Mat out(height, width, CV_32F, dst);
    parallel_for(0, height, kStripRows, [&](std::int64_t r0, std::int64_t r1) {
        const cv::Range rows{int(r0), int(r1)};
        cv::Mat o = out.rowRange(rows);
        filter(in.rowRange(rows), o);
    });
}

}  // namespace

void erode_plane(float* dst, const float* src, int width, int height, int radius)
{
    if (width <= 0 || height <= 0) return;
    if (radius <= 0) {
        std::copy(src, src + std::size_t(width) * std::size_t(height), dst);
        return;
    }
    const cv::Mat kernel =
        cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * radius + 1, 2 * radius + 1));
    by_strips(dst, src, width, height, [&](const cv::Mat& in, cv::Mat& out) {
        cv::erode(in, out, kernel, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
    });
}

void gaussian_plane(float* dst, const float* src, int width, int height, int radius, double sigma)
{
    if (width <= 0 || height <= 0) return;
    if (radius <= 0 || !(sigma > 0.0)) {
        std::copy(src, src + std::size_t(width) * std::size_t(height), dst);
        return;
    }
    const cv::Size k(2 * radius + 1, 2 * radius + 1);
    by_strips(dst, src, width, height, [&](const cv::Mat& in, cv::Mat& out) {
        cv::GaussianBlur(in, out, k, sigma, sigma, cv::BORDER_REPLICATE);
    });
}

}  // namespace facerelight::relight_detail
