// Pattern checks for the shipped styles (issue 16): does a relit face show the pattern its style
// is named after? Each check reads the NEW SHADING of a relit AOV image (shading.R/G/B after
// relight(), cast shadows included: the light, not the skin) — and, to tell a cast shadow from a
// surface turned away from the light, the same lighting rendered without cast shadows: the
// cast-shadow fraction of a region is 1 − relit / unshadowed — in small discs placed by the 68
// landmarks (iBUG order, 0-based: 0 = the jaw at the image left, 30 the nose tip, 33 under the
// nose, 36–41 the image-left eye, 42–47 the image-right eye, 48/54 the mouth corners, 51 the top
// of the upper lip, 62/66 the inner lips), scaled by the distance between the outer eye corners.
//
// The styles are written with their key on the image right, so "lit side" is the image right and
// "shadow side" the image left, unless the check is told the key was mirrored (broad/short).
// Each check returns the measured ratios and a verdict; the thresholds are stated in
// style_patterns.cpp next to what each says about the pattern.
#pragma once

#include <facerelight/image.h>
#include <facerelight/landmarks.h>
#include <facerelight/lighting.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

namespace facerelight::test {

struct PatternResult {
    bool pass = false;
    std::string why;                       // the first condition that failed, or "ok"
    std::map<std::string, double> values;  // what was measured (for messages and tuning)
    std::string summary() const;
};

/// The styles that have a pattern check.
const std::vector<std::string>& checked_styles();

struct PatternInput {
    const Image* relit = nullptr;       // a relight() result: shading.R/G/B, N.X/Y/Z, mask.A
    const Image* unshadowed = nullptr;  // the same lighting without cast shadows
    Landmarks landmarks{};              // image coordinates (DESIGN §4)
    bool key_on_left = false;           // the key was mirrored to the image left
    float yaw_deg = 0.0f;               // the face's yaw (broad / short)
};

/// Runs the check of `style` on `in`. Throws std::invalid_argument for a style without a check.
PatternResult check_pattern(const std::string& style, const PatternInput& in);

/// The scene with no light casting shadows (the `unshadowed` reference of a check).
Scene without_cast_shadows(const Scene& scene);

/// Pixels on the person (the face's mask.A ≥ 0.5 or, on a version-2 file, the person's matte.A
/// ≥ 0.5) that the relight turned pure black: R, G and B of
/// `relit` all below the first 8-bit sRGB code (linear 1/255/12.92 ≈ 3.0e-4, black on a
/// display) where the photo (`source`, the AOV it was relit from) was not, and where the albedo is
/// not itself black (max channel ≥ kBlackAlbedo: darker than any skin — a black spectacle frame,
/// a pupil, a pixel the decomposition could not see; beyond the face the pixel's own I / s_old,
/// the decomposition's rule, where that is lower than the file's albedo — at the outline the file
/// carries the nearby person's colour). No light can lift a black albedo; every other black
/// pixel is the light's.
inline constexpr float kBlackAlbedo = 0.01f;
long black_pixels(const Image& relit, const Image& source);

/// How much a relight brightened the person's outline beyond the face against the face's front,
/// on a version-2 file: the median of relit / original luminance over the outline on each side
/// of the face (matte.A ≥ 0.9 off the face, within 8% of the face's size of the matte's edge,
/// above the bottom 15% of the person where the frame cuts the body), and its 90th percentile
/// over the front (the face where N.Z > 0.9: its brightest part, so a style that lights half of
/// it counts as lit).
struct OutlineGain {
    double left = 0.0, right = 0.0, front = 0.0;
    long left_px = 0, right_px = 0, front_px = 0;
    /// The dimmer side of the outline over the front.
    double ratio() const { return front > 1e-9 ? std::min(left, right) / front : 0.0; }
};
/// Throws std::invalid_argument for a file without matte.A.
OutlineGain outline_gain(const Image& relit, const Image& source);

/// Pixels of the person (matte.A ≥ 0.5 of a relit version-2 file) where the new light is black:
/// the new shading's luminance below kUnlit × its median over the face (more than 6 stops down:
/// a pixel of any skin or cloth goes black there). A photo pixel within a few codes of black may
/// turn black under a style's dim side — that is the light's ratio, not a cancelled light.
inline constexpr float kUnlit = 1.0f / 64.0f;
long unlit_pixels(const Image& relit);

}  // namespace facerelight::test
