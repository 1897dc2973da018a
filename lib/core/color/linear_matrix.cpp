// 3×3 primaries matrices between linear spaces, and the chromaticities of known linear spaces.
//
// A conversion is "linear" when OCIO's optimised processor for it is nothing but matrices without
// offsets (an empty processor is the identity): that is how ACEScg ↔ Linear Rec.709 ↔ ACES2065-1
// are defined (Bradford-adapted primaries matrices, as in the ASWF configs). The matrix is read
// back from the processor rather than from a table, so a studio config's own definitions are used.
#include "color/color_impl.h"

#include <facerelight/error.h>

#include <algorithm>
#include <cctype>
#include <cmath>

namespace facerelight {
namespace color_detail {

bool is_matrix_only(const OCIO::ConstProcessorRcPtr& processor, Eigen::Matrix3d* m)
{
    const auto optimized = processor->getOptimizedProcessor(OCIO::OPTIMIZATION_DEFAULT);
    const auto group = optimized->createGroupTransform();
    Eigen::Matrix3d total = Eigen::Matrix3d::Identity();
    for (int i = 0; i < group->getNumTransforms(); ++i) {
        const auto mt = OCIO::DynamicPtrCast<const OCIO::MatrixTransform>(group->getTransform(i));
        if (!mt) return false;
        double m44[16], offset[4];
        mt->getMatrix(m44);
        mt->getOffset(offset);
        for (int k = 0; k < 3; ++k)
            if (std::abs(offset[k]) > 1e-12) return false;
        Eigen::Matrix4d full;
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) full(r, c) = m44[r * 4 + c];
        if (mt->getDirection() == OCIO::TRANSFORM_DIR_INVERSE) full = full.inverse().eval();
        // Alpha must pass through: no mixing of alpha into colour or colour into alpha.
        for (int k = 0; k < 3; ++k)
            if (std::abs(full(3, k)) > 1e-12 || std::abs(full(k, 3)) > 1e-12) return false;
        total = full.topLeftCorner<3, 3>() * total;
    }
    if (m) *m = total;
    return true;
}

}  // namespace color_detail

Eigen::Matrix3f ColorConfig::linear_matrix(const std::string& from, const std::string& to) const
{
    const std::string f = canonical_name(from), t = canonical_name(to);
    for (const auto& s : {f, t})
        if (is_data(s))
            throw Error("no colour matrix from " + f + " to " + t + ": " + s + " is data");
    Eigen::Matrix3d m;
    if (!color_detail::is_matrix_only(impl().config->getProcessor(f.c_str(), t.c_str()), &m))
        throw Error("the conversion from " + f + " to " + t +
                    " is not a 3x3 matrix (one of them is not a linear space)");
    return m.cast<float>();
}

namespace {

struct KnownPrimaries {
    std::array<float, 8> xy;
    std::vector<std::string> names;  // lower case: canonical ASWF names and aliases
};

const std::vector<KnownPrimaries>& known_primaries()
{
    // CIE xy of R, G, B and white: ITU-R BT.709, SMPTE ST 2065-1 (AP0), S-2014-004 (AP1),
    // ITU-R BT.2020, SMPTE EG 432-1 (P3-D65).
    static const std::vector<KnownPrimaries> table = {
        {{0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f},
         {"linear rec.709 (srgb)", "lin_rec709_srgb", "lin_rec709", "lin_srgb",
          "utility - linear - rec.709", "utility - linear - srgb", "lin_rec709_scene"}},
        {{0.713f, 0.293f, 0.165f, 0.830f, 0.128f, 0.044f, 0.32168f, 0.33767f},
         {"acescg", "aces - acescg", "lin_ap1", "lin_ap1_scene"}},
        {{0.7347f, 0.2653f, 0.0f, 1.0f, 0.0001f, -0.0770f, 0.32168f, 0.33767f},
         {"aces2065-1", "aces2065_1", "aces - aces2065-1", "lin_ap0", "lin_ap0_scene"}},
        {{0.708f, 0.292f, 0.170f, 0.797f, 0.131f, 0.046f, 0.3127f, 0.3290f},
         {"linear rec.2020", "lin_rec2020", "utility - linear - rec.2020", "lin_rec2020_scene"}},
        {{0.680f, 0.320f, 0.265f, 0.690f, 0.150f, 0.060f, 0.3127f, 0.3290f},
         {"linear p3-d65", "lin_p3d65", "utility - linear - p3-d65", "lin_p3d65_scene"}},
    };
    return table;
}

std::string lower(std::string s)
{
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

}  // namespace

std::optional<std::array<float, 8>> ColorConfig::chromaticities(const std::string& space) const
{
    const auto cs = impl().config->getColorSpace(canonical_name(space).c_str());
    std::vector<std::string> names = {lower(cs->getName())};
    for (std::size_t i = 0; i < cs->getNumAliases(); ++i) names.push_back(lower(cs->getAlias(i)));
    for (const auto& known : known_primaries())
        for (const auto& n : names)
            if (std::find(known.names.begin(), known.names.end(), n) != known.names.end())
                return known.xy;
    return std::nullopt;
}

}  // namespace facerelight
