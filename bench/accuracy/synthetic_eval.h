// Scoring the real pipeline on synthetic faces (synthetic_face.h) with known everything.
//
// Each photo is decomposed by Decomposer (dlib detection; when dlib finds no face, the exact
// landmarks are given as a .pts file instead, and the case counts as not detected), then:
//   normals  angle to the true normals (mean / median degrees);
//   albedo   si-RMSE (one scale per channel) against the true albedo;
//   light    sh_error of facerelight:sh against the true SH;
//   relit    the decomposition relit by each target light (relight(), the setting's options)
//            against the TRUE AOVs relit by the same light (exact, with cast shadows of softness
//            2 px, as a real photo would show them): si-RMSE per channel;
// all over true matte > 0.5 ∩ fitted matte > 0.5.
#pragma once

#include "synthetic_face.h"

#include <facerelight/color.h>
#include <facerelight/decompose.h>
#include <facerelight/relight.h>

#include <optional>
#include <string>
#include <vector>

namespace facerelight::accuracy {

struct SyntheticSet {
    std::vector<SyntheticFace> faces;
    std::vector<std::string> pts_files;  // the exact landmarks of each face (for the fallback)
    std::vector<Scene> targets;
    std::vector<std::vector<Image>> truth_relit;  // [face][target]
};

/// The target lights of the relit metric: four directional key lights (azimuth, elevation) =
/// (30, 20), (−45, 10), (60, 35), (−15, −20), intensity 1, with an ambient of 0.1.
std::vector<Scene> synthetic_targets(std::optional<float> shadow_softness);

/// Renders the truth relit images of `faces` and writes their .pts files into `scratch`.
SyntheticSet make_synthetic_set(std::vector<SyntheticFace> faces, const std::string& scratch);

struct SyntheticScore {
    double normal_mean = 0, normal_median = 0, albedo = 0, sh = 0, relit = 0;
    bool detected = false;
    double total_ms = 0;
};

struct SyntheticErrors {
    std::vector<SyntheticScore> faces;
    SyntheticScore mean;  // means over the faces (detected = all detected)
    int detected = 0;
};

SyntheticErrors evaluate_synthetic(const Decomposer& decomposer, const ColorConfig& color,
                                   const SyntheticSet& set, const DecomposeOptions& options,
                                   const RelightOptions& relight,
                                   std::optional<float> shadow_softness);

}  // namespace facerelight::accuracy
