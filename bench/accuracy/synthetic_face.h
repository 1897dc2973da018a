// Synthetic faces with known everything: the ground truth of the accuracy benchmark (DESIGN §9).
//
// A case is a random Surrey-model face (identity α ~ N(0, shape²), expression blendshape weights,
// pose) seen by a scaled-orthographic camera, with an albedo map in the model's texture space
// (albedo_texture.h) and a lighting (a style, a random SH light or a random directional rig).
// It is rendered by the SAME renderer the relight tools use: the mesh is rasterised (rasterize.h)
// into N, P, Z and mask, the albedo is looked up through the barycentrics, and relight()
// (relight.h, albedo mode, strength 1, no feather) lights that AOV image with the case's Scene; the
// relit R, G, B over a background plate is the synthetic photo. Only the effects the case names are
// applied, each switched on by its key:
//   shadows=PX      cast shadows (softness PX) on every directional light; off: no light casts one
//   specular=K      a GGX lobe of intensity K (roughness `roughness=`) on every directional light
//   cast=R,G,B      a colour cast: every light's colour multiplied by (R, G, B)
//   saturation=G    exposure ×G, then every channel clipped at 1 (a blown-out photo)
//   noise=S         Gaussian sensor noise, σ(I) = S·sqrt(0.25 + 1.5·I) (σ = S at I = 0.5)
//   jpeg=Q          8-bit sRGB JPEG at quality Q, decoded back to linear (this quantises and
//                   clips to [0, 1] by itself)
// Without them: no shadow, no highlight, no cast, no clipping, no noise, float precision.
// Exposure: before the effects, the light is scaled so that the 99th percentile of the face's
// shading luminance is 1.5 (the photo, the shading and the SH scale together, exactly): a light
// skin's brightest parts come near 0.85, a dark skin stays dark.
//
// The description is a string of `key=value` separated by ':' (the command line's option syntax):
//   seed=N size=PX face=PX (face height) yaw= pitch= roll= (degrees; default random: ±30, ±15, ±8)
//   shape=σ (identity spread, default 0.8) expression=max (blendshape weights U(0, max) on two
//   random expressions, default 0.5) albedo=procedural|real|flat tone=0|1|2 (skin tone)
//   light=style:NAME | sh (random SH: ambient + 1–3 random lights, projected) | rig (random
//   directional rig: a key, 0–2 fills, ambient) key=AZ,EL (the rig's key direction in degrees,
//   DESIGN §4; default random: azimuth ±70, elevation −10..50) exact=0|1 (directional lights per
//   light or collapsed to SH-9; default 1) roughness=r
// e.g. "seed=3:light=style:rembrandt:shadows=2:specular=0.3:noise=0.01:jpeg=85".
//
// Frames and colour: DESIGN §4 (camera space +x right, +y up, +z to the viewer); everything in
// Linear Rec.709 (the working space of the shipped config). Landmarks are the image positions of
// the model's landmark vertices (the iBUG → vertex mapping) and, for the jaw contour (iBUG 1–8,
// 10–17, not mapped), of every other model-contour vertex (the front contour candidates of the
// fit, which lie near — not exactly on — the silhouette when the face is turned); the inner mouth
// corners (61, 65), which have no vertex, are interpolated next to the outer ones.
#pragma once

#include "albedo_texture.h"

#include <facerelight/face_model.h>
#include <facerelight/image.h>
#include <facerelight/landmarks.h>
#include <facerelight/lighting.h>
#include <facerelight/mesh.h>
#include <facerelight/sh.h>

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>

namespace facerelight::accuracy {

enum class AlbedoSource { Procedural, Real, Flat };
enum class LightSource { Style, RandomSh, RandomRig };

struct SyntheticCase {
    std::string name;
    std::string description;  // as parsed
    std::uint32_t seed = 1;
    int size = 512;
    float face_px = 300.0f;
    std::optional<float> yaw, pitch, roll;  // nullopt: random
    float shape_sigma = 0.8f;
    float expression = 0.5f;
    AlbedoSource albedo = AlbedoSource::Procedural;
    int tone = 0;
    LightSource light = LightSource::RandomRig;
    std::string style;                   // light=style:NAME
    std::optional<Eigen::Vector2f> key;  // rig key azimuth, elevation (degrees)
    bool exact = true;
    // Effects (nullopt / 0 = off).
    std::optional<float> shadows;  // softness px
    float specular = 0.0f;
    float roughness = 0.35f;
    std::optional<Eigen::Vector3f> cast;
    float saturation = 0.0f;  // exposure gain before the clip; 0 = no clip
    float noise = 0.0f;
    int jpeg = 0;
};

/// Parses a case description (see above). `name` names it in messages and files. Throws Error
/// naming the key on an unknown key or a bad value.
SyntheticCase parse_case(const std::string& name, const std::string& description);

/// A rendered case.
struct SyntheticFace {
    SyntheticCase spec;
    /// The synthetic photo: R, G, B (linear, working space), A = 1.
    Image photo;
    /// The ground-truth AOVs (DESIGN §5 layers: albedo, shading = the diffuse shading as rendered,
    /// cast shadows included, N, P, Z, mask) plus specular.R/G/B (the highlight added on top) and
    /// shadow.Y (1 − the cast-shadow visibility of the diffuse light, 0 where nothing is cast),
    /// with facerelight:sh (the light's SH-9, as scaled), camera, pose, landmarks.
    Image truth;
    Landmarks landmarks{};
    ShLight light;  // facerelight:sh of the truth
    Scene scene;    // the rig as rendered (scaled)
    Camera camera;
    Eigen::Vector3f pose = Eigen::Vector3f::Zero();  // yaw, pitch, roll (degrees)
    Eigen::VectorXf alpha, psi;
    float exposure = 1.0f;  // the scale applied to the light
};

/// Renders `c` with `model`; `texture` is the albedo for AlbedoSource::Procedural / Real (for
/// Flat it is ignored: albedo = the case's skin tone). Deterministic for a given case.
SyntheticFace render_synthetic_face(const FaceModel& model, const SyntheticCase& c,
                                    const AlbedoTexture& texture);

/// The directional and sh lights of a case's lighting, before effects and exposure.
Scene case_lighting(const SyntheticCase& c);

}  // namespace facerelight::accuracy
