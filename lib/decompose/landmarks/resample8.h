// 8-bit image copies for face detection: resampling to a pass's scale and grey → RGB.
#pragma once

#include <facerelight/export.h>
#include <facerelight/landmarks.h>

#include <cstdint>
#include <vector>

namespace facerelight {

/// An owned 8-bit interleaved image (the scaled copies detect() scans).
struct Image8 {
    std::vector<std::uint8_t> pixels;
    int width = 0, height = 0, channels = 0;
    ImageView8 view() const { return {pixels.data(), width, height, channels, 0}; }
};

/// Resamples `src` to width × height (same channels). Pixel centres map as
/// x_src = (x_dst + 0.5)/s − 0.5 (DESIGN §4 frame) for the scale s = width / src.width of each
/// axis. Enlarging is bilinear. Reducing by a ratio r = 1/s ≥ 2 first averages k × k blocks,
/// k = ⌊src/dst⌋ (cheap: one read of a 9 MP photo), then applies a separable triangle filter of
/// radius max(1, r/k) reduced pixels (an antialiasing tent); edges are clamped. Results are
/// rounded to the nearest integer and do not depend on the thread count.
FACERELIGHT_API void resample_image8(Image8& dst, const ImageView8& src, int width, int height);

/// Copies a grey (1-channel) or RGB view into a 3-channel image.
FACERELIGHT_API void copy_to_rgb8(Image8& dst, const ImageView8& src);

}  // namespace facerelight
