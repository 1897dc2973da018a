// Linear maps between another project's 9-term SH basis and ours (DESIGN §4), found by least
// squares over sample normals. Every basis handled here spans the polynomials of degree ≤ 2 on
// the sphere (or on the front hemisphere, where the thesis's |n_z| is a polynomial), the same
// space as ours, so the map is exact up to rounding (residual ~1e-14).
#pragma once

#include <facerelight/export.h>
#include <facerelight/sh.h>

#include <Eigen/Core>

#include <array>

namespace facerelight::sh_detail {

using ShMatrix9d = Eigen::Matrix<double, 9, 9>;

/// Evaluates a foreign basis at a unit normal given in OUR camera frame (+x right, +y up, +z
/// towards the viewer); the function does its own frame change.
using ForeignBasis = void (*)(double x, double y, double z, double out[9]);

enum class ShDomain { Sphere, FrontHemisphere };

struct ShBasisFit {
    ShMatrix9d to_ours;    ///< our coefficients = to_ours · foreign coefficients (per channel)
    ShMatrix9d from_ours;  ///< its inverse
    double max_residual = 0.0;  ///< max |B(n)ᵀ·to_ours − F(n)ᵀ| over the samples
};

/// Solves B(n_i)ᵀ·M = F(n_i)ᵀ over deterministic Fibonacci samples of `domain`, so that a light
/// with foreign coefficients f shades every normal of the domain like M·f does in our basis.
FACERELIGHT_API ShBasisFit fit_sh_basis_map(ForeignBasis foreign, ShDomain domain);

/// Applies `m` to each of the three 9-coefficient rows (R, G, B storage of DESIGN §4).
FACERELIGHT_API std::array<double, 27> map_rows(const ShMatrix9d& m,
                                                const std::array<double, 27>& rows);

std::array<double, 27> to_double(const std::array<float, 27>& rows);
ShLight to_light(const std::array<double, 27>& rows);
std::array<float, 27> to_float(const std::array<double, 27>& rows);

}  // namespace facerelight::sh_detail
