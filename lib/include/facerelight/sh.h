// Spherical-harmonic (SH) lighting in facerelight's fixed convention (DESIGN §4).
//
// Basis: the thesis's Lambertian-convolved 9-term basis, in the thesis's order, for a unit normal
// n = (x, y, z) in camera space (+x image right, +y image up, +z towards the viewer); real SH
// without the Condon–Shortley phase:
//
//   k  (l,m)   B_k(n)
//   0  (0, 0)  0.282094792
//   1  (1, 0)  1.02332671 · z
//   2  (1,−1)  1.02332671 · y
//   3  (1, 1)  1.02332671 · x
//   4  (2, 0)  0.247707956 · (3z² − 1)
//   5  (2,−1)  0.858085531 · y z
//   6  (2, 1)  0.858085531 · x z
//   7  (2,−2)  0.858085531 · x y
//   8  (2, 2)  0.429042765 · (x² − y²)
//
// Bands 1 and 2 are A_l·Y_lm with A_1 = 2π/3, A_2 = π/4 (Basri & Jacobs 2003; Ramamoorthi &
// Hanrahan 2001); band 0 is Y_00 without A_0 = π. Shading is s_c = Σ_k B_k(n)·L_{c,k} per channel
// c; a Lambertian surface of albedo ρ shows ρ·s. With coefficients from a radiance SH L_lm the
// shading is irradiance / π: L = [L_00, L_1m / π, L_2m / π] (sh_from_radiance).
//
// Conversions to and from other conventions (DPR, Deep3DFaceRecon, order 1, the thesis's Table 1)
// are in sh_convert.h.
//
// Storage: 27 floats, a 3×9 matrix with rows R, G, B, row-major R0..R8, G0..G8, B0..B8 (the
// layout of the thesis's Table 1). Rows are in the working space's primaries; converting between
// linear spaces multiplies the 3×9 matrix on the left by the 3×3 primaries matrix.
#pragma once

#include <facerelight/export.h>

#include <Eigen/Core>

#include <array>
#include <cstddef>

namespace facerelight {

inline constexpr int kShTerms = 9;
inline constexpr const char* kShBasisName = "lambert9 thesis-order camera-xright-yup-zviewer";

inline constexpr float kShK0 = 0.282094792f;
inline constexpr float kShK1 = 1.02332671f;
inline constexpr float kShK2 = 0.247707956f;
inline constexpr float kShK3 = 0.858085531f;
inline constexpr float kShK4 = 0.429042765f;

/// Evaluates the 9 basis functions at the camera-space unit normal (x, y, z).
template <class T>
inline void sh_basis(T x, T y, T z, T b[9])
{
    b[0] = T(kShK0);
    b[1] = T(kShK1) * z;
    b[2] = T(kShK1) * y;
    b[3] = T(kShK1) * x;
    b[4] = T(kShK2) * (T(3) * z * z - T(1));
    b[5] = T(kShK3) * y * z;
    b[6] = T(kShK3) * x * z;
    b[7] = T(kShK3) * x * y;
    b[8] = T(kShK4) * (x * x - y * y);
}

/// 3×9 SH lighting, rows R, G, B (DESIGN §4 storage order).
struct ShLight {
    std::array<float, 27> c{};

    float& at(int channel, int k) { return c[std::size_t(channel * 9 + k)]; }
    float at(int channel, int k) const { return c[std::size_t(channel * 9 + k)]; }
    const float* row(int channel) const { return c.data() + channel * 9; }
    float* row(int channel) { return c.data() + channel * 9; }

    /// Shading of one channel at a unit normal.
    float shade(int channel, float x, float y, float z) const
    {
        float b[9];
        sh_basis(x, y, z, b);
        const float* r = row(channel);
        float s = 0.0f;
        for (int k = 0; k < 9; ++k) s += b[k] * r[k];
        return s;
    }

    ShLight& operator+=(const ShLight& o)
    {
        for (std::size_t i = 0; i < 27; ++i) c[i] += o.c[i];
        return *this;
    }
    ShLight& operator*=(float k)
    {
        for (auto& v : c) v *= k;
        return *this;
    }
    friend ShLight operator+(ShLight a, const ShLight& b) { return a += b; }
    friend ShLight operator*(ShLight a, float k) { return a *= k; }
    bool operator==(const ShLight& o) const { return c == o.c; }
    bool operator!=(const ShLight& o) const { return !(*this == o); }
};

/// Shading s_c = B(n)·L_c for `count` pixels of a planar normal map. Pixels whose normal is
/// (0, 0, 0) (outside the face, DESIGN §5) get shading 0. Runs through parallel_for.
FACERELIGHT_API void sh_shade(float* dst_r, float* dst_g, float* dst_b, const float* nx,
                              const float* ny, const float* nz, std::size_t count,
                              const ShLight& light);

/// How sh_shade_span stores its result: replacing dst (0 outside the face) or adding to it
/// (dst unchanged outside), as a relight pass summing several lights does.
enum class ShadeMode { Overwrite, Accumulate };

/// The kernel behind sh_shade for callers that split the work themselves: `count` pixels on the
/// calling thread. Bit-identical to sh_shade for Overwrite, however the pixels are split.
FACERELIGHT_API void sh_shade_span(float* dst_r, float* dst_g, float* dst_b, const float* nx,
                                   const float* ny, const float* nz, std::size_t count,
                                   const ShLight& light, ShadeMode mode);

/// Camera-space unit direction of a light at azimuth/elevation (degrees, DESIGN §4):
/// (sin A·cos E, sin E, cos A·cos E).
FACERELIGHT_API Eigen::Vector3f direction_from_azimuth_elevation(float azimuth_deg,
                                                                 float elevation_deg);

/// SH of a directional light of unit direction `direction` (towards the light), colour `rgb` and
/// intensity k, whose exact shading is k·rgb·max(0, n·l): k·rgb·[π·Y00, Y1m(l), Y2m(l)]. Its
/// 9-term shading differs from the exact one by at most 0.094·k (RMS 0.0361·k over the sphere).
FACERELIGHT_API ShLight sh_directional(const Eigen::Vector3f& direction,
                                       const Eigen::Vector3f& rgb = Eigen::Vector3f::Ones(),
                                       float intensity = 1.0f);

/// Converts radiance SH coefficients L_lm (standard real SH Y_lm, no Condon–Shortley phase, in
/// this file's (l, m) order k = 0..8, rows R,G,B) into this basis: [L_00, L_1m/π, L_2m/π]. The
/// shading of the result is the irradiance E(n) = Σ A_l L_lm Y_lm(n) divided by π. A constant
/// white environment (L = 1 everywhere) has L_00 = 2√π and gives shading 1 for every normal.
/// This is the only place that conversion is written.
FACERELIGHT_API ShLight sh_from_radiance(const std::array<float, 27>& radiance);
/// The inverse of sh_from_radiance: [c_0, π·c_1m, π·c_2m].
FACERELIGHT_API std::array<float, 27> sh_to_radiance(const ShLight& light);

/// Projects a lat-long HDR environment map of scene-linear radiance onto radiance SH with each
/// pixel's exact solid angle (double accumulation through parallel_reduce, so the result does not
/// depend on the thread count) and returns it in this basis (sh_from_radiance).
///
/// Layout: three planar channels of width × height floats, row-major, row 0 at the top (the
/// OpenEXR data window's min.y). Mapping — OpenEXR's lat-long convention (ImfEnvmap.h,
/// LatLongMap::direction), read in our camera frame (+x image right, +y up, +z towards the
/// viewer): pixel CENTRES span the whole range, so pixel (u, v) has
///   latitude  θ = π/2 − π·v/(height−1)   (row 0 = +y, the last row = −y),
///   longitude φ = π − 2π·u/(width−1)     (column 0 and the last column = −z),
///   direction (sin φ·cos θ, sin θ, cos φ·cos θ).
/// So the centre column (u = (width−1)/2) is +z, the light behind the camera that falls on a face
/// from the front; the column at a quarter of the width, u = (width−1)/4, is +x (image right);
/// three quarters, −x. Width should be 2·height (OpenEXR); any size ≥ 2×2 is accepted.
/// Solid angle of pixel (u, v): Δφ_u·(sin θ_hi − sin θ_lo), the integral of cos θ dθ dφ over the
/// cell of ±half a step around its centre, clipped at the poles; Δφ_u = 2π/(width−1), halved in
/// the first and last columns, which share the ±π meridian. The weights sum to 4π.
///
/// `rotate_deg` turns the map about +y, right-handed: a light at +z moves towards +x for +90°
/// (longitude φ becomes φ + rotate_deg). Throws Error on null channels, a map smaller than 2×2,
/// or a non-finite pixel value.
FACERELIGHT_API ShLight sh_project_latlong(const float* r, const float* g, const float* b,
                                           int width, int height, float rotate_deg = 0.0f);

/// The lighting after rotating the light field by R (a light from direction d comes from R·d),
/// exact for every band (band 1 rotates as a vector, band 2 by the 5×5 matrix that R induces on
/// the quadratic harmonics). R must be orthonormal to 1e-4 (it is snapped to the nearest
/// orthonormal matrix; an improper one, a reflection, works too); otherwise throws Error.
FACERELIGHT_API ShLight sh_rotate(const ShLight& light, const Eigen::Matrix3f& rotation);
/// Rotation about the camera's view axis +z, counter-clockwise as the viewer sees it
/// (a light at the image right moves to the top for +90°). DESIGN §7 `:rotate=`.
FACERELIGHT_API ShLight sh_rotate_view_axis(const ShLight& light, float degrees);
/// Rotation about +y (up), right-handed: a light at +z moves towards +x for +90° (the same
/// turn as sh_project_latlong's rotate_deg).
FACERELIGHT_API ShLight sh_rotate_up_axis(const ShLight& light, float degrees);

/// Mixes the rows: L' = M · L (M a 3×3 linear colour-space matrix, e.g. Rec.709 → ACEScg).
FACERELIGHT_API ShLight sh_color_transform(const ShLight& light, const Eigen::Matrix3f& matrix);

/// Zeroes band 2 (order-1 lighting, still 27 floats: DESIGN §4 `:order=1`).
FACERELIGHT_API ShLight sh_truncate_order1(const ShLight& light);

}  // namespace facerelight
