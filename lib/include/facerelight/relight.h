// The relight renderer (DESIGN §3, §5, §7): an AOV image + a Scene → the relit image.
//
// Planner. plan_relight() turns the scene into the passes it needs, and relight() runs only
// those, in this order:
//   matte              face statistics (bounding box, centre, size) and the blend weight: the
//                      matte ERODED then blurred with windows of the same radius, so the weight
//                      is ≤ mask.A everywhere and 0 wherever mask.A is 0 (no halo outside)
//   shadow:LIGHT       per light with "shadows": a visibility map by ray-marching the face's P.Z
//                      heightfield toward the light in image space (one-pixel steps, an
//                      anti-aliased occlusion test; for a soft light the part of its disc above
//                      the highest horizon, so the penumbra follows its size and the distance to
//                      the occluder), softened by a Gaussian of the light's softness
//                      (percentage-closer filtering of the visibility)
//   diffuse-sh         ONE SH evaluation per pixel for every light SH-9 carries INVISIBLY: sh and
//                      env lights (SH is what they are), and directional lights without shadows
//                      or specular whose SH-9 truncation error, at every normal the face shows, is
//                      at most 1.5% of the TOTAL shading there (all lights evaluated exactly,
//                      luminance; totals below 1% of the face's brightest count as that 1%), and
//                      at most 2% for the collapsed lights together (the worst are dropped until
//                      it is). On the shadow side the total is small, so keys, fills and side
//                      lights stay exact; ambients, environments and very large soft sources
//                      collapse. The face's normals come from the matte pass (one per occupied
//                      cell of a 64 × 64 grid over (N.X, N.Y), for each sign of N.Z); a plan made
//                      without an image uses a sphere's visible half. RelightPlan::placements says
//                      where each light went and why; explain_lines() prints it for --explain
//   diffuse-exact:A+B  ONE pass over the face for every light that is not collapsed (point
//                      lights, lights with shadows or specular, lights SH-9 would show, every
//                      directional light with `exact`); a soft light (a size) by its disc's exact
//                      irradiance (lighting.h). When lights are collapsed too, this pass evaluates
//                      their SH-9 as well ("diffuse-sh+exact:A+B", RelightPass::sh_lights) and
//                      there is no separate diffuse-sh pass
//   specular:LIGHT     per light with "specular": GGX (Walter et al. 2007) with the
//                      height-correlated Smith term (Heitz 2014), view direction +z, times the
//                      light's visibility; a soft light widens α to √(α² + tan²(σ/2))
//   collapse-check     only with `exact`: evaluates the SH-9 collapse of the lights that would
//                      have been collapsed and reports its difference (RelightResult::collapse)
//   composite          the relit face over the plate
// Pass names contain "shadow" only for shadow passes and "specular" only for specular passes
// (DESIGN §6: "pass NAME TIME ms").
//
// Shading. s_new = exposure gain 2^stops × (the lights' diffuse shading, DESIGN §7), mapped to
// the working space by style_to_working. A light's cast shadow multiplies its diffuse and
// specular terms; the specular term is added to the relit colour (premultiplied by A), not
// multiplied by the albedo, and is not part of shading.*.
//
// Modes (per channel c, A the alpha, ρ the albedo, I the beauty, s_old the shading layer):
//   albedo  relit = A·ρ·s_new                                        (the thesis: I = ρ_e·B·L)
//   ratio   relit = α·I·s_new / max(s_old, g/2) + (1 − α)·A·ρ·s_new,
//           α = smoothstep(g/2, g, s_old), g = max(ratio_guard × mean of s_old over the face,
//           kMinRatioGuard)
//           — the division is trusted only where the source shading is well above zero and falls
//           back smoothly to the albedo mode where it is small or negative (an unguarded ratio is
//           2–5× worse than Algorithm 1 on Extended Yale B: docs/REFERENCE_FIGURES.md).
//           The absolute floor kMinRatioGuard (1e-4, shading units) keeps a file whose shading is
//           ~0 everywhere (denormal, or 1e-30: a broken or hostile AOV, never a decomposition,
//           whose shading has mean 1) from dividing by it: such a face is relit in the albedo mode.
// The relit colour is clamped to [0, FLT_MAX] (SH ringing can make s_new slightly negative; a
// NaN, which finite inputs cannot produce, would become 0).
//
// Compositing: w = strength × matte weight; out = (1 − w)·I + w·relit where w > 0, and the input
// value, bit for bit, where w = 0 (strength 0 returns the input beauty exactly).
//
// The whole portrait (AOV version 2, DESIGN §5.1: a matte.A layer). The passes run over the
// box of the person's matte (N, P, albedo and shading are defined wherever matte.A > 0, so cast
// shadows fall from the head onto the neck), and the weight is matte.A itself (no inward
// feather unless :feather= asks for one: the matte is already fractional where the person meets
// the background). Beyond the face's core the relit value is the change of light added to the
// pixel, I + F·(s_new/ŝ_old − 1): F the person's colour (I itself where the matte is solid, A·ρ·s
// where it is fractional — hair strands, the outline — so only the person's share of the pixel
// changes) and ŝ_old the old shading's luminance, floored at a tenth of the face's mean, in the
// face's mean light colour (the old light is only known on the face; per channel its
// extrapolation to other normals drifts into colour casts). It passes continuously into the
// mode's result inside the face over 8 % of the face size from mask.A's edge (the face's rim,
// where the albedo solve explains least). Hair (hair.A) is relit by the ratio in either mode,
// hair.A being the weight between the two, and its speculars are toned down (× 1 − 0.8·hair).
// A version-1 file relights the face only, as before.
//
// Output: every layer and attribute of the input, except R,G,B (relit), shading.* of the face
// ((1 − strength)·s_old + strength·s_new, unclamped), facerelight:sh of the face ((1 −
// strength)·L_old
// + strength·L_new, L_new the SH projection of the whole rig: scene_to_sh of the light as used,
// unshadowed and without specular), and facerelight:relitWith (the scene's name). All math runs in
// the image's working space on the face's bounding box; per-pixel work goes through parallel_for
// with thread-count-independent blocks, so results are bit-identical for any --threads.
//
// Required layers: R,G,B, albedo, shading, N and mask.A of the face; P too when a light has shadows
// or is a point light. A missing layer throws Error naming it (aov::face_layers).
#pragma once

#include <facerelight/export.h>
#include <facerelight/image.h>
#include <facerelight/lighting.h>
#include <facerelight/sh.h>

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace facerelight {

/// Smallest source shading the ratio mode divides by (see "Modes" above).
inline constexpr float kMinRatioGuard = 1e-4f;

struct RelightOptions {
    std::optional<RelightMode> mode;  // nullopt: the scene's, else albedo
    std::optional<float> strength;    // [0, 1]; nullopt: the scene's, else 1
    float rotate_deg = 0.0f;          // view-axis turn of the lighting (rotate_scene)
    float exposure = 0.0f;            // stops applied to the new light
    /// Width of the matte's inward feather in pixels; < 0: 3% of the face size (the square root of
    /// the matte's area), clamped to [1, 64]; 0: the matte as it is.
    float feather_px = -1.0f;
    bool exact = false;  // evaluate every directional/point light exactly (no SH collapse)
    int face = 1;        // 1 = the largest face (DESIGN §5)
    /// 3×3 matrix from Linear Rec.709 (scenes and styles) to the image's working space.
    Eigen::Matrix3f style_to_working = Eigen::Matrix3f::Identity();
    float ratio_guard = 0.2f;  // g / mean(s_old) of the ratio mode, > 0
    bool use_key_side = true;  // apply the scene's key_side from facerelight:pose
    /// Scale the new light so that the bright part of the face (the 98th percentile of its
    /// Rec.709 luminance of the new diffuse shading over mask.A > 0.5, as rendered: exact lights
    /// and shadows included) is as bright as under the source shading layer: a
    /// style then changes the look of the light, not the exposure of the face. `exposure` applies
    /// on top. Off for physically given scenes (DESIGN §7: a directional light of intensity k shows
    /// ρ·k on a facing surface).
    bool match_exposure = false;
};

enum class PassKind { Matte, Shadow, DiffuseSh, DiffuseExact, Specular, CollapseCheck, Composite };
FACERELIGHT_API const char* to_string(PassKind kind);

struct RelightPass {
    PassKind kind = PassKind::Composite;
    std::string name;           // "shadow:key", "diffuse-sh", … (for --explain)
    std::string what;           // one line: what it computes and why it exists
    std::vector<int> lights;    // indices into the scene's lights
    double milliseconds = 0.0;  // measured by relight(); 0 in a plan not yet run
    /// diffuse-exact: the lights SH-9 carries, evaluated in the same pass over the face
    /// ("diffuse-sh+exact:…"), so the face is read and written once.
    std::vector<int> sh_lights;
};

/// Where the planner put one light, and why.
struct LightPlacement {
    int light = 0;                           // index into the scene's lights
    std::string label;                       // as in pass names
    PassKind pass = PassKind::DiffuseExact;  // DiffuseSh or DiffuseExact
    std::string why;                         // one line
    /// A directional light's SH-9 error: max over the face's normals of |SH-9 − exact| / the
    /// total shading (a fraction; 0 for sh and env lights; −1 where not measured: point lights).
    double sh9_error = -1.0;
    bool would_collapse = false;  // `exact` kept it exact, the rule would have collapsed it
};

struct RelightPlan {
    RelightMode mode = RelightMode::Albedo;
    float strength = 1.0f;
    std::vector<RelightPass> passes;
    std::vector<LightPlacement> placements;  // one per light of the scene, in order
    double sh9_error = 0.0;  // what diffuse-sh accepts: its lights' summed error, as sh9_error
    int normals = 0;         // how many normals the rule was measured on
    bool normals_from_face = false;  // false: a sphere's (no image)
    int count(PassKind kind) const
    {
        int n = 0;
        for (const RelightPass& p : passes) n += p.kind == kind ? 1 : 0;
        return n;
    }
    bool has(PassKind kind) const { return count(kind) > 0; }
};

/// What the planner knows of a face: the normals it shows (unit, camera space; a sample, not
/// every pixel) and its centre (P units: point lights are judged as seen from it).
struct FaceSample {
    std::vector<Eigen::Vector3f> normals;
    Eigen::Vector3f centre = Eigen::Vector3f::Zero();
};

/// The passes `scene` needs under `options` for a face showing `face`'s normals (relight() passes
/// the face's; see "Planner" above). Throws Error for an empty scene, no normals or an option out
/// of range.
FACERELIGHT_API RelightPlan plan_relight(const Scene& scene, const RelightOptions& options,
                                         const FaceSample& face);
/// The same for a face that may show any camera-facing normal (a sphere's visible half).
FACERELIGHT_API RelightPlan plan_relight(const Scene& scene, const RelightOptions& options = {});
/// For --explain: one line per light, "light LABEL -> PASS: why" (with the SH-9 error it would
/// have), and, when a diffuse-sh pass runs, "sh9 diffuse-sh accepts an SH-9 error of X% …".
FACERELIGHT_API std::vector<std::string> explain_lines(const RelightPlan& plan);

struct CollapseError {
    float max = 0.0f;  // over face pixels and channels, in shading units
    float rms = 0.0f;
};

struct RelightResult {
    RelightPlan plan;            // the passes run, with their measured times
    float exposure_gain = 1.0f;  // the gain match_exposure applied (1 when off)
    ShLight light;               // the new facerelight:sh of the face (working space)
    float feather_px = 0.0f;
    std::optional<CollapseError> collapse;  // with `exact`: SH-9 collapse vs exact shading
    std::vector<std::string> notes;         // e.g. how key_side was resolved
    /// What the user asked for and did not get as such (e.g. broad lighting on a frontal face).
    std::vector<std::string> warnings;
};

/// Relights face `options.face` of the AOV image `src` with `scene` into `dst` (which may be
/// `src`: then in place, and the planes it writes — R, G, B and the face's shading — are not
/// copied unless another Image shares them; 24 bytes a pixel less at the peak). Throws Error
/// (missing layer, bad option, face out of range) before anything is written.
FACERELIGHT_API RelightResult relight(Image& dst, const Image& src, const Scene& scene,
                                      const RelightOptions& options = {});

/// Synthetic AOV images for tests and previews, in the layout of DESIGN §5 (working space
/// "Linear Rec.709 (sRGB)"). Shapes (all heightfields seen along −z, P.Z = height in pixels):
///   Sphere     radius `size_px` centred in the image
///   Face       an ellipsoid head (0.75·size wide, size tall, 0.8·size deep) with a nose: a
///              Gaussian bump of height 0.3·size just below the centre
///   BumpPlane  a flat square (normal +z, margin of 4 px) with a Gaussian bump of height
///              `bump_height_px` and σ `bump_sigma_px` at the centre
/// R,G,B = mask·albedo·shading + (1 − mask)·background (a horizontal ramp from `background` to
/// 2·background, so plate pixels differ), A = 1, shading = B(n)·light, facerelight:sh = light,
/// facerelight:pose = (yaw_deg, 0, 0) (only the attribute: the geometry stays frontal).
enum class SyntheticShape { Sphere, Face, BumpPlane };
struct SyntheticAovOptions {
    int width = 256;
    int height = 256;
    SyntheticShape shape = SyntheticShape::Sphere;
    float size_px = 0.0f;  // 0: 0.4 × min(width, height)
    Eigen::Vector3f albedo = Eigen::Vector3f::Constant(0.8f);
    /// The source lighting; default: a white directional light at azimuth 20°, elevation 20°
    /// plus ambient 0.2.
    std::optional<ShLight> light;
    float yaw_deg = 0.0f;
    float bump_height_px = 20.0f;
    float bump_sigma_px = 8.0f;
    float background = 0.18f;
};
FACERELIGHT_API Image make_synthetic_aov(const SyntheticAovOptions& options = {});

struct SphereOptions {
    int size = 256;  // image width = height
    float albedo = 0.8f;
    float exposure = 0.0f;
    float rotate_deg = 0.0f;
    bool exact = false;
    Eigen::Matrix3f style_to_working = Eigen::Matrix3f::Identity();
};
/// A sphere of albedo 0.8 lit by `scene` (albedo mode, strength 1, feather 0) — the same renderer
/// on make_synthetic_aov(Sphere); for previews and contact sheets. Fills `result` when given.
FACERELIGHT_API Image render_sphere(const Scene& scene, const SphereOptions& options = {},
                                    RelightResult* result = nullptr);

}  // namespace facerelight
