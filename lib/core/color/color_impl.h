// Private pieces of the colour module: the loaded OCIO config behind ColorConfig, and the one
// routine that runs an OCIO CPU processor over planar channels.
#pragma once

#include <facerelight/color.h>
#include <facerelight/export.h>

#include <OpenColorIO/OpenColorIO.h>

#include <Eigen/Core>
#include <Eigen/LU>

#include <string>

namespace OCIO = OCIO_NAMESPACE;

namespace facerelight {

struct ColorConfig::Impl {
    OCIO::ConstConfigRcPtr config;
    std::string path;
    ColorConfigSource source = ColorConfigSource::Shipped;
    std::string warning;
    std::string working;  // canonical name of the scene_linear role
};

namespace color_detail {

/// True for OCIO's "raw" config (what CreateFromEnv() gives for an unset $OCIO) or any config
/// like it: at most one colour space, and that one data, so that nothing is ever converted.
FACERELIGHT_API bool is_raw_config(const OCIO::Config& config);

/// True when the processor is a 3×3 matrix (after OCIO's optimisation; an empty processor is the
/// identity). Writes the matrix to `m` when given.
FACERELIGHT_API bool is_matrix_only(const OCIO::ConstProcessorRcPtr& processor,
                                    Eigen::Matrix3d* m = nullptr);

/// First line of an exception message (errors are one line: error.h).
std::string first_line(const std::string& message);

/// Three planes of one layer (R,G,B) to convert in place; g == b == r for a one-channel image,
/// converted as grey. `a` (may be null) is the alpha used to unpremultiply around non-linear
/// conversions.
struct RgbPlanes {
    float* r = nullptr;
    float* g = nullptr;
    float* b = nullptr;
    const float* a = nullptr;
    bool grey() const { return r == g; }
};

/// The top-level R,G,B of `image` (accepting r/red spellings, never X/Y/Z), else its single
/// channel Y as grey; `A` when present. Detaches the planes from shared copies. Throws Error.
RgbPlanes top_level_planes(Image& image);

/// LAYER.R/G/B of `image` (r/red spellings accepted) or all null when the layer is absent;
/// Error when only some of the three exist.
RgbPlanes layer_planes(Image& image, const std::string& layer);

/// A processor finalised for the CPU once, before any pixel loop.
struct PreparedProcessor {
    OCIO::ConstCPUProcessorRcPtr cpu;
    bool noop = true;
    bool linear = true;  // matrix-only: applied to premultiplied values directly
    /// No channel crosstalk: each output channel is a function of the same input channel alone,
    /// so apply_band computes each distinct input value once (a photo read from an 8-bit file
    /// holds at most 256 per channel) and reuses the processor's own result for the rest.
    bool per_channel = false;
};
PreparedProcessor prepare(const OCIO::ConstProcessorRcPtr& processor);

/// Runs the processor over `rows` rows of `width` pixels of `planes` in place, on the calling
/// thread. Non-linear processors see unpremultiplied values where 0 < A < 1.
void apply_band(const PreparedProcessor& processor, const RgbPlanes& planes, int width, int rows);

/// apply_band over a whole width × height image, in row bands through parallel_for.
void apply_processor(const OCIO::ConstProcessorRcPtr& processor, const RgbPlanes& planes, int width,
                     int height);

/// Rows per parallel_for block for images `width` pixels wide (about 64 K pixels a block, fixed
/// by the width alone so that blocks never depend on the thread count).
std::int64_t band_rows(int width);

/// Sets image.color_space() and, when the image carries one, `oiio:ColorSpace`.
void set_color_space_label(Image& image, const std::string& space);

}  // namespace color_detail
}  // namespace facerelight
