// Lambertian photometric stereo (Woodham 1980): normals and albedo from K images of a static
// scene under K distant lights of known direction.
//
// Per pixel, the images where the value lies in [low, high] (not in attached/cast shadow, not
// saturated) give the least-squares g = argmin Σ_k (I_k − g·l_k)²; the albedo is |g| and the normal
// g/|g|. A pixel is valid where at least `min_images` values remain and the 3×3 normal matrix of
// their directions is well-conditioned. This is the reference geometry of the Extended Yale B
// evaluation (docs/REFERENCE_FIGURES.md: low 0.03, high 0.98, 6 images).
//
// Frames: light directions are unit vectors in camera space (DESIGN §4: +x image right, +y up, +z
// towards the viewer; from the surface towards the light), so normals come out in camera space.
// Images: planar linear values, `count` pixels each, the same layout for all; each light has
// intensity 1, so the albedo is in the images' units.
#pragma once

#include <facerelight/export.h>

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace facerelight {

struct PhotometricStereoOptions {
    float low = 0.03f;   // values below are dropped (shadow)
    float high = 0.98f;  // values above are dropped (saturation)
    int min_images = 6;
};

/// Outputs (count floats each; any may be nullptr): unit normal N.X/Y/Z, albedo, valid (1 or 0).
/// Invalid pixels get normal 0, albedo 0, valid 0.
struct PhotometricStereoOutputs {
    float* normal[3] = {nullptr, nullptr, nullptr};
    float* albedo = nullptr;
    float* valid = nullptr;
};

struct PhotometricStereoResult {
    std::size_t valid_pixels = 0;
};

/// Runs photometric stereo over images[k] lit from directions[k] (k = 0..K−1, K ≥ 3). Throws
/// Error on mismatched lists, null images or K < 3. Parallel and deterministic.
FACERELIGHT_API PhotometricStereoResult
photometric_stereo(const PhotometricStereoOutputs& dst, const std::vector<const float*>& images,
                   const std::vector<Eigen::Vector3f>& directions, std::size_t count,
                   const PhotometricStereoOptions& options = {});

}  // namespace facerelight
