// Private: the composite pass — relit face over the plate (formulas in relight.h).
#pragma once

#include "relight/face_frame.h"

#include <facerelight/export.h>
#include <facerelight/relight.h>

#include <vector>

namespace facerelight::relight_detail {

struct CompositeInputs {
    const FaceFrame* frame = nullptr;
    const ShadingBuffers* light = nullptr;       // new shading (+ specular) over the box
    const std::vector<float>* weight = nullptr;  // matte weight over the box
    /// Version 2: the weight of the albedo mode (albedo_mode_weight; the rest is the ratio
    /// change of light added to the pixel). nullptr: version 1, the mode everywhere.
    const std::vector<float>* albedo_weight = nullptr;
    RelightMode mode = RelightMode::Albedo;
    float strength = 1.0f;
    float ratio_guard = 0.2f;
};

/// Writes the box of `rgb_out` (R, G, B of the image) and `shading_out` (the face's shading
/// layer); pixels of rgb_out where strength × weight is 0 are not written. Both may be the
/// frame's own source planes (frame->layers.rgb, .shading): each pixel is read before it is
/// written.
FACERELIGHT_API void composite(float* const rgb_out[3], float* const shading_out[3],
                               const CompositeInputs& in);

}  // namespace facerelight::relight_detail
