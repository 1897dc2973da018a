// Conversions between facerelight's SH lighting (DESIGN §4, sh.h) and other conventions.
//
// Every conversion here preserves SHADING: a light converted into our basis shades every unit
// normal n (our camera frame: +x image right, +y image up, +z towards the viewer) exactly as the
// other project's own formula shades the same physical normal expressed in its frame. The maps
// are linear, per channel, 9×9; they are derived in code (lib/core/sh/sh_basis_map.h) by least
// squares between our basis and the other basis as published, which is exact (residual ~1e-14)
// because each of those bases spans the same degree-2 polynomials on the sphere. Colour is not
// touched: rows stay in whatever space the other project's pixels were in (see each section).
//
// Storage of 27 floats is always rows R, G, B, each of 9 coefficients in the other project's
// order (for us: DESIGN §4's order).
//
// ---- DPR (Zhou, Hadap, Sunkavalli, Jacobs 2019, "Deep Single-Image Portrait Relighting") ----
// Followed: zhhoper/DPR utils/utils_SH.py, SH_basis(normal), with att = π·[1, 2/3, 1/4]:
//   order 1, Y, Z, X, YX, YZ, 3Z²−1, XZ, X²−Y²; constants 0.5/√π, √3/(2√π), √15/(2√π),
//   √5/(4√π), √15/(4√π), each times att[l]; shading = SH_basis(normal)·sh (get_shading).
// Frame: testNetwork_demo_512.py renders its half-sphere with x = image right, z = image up and
// y = −√(1−x²−z²) on the visible side, and utils_normal.py (cvt2shtools) maps image normals
// (x right, y down, z into the screen) to it by Y = z_img, Z = −y_img. In our frame:
//   X_dpr = x,  Y_dpr = −z,  Z_dpr = y.
// DPR's band 0 includes π (ours does not): DPR k=0 of 1 shades √π/2 ≈ 0.8862, our k=0 of π.
// DPR's lights (data/example_light/*.txt) are one row for the L channel of Lab: use
// sh_from_dpr_gray. (Its demo scales the file by 0.7 before use; that is not part of the basis.)
//
// ---- Deep3DFaceRecon (Deng et al. 2019, "Accurate 3D Face Reconstruction with Weakly-Supervised
// Learning") ----
// Followed: sicxu/Deep3DFaceRecon_pytorch models/bfm.py, class SH (a = [π, 2π/√3, 2π/√8],
// c = [1/√(4π), √3/√(4π), 3√5/√(12π)]) and ParametricFaceModel.compute_color: with n the
// rotated face normal,
//   Y = [a0c0, −a1c1·y, a1c1·z, −a1c1·x, a2c2·xy, −a2c2·yz, a2c2/(2√3)·(3z²−1), −a2c2·xz,
//        a2c2/2·(x²−y²)],
// gamma reshaped (3, 9) (rows R, G, B, like ours), plus init_lit = 0.8 on k = 0 of each row,
// shading per channel = Y·(gamma + init_lit). Note the Condon–Shortley signs on the odd-m terms
// and constants √3 (band 1) and √8 (band 2) times ours. Frame: the normals are the BFM model's
// (x right, y up, z towards the camera at z = 10) rotated by the pose; to_image's y grows up and
// its x right, so the frame is ours. Their texture and photo are sRGB-encoded values in [0, 1].
//
// ---- SfSNet (Sengupta, Kanazawa, Castillo, Jacobs 2018, "SfSNet: Learning Shape, Reflectance
// and Illuminance of Faces in the Wild") ----
// Followed: senguptaumd/SfSNet functions/normal_harmonics.m with lambertian_attenuation(3) =
// π·[1, 2/3, 1/4] (create_shading_recon.m; spherical_harmonics.py mode 'sfsnet' is the same):
//   order 1, Z, X, Y, 2Z²−X²−Y², XZ, YZ, X²−Y², XY; constants π/√(4π), (2π/3)·√(3/(4π)),
//   (π/4)·½√(5/(4π)), (π/4)·3√(5/(12π)) (XZ, YZ, XY), (π/4)·3√(5/(48π)) (X²−Y²); rows R, G, B
//   of `fc_light` (27 floats), shading per channel = H(normal)·row.
// Frame: spherical_harmonics.py get_sphere_normals renders a light with X = the image ROW offset
// (down), Y = the COLUMN offset (right), Z towards the viewer. In our frame:
//   X_sfs = −y,  Y_sfs = x,  Z_sfs = z.
// Band 1 and 2 constants equal ours; band 0 includes π (SfSNet k=0 of 1 is our k=0 of π). Its
// pixels (and so its lights) are sRGB-encoded values in [0, 1].
//
// ---- Order 1 (12 floats) ----
// 4 coefficients per channel: our k = 0..3 (1, z, y, x terms of DESIGN §4), stored R0..R3,
// G0..G3, B0..B3. To order 1 drops band 2, which is the L2-best order-1 approximation over the
// whole sphere (bands are orthogonal there); from order 1 sets band 2 to 0.
//
// ---- The thesis's Table 1 (seed thesis, appendix A.1/A.2) ----
// The thesis evaluates DESIGN §4's constants on its ENCODED normal-map channels
//   (nx, ny, nz) = (|n′_z|, (1 + n′_y)/2, (1 + n′_x)/2),
// n′ its screen-space normal (y down): on the front hemisphere (n_z ≥ 0) that is
//   (n_z, (1 − n_y)/2, (1 + n_x)/2) in our frame.
// Each of those 9 functions is a polynomial of degree ≤ 2 there, so one exact 9×9 matrix M
// (sh_thesis_table1_matrix) takes published rows t to ours: c = M·t, valid for normals with
// n_z ≥ 0 (the back hemisphere is not what the thesis's coefficients describe). The thesis
// estimated its rows from sRGB-encoded pixel values / 255 on normals flattened by its pixel/mm
// projection (DESIGN §4), so the converted rows are "the published coefficients re-expressed for
// unit normals", not a reproduction of its pixels.
#pragma once

#include <facerelight/export.h>
#include <facerelight/sh.h>

#include <Eigen/Core>

#include <array>

namespace facerelight {

// ---- DPR ----

/// Three DPR rows (R, G, B; 9 coefficients each in DPR's order and frame) → our basis.
FACERELIGHT_API ShLight sh_from_dpr(const std::array<float, 27>& dpr);
/// One DPR row (a DPR lighting file: luminance) → our basis, the same row for R, G and B.
FACERELIGHT_API ShLight sh_from_dpr_gray(const std::array<float, 9>& dpr);
/// Our basis → three DPR rows.
FACERELIGHT_API std::array<float, 27> sh_to_dpr(const ShLight& light);

// ---- Deep3DFaceRecon ----

/// Which of Deep3DFaceRecon's 27 numbers are meant.
enum class Deep3dGamma {
    Effective,      ///< the coefficients compute_color multiplies with Y (gamma + init_lit)
    NetworkOutput,  ///< the network's / saved `gamma` (compute_color adds 0.8 to each row's k=0)
};

/// Deep3DFaceRecon `gamma` (27 floats, rows R, G, B) → our basis.
FACERELIGHT_API ShLight sh_from_deep3d(const std::array<float, 27>& gamma, Deep3dGamma kind);
/// Our basis → Deep3DFaceRecon `gamma`.
FACERELIGHT_API std::array<float, 27> sh_to_deep3d(const ShLight& light, Deep3dGamma kind);

// ---- SfSNet ----

/// SfSNet `fc_light` (27 floats: rows R, G, B in SfSNet's order and frame) → our basis.
FACERELIGHT_API ShLight sh_from_sfsnet(const std::array<float, 27>& sfsnet);
/// Our basis → SfSNet's 27 floats.
FACERELIGHT_API std::array<float, 27> sh_to_sfsnet(const ShLight& light);

// ---- Order 1 ----

/// Our k = 0..3 per channel, R0..R3, G0..G3, B0..B3 (band 2 dropped).
FACERELIGHT_API std::array<float, 12> sh_to_order1(const ShLight& light);
/// 12 order-1 floats → our 27 (band 2 = 0).
FACERELIGHT_API ShLight sh_from_order1(const std::array<float, 12>& order1);

// ---- The thesis's Table 1 ----

/// Table 1 of the seed thesis, "Under Light" (rows R, G, B), as published.
// clang-format off
inline constexpr std::array<float, 27> kThesisTable1UnderLight = {
    -0.85282f, 1.49631f,  1.3213f,   -1.65496f, -2.78762f, -0.16684f, 0.894721f, 1.87503f, 1.66253f,
    -0.63636f, 1.27988f,  0.89171f,  -1.28572f, -2.49575f, 0.192114f, 0.714314f, 1.8723f,  1.4596f,
     0.2892f,  0.537756f, 0.658405f, -0.34559f, -1.34802f, 0.140037f, 0.580759f, 1.04124f, 0.445016f};
// clang-format on

/// The exact 9×9 map M: our coefficients = M · thesis coefficients (one channel), for unit
/// normals on the front hemisphere.
FACERELIGHT_API Eigen::Matrix<double, 9, 9> sh_thesis_table1_matrix();
/// Rows in the thesis's encoded-normal convention (e.g. kThesisTable1UnderLight) → our basis.
FACERELIGHT_API ShLight sh_from_thesis_table1(const std::array<float, 27>& thesis);
/// Our basis → the thesis's encoded-normal convention (front hemisphere).
FACERELIGHT_API std::array<float, 27> sh_to_thesis_table1(const ShLight& light);

}  // namespace facerelight
