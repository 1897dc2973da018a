// Reading and writing image files through OpenImageIO.
//
// read_image() loads any format OIIO reads (JPEG, PNG, TIFF, PGM, GIF, HDR, OpenEXR, …) into an
// Image of float channels named as in the file, with every header attribute in its Metadata.
// Pixel values are those stored in the file (no colour conversion here: see color.h).
//
// write_image() writes atomically: the file is written under a temporary name in the destination
// folder and renamed over the destination only when complete, so a failed write never leaves a
// partial file. OpenEXR files get every channel with its own pixel type (half/float) and every
// attribute; other formats receive R,G,B(,A) quantised to the requested bit depth.
#pragma once

#include <facerelight/export.h>
#include <facerelight/image.h>

#include <cstdint>
#include <string>

namespace facerelight {

struct ReadOptions {
    /// Refuse images with more pixels than this before allocating (hostile headers).
    std::int64_t max_pixels = std::int64_t(1) << 28;  // 268 M pixels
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
};

/// Reads `path`. Throws Error ("cannot read photo.jpg: …") on a missing, unreadable, truncated or
/// oversize file. Fills `info` when given.
FACERELIGHT_API Image read_image(const std::string& path, const ReadOptions& options = {},
                                 ImageFileInfo* info = nullptr);

struct WriteOptions {
    /// OpenEXR compression ("zip", "piz", "none", "dwaa", "zip:4" = ZIP at zlib level 4, …);
    /// empty: ZIP (DESIGN §5) at zlib level 1, the fastest to write.
    std::string compression;
    /// For non-EXR outputs: bits per sample (8 or 16); 0 = the format's default (8, or 16 for
    /// TIFF/PNG when the image came from a 16-bit file).
    int bits = 0;
    /// Refuse to write over any of these paths (the command's own inputs).
    std::vector<std::string> protected_paths;
};

/// Writes `image` to `path` atomically. Throws Error on failure (nothing is left behind).
FACERELIGHT_API void write_image(const std::string& path, const Image& image,
                                 const WriteOptions& options = {});

/// True for file names whose format is OpenEXR (by extension).
FACERELIGHT_API bool is_exr_path(const std::string& path);

}  // namespace facerelight
