// Albedo maps in the face model's texture space, for the synthetic ground truth (synthetic_face.h).
//
// A texture is W × H linear RGB (working space "Linear Rec.709 (sRGB)"), row-major, top row
// first, addressed by the model's per-vertex (u, v) ∈ [0, 1]² with v DOWN (face_model.h): texel
// (i, j) covers u ∈ [i/W, (i+1)/W), v ∈ [j/H, (j+1)/H). The Surrey Face Model's uv layout is
// left/right symmetric about u = 0.5.
//
// Two sources:
//  - procedural_skin_texture: a skin tone with low-frequency blotches, redder cheeks, pores and
//    freckles, darker lips, brows and eyes placed at the uv of the model's landmark vertices;
//  - bake_albedo_texture: the albedo layer of a real decomposition, resampled into texture space
//    through the fitted mesh (each face pixel's triangle and barycentrics give its uv), holes
//    filled by pull-push.
#pragma once

#include <facerelight/face_model.h>
#include <facerelight/image.h>
#include <facerelight/mesh.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace facerelight::accuracy {

struct AlbedoTexture {
    int width = 0, height = 0;
    std::array<std::vector<float>, 3> rgb;  // planar R, G, B
    std::string source;                     // how it was made, for the ground-truth files

    /// Bilinear sample at (u, v) (clamped to the texture's edge).
    Eigen::Vector3f sample(float u, float v) const;
};

struct SkinTextureOptions {
    int size = 512;
    std::uint32_t seed = 1;
    /// Base skin albedo (linear). Default: a light skin tone.
    Eigen::Vector3f tone = Eigen::Vector3f(0.56f, 0.38f, 0.29f);
    float blotch_amplitude = 0.12f;  // relative, low-frequency value noise
    float freckles = 0.3f;           // density of small dark spots in [0, 1]
};

/// A procedural skin-like albedo texture for `model` (which must have per-vertex texcoords).
/// Throws Error if the model has no texture coordinates.
AlbedoTexture procedural_skin_texture(const FaceModel& model, const SkinTextureOptions& options);

/// Three skin tones (light, medium, dark; linear Rec.709 albedo) the cases pick from by index.
Eigen::Vector3f skin_tone(int index);

/// Bakes the albedo of a decomposition (an AOV image of DESIGN §5, face 1) into texture space:
/// `mesh` and `camera` must be the fit that produced it (facerelight:fit shape/expression and
/// facerelight:camera); pixels with mask.A ≥ 0.99 and confidence.Y ≥ `min_confidence` are
/// splatted, the rest of the texture filled by pull-push from what was seen. Throws Error when
/// nothing is seen.
AlbedoTexture bake_albedo_texture(const Image& aov, const Mesh& mesh, const Camera& camera,
                                  int size = 512, float min_confidence = 0.3f);

/// The fitted mesh and camera of a decomposition: the shape and expression coefficients of
/// facerelight:fit through model_shape, the camera from facerelight:camera (face 1).
struct FittedFace {
    Mesh mesh;
    Camera camera;
};
FittedFace fitted_face(const Image& aov, const FaceModel& model);

}  // namespace facerelight::accuracy
