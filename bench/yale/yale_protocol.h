// The Extended Yale B relighting protocol of docs/REFERENCE_FIGURES.md, shared by the yale_eval
// program and the data test of the albedo module.
//
// Per subject: the 8-bit PGMs / 255 are linear; photometric stereo over the Yale subset 1–3 images
// (values outside [0.03, 0.98] dropped, ≥ 6 kept) gives the reference normals and albedo; the
// source is A+000E+00; the targets are the other subset 1–3 images (28); mask = PS-valid ∩
// source > 0.05; a relit image is albedo × the target's shading (SH-9 of the directional light of
// lights.csv, intensity 1, or exact max(0, n·l)); the error is the scale-invariant RMSE
// sqrt(mean((s·a − b)²)), s = Σab / Σaa, over the mask, averaged over the targets.
#pragma once

#include <facerelight/albedo.h>

#include <Eigen/Core>

#include <string>
#include <vector>

namespace facerelight::yale {

struct Light {
    std::string tag;            // "A+000E+00"
    Eigen::Vector3f direction;  // camera space (lights.csv lx, ly, lz)
    int subset = 0;
};

/// ../shared/data/multilight beside the source tree (FACERELIGHT_SOURCE_DIR where the program
/// defines it, else relative to the working folder).
std::string default_data_dir();

/// Reads lights.csv (throws Error when unreadable or malformed).
std::vector<Light> read_lights(const std::string& csv_path);

struct Subject {
    std::string name;
    int width = 0, height = 0;
    std::vector<Light> lights;               // subsets ≤ max_subset, lights.csv order
    std::vector<std::vector<float>> images;  // one per light, value / 255
    int source = -1;                         // index of A+000E+00
    std::vector<float> nx, ny, nz, ps_albedo, ps_valid;
    std::vector<float> mask;  // PS-valid ∩ source > 0.05, as 0/1
    std::size_t mask_pixels = 0;

    const float* source_image() const { return images[std::size_t(source)].data(); }
    std::size_t count() const { return std::size_t(width) * std::size_t(height); }
};

/// Loads `dir`/`name`/`name`_P00`tag`.pgm for each light of subset ≤ max_subset and runs the
/// protocol's photometric stereo.
Subject load_subject(const std::string& dir, const std::string& name,
                     const std::vector<Light>& lights, int max_subset = 3);

double si_rmse(const std::vector<double>& a, const std::vector<double>& b);

struct RelightError {
    double sh9 = 0, exact = 0;
};

/// The albedo that estimate_albedo (with `options`) gives the source photo on the subject's
/// photometric-stereo normals (one plane, s.count() pixels; the solver alone, no fit).
std::vector<float> albedo_on_ps_normals(const Subject& s, const AlbedoOptions& options);

/// Mean error over the targets of albedo × target shading.
RelightError relight_error(const Subject& s, const float* albedo);
/// Mean error of the unrelit source.
double identity_error(const Subject& s);
/// Mean error of the naive ratio relight I · s_t / s_src (no guard), SH-9 targets.
double ratio_error(const Subject& s, const float* source_shading);

}  // namespace facerelight::yale
