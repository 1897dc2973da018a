// Reading and writing image files through OpenImageIO.
//
// read_image() loads any format OIIO reads (JPEG, PNG, TIFF, PGM, GIF, HDR, OpenEXR, …) into an
// Image of float channels named as in the file, with every header attribute in its Metadata.
// Pixel values are those stored in the file (no colour conversion here: see color.h), except that
// by default non-finite samples are made finite (NaN → 0, ±Inf → ±kHalfMax) and numeric
// attributes holding a NaN or an Inf are dropped, each reported in ImageFileInfo::warnings
// (except EXIF and GPS ones: cameras write unknown rationals as 0/0, dropped quietly): the AOV
// contract (DESIGN §5) is "finite everywhere", and one NaN in a normal or a pixel would otherwise
// spread through every solve and filter that reads it. A header whose width × height exceeds
// ReadOptions::max_pixels, or whose samples (width × height × channels) exceed max_samples, is
// refused before any pixel memory is allocated, and so is an OpenEXR file whose chunks are not all
// in the file (a header-only or cut file). Only regular files are read: a FIFO or a device
// (/dev/zero) is refused at once. An EXIF Orientation other than 1 (a phone photo taken sideways)
// is applied to the pixels, so that the image is upright, and set to 1. A multi-part OpenEXR file
// gives its first part, with a warning.
//
// write_image() writes atomically: the file is written to a temporary in the destination folder
// that cannot be planted or redirected (files.h) and renamed over the destination only when
// complete, so a failed write never leaves a partial file. OpenEXR files get every channel with its
// own pixel type (half/float) and every attribute; other formats receive R,G,B(,A) quantised to the
// requested bit depth. Values that a half channel cannot hold are clamped to ±kHalfMax (65504)
// instead of becoming ±Inf, and NaN is written as 0, with a warning in the returned WriteReport
// (float channels: NaN → 0, ±Inf → ±FLT_MAX), so that every written sample is finite.
#pragma once

#include <facerelight/export.h>
#include <facerelight/image.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace facerelight {

/// The largest finite value of a half-float (OpenEXR half) sample.
inline constexpr float kHalfMax = 65504.0f;

/// The default pixel limit of read_image: 2^27 = 134,217,728 pixels (e.g. 16384 × 8192, 11585 ×
/// 11585) — what the reference machine (24 GiB) can decompose: the whole-portrait decomposition
/// peaks at about 76 bytes a pixel (docs/memory.md), 9.5 GiB at the limit.
inline constexpr std::int64_t kDefaultMaxPixels = std::int64_t(1) << 27;
/// The default sample limit (pixels × channels) of read_image: 2^31 = 2,147,483,648 samples,
/// 8 GiB as planar floats (e.g. 8 channels of 16384 × 16384, the 21 channels of a one-face AOV
/// of 10112 × 10112, whose relight peaks at about 98 bytes a pixel: 9.4 GiB).
inline constexpr std::int64_t kDefaultMaxSamples = std::int64_t(1) << 31;

struct ReadOptions {
    /// Refuse images with more pixels than this before allocating (hostile headers).
    std::int64_t max_pixels = kDefaultMaxPixels;
    /// NaN samples → 0, ±Inf → ±kHalfMax; numeric attributes with a non-finite value dropped.
    bool replace_non_finite = true;
    /// Refuse images with more samples (pixels × channels) than this before allocating.
    std::int64_t max_samples = kDefaultMaxSamples;
    /// Apply an EXIF Orientation other than 1 to the pixels (and set it to 1).
    bool auto_orient = true;
};

/// Facts about a file read from its header only.
struct ImageFileInfo {
    std::string format;  // OIIO format name: "openexr", "png", "jpeg", …
    PixelType type = PixelType::Float;
    bool is_float = false;  // half or float samples
    int bits_per_sample = 8;
    int nchannels = 0;
    Box2i data_window, display_window;
    float pixel_aspect = 1.0f;
    /// Samples that replace_non_finite changed, and one line per change made to the file's
    /// content ("face.exr: 12 non-finite samples in N.X, P.Z replaced (NaN → 0, ±Inf → ±65504)").
    std::size_t non_finite_samples = 0;
    std::vector<std::string> warnings;
};

/// Reads `path`. Throws Error ("cannot read photo.jpg: …") on a missing, unreadable, truncated,
/// oversize or non-regular file. Fills `info` when given.
FACERELIGHT_API Image read_image(const std::string& path, const ReadOptions& options = {},
                                 ImageFileInfo* info = nullptr);

struct WriteOptions {
    /// OpenEXR compression ("zip", "piz", "none", "dwaa", "zip:4" = ZIP at zlib level 4, …);
    /// empty: ZIP (DESIGN §5) at zlib level 1, the fastest to write.
    std::string compression;
    /// For non-EXR outputs: bits per sample (8 or 16); 0 = the format's default (8, or 16 for
    /// TIFF/PNG when the image came from a 16-bit file).
    int bits = 0;
    /// Refuse to write over any of these files (the command's own inputs), compared by identity
    /// (same_file of files.h).
    std::vector<std::string> protected_paths;
};

/// What write_image changed so that every written sample is finite.
struct WriteReport {
    std::size_t clamped_samples = 0;    // |v| > kHalfMax in a half channel (or Inf in a float one)
    std::size_t nan_samples = 0;        // NaN written as 0
    std::vector<std::string> warnings;  // one line per kind of change, naming the channels
};

/// Writes `image` to `path` atomically. Throws Error on failure (nothing is left behind).
FACERELIGHT_API WriteReport write_image(const std::string& path, const Image& image,
                                        const WriteOptions& options = {});

/// True for file names whose format is OpenEXR (by extension).
FACERELIGHT_API bool is_exr_path(const std::string& path);

}  // namespace facerelight
