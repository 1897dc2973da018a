// The camera-side effects of a synthetic photo (synthetic_face.h), applied in a camera's order:
// exposure and clipping (saturation), sensor noise, JPEG. Each is off at its default.
#pragma once

#include <facerelight/image.h>

#include <cstdint>

namespace facerelight::accuracy {

struct EffectOptions {
    /// > 0: R, G, B × saturation, then clipped at 1 (a blown-out photo).
    float saturation = 0.0f;
    /// > 0: Gaussian noise of σ(I) = noise · sqrt(0.25 + 1.5·I) (read + shot noise; σ = noise at
    /// I = 0.5), the result kept ≥ 0.
    float noise = 0.0f;
    /// 1..100: encoded as an 8-bit sRGB JPEG of that quality and decoded back to linear.
    int jpeg = 0;
    std::uint32_t seed = 1;
};

/// Applies the effects to R, G, B of `photo` (linear) in place. Throws Error when the JPEG
/// round trip fails.
void apply_photo_effects(Image& photo, const EffectOptions& options);

/// The sRGB transfer function (IEC 61966-2-1) and its inverse.
float srgb_encode(float linear);
float srgb_decode(float encoded);

}  // namespace facerelight::accuracy
